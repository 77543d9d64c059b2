"""Tests of hic.logs.io: exact round trips through .npz and .csv, errors, atomic writes."""

from __future__ import annotations

import csv
import dataclasses
import json
import os
from pathlib import Path

import numpy as np
import pytest

import hic.logs.io
from hic.exceptions import InvalidInput
from hic.logs.io import load_log, save_log
from hic.sim.loop import SimulationLog

SUFFIXES = (".npz", ".csv")


def synthetic_log(
    ticks: int = 7, nq: int = 6, k: int = 3, m: int = 6, seed: int = 0, optional: bool = True
) -> SimulationLog:
    """A log with random values of the shapes of a pose task (m = 6), any sizes."""
    rng = np.random.default_rng(seed)

    def r(*shape: int) -> np.ndarray:
        return rng.standard_normal((ticks, *shape))

    return SimulationLog(
        time=np.arange(ticks) * 0.002,
        q=r(nq),
        v=r(nq),
        position=r(3),
        position_desired=r(k),
        error_world=r(m),
        normal=r(k),
        constraint_rotation=r(k, k),
        force=r(k),
        force_normal=r(),
        force_desired=r(),
        in_contact=rng.random(ticks) > 0.5,
        tau=r(nq),
        tau_unsaturated=r(nq),
        saturated=rng.random(ticks) > 0.5,
        control_period=0.002,
        force_normal_true=r() if optional else None,
        force_true=r(k) if optional else None,
        force_held=(rng.random(ticks) > 0.5) if optional else None,
    )


def assert_logs_equal(actual: SimulationLog, expected: SimulationLog) -> None:
    assert actual.control_period == expected.control_period
    for field in dataclasses.fields(SimulationLog):
        a, e = getattr(actual, field.name), getattr(expected, field.name)
        if e is None or field.name in ("control_period", "record_every"):
            assert a == e, field.name
            continue
        e = np.asarray(e)
        assert isinstance(a, np.ndarray), field.name
        assert a.dtype == e.dtype, field.name
        assert a.shape == e.shape, field.name
        np.testing.assert_array_equal(a, e, err_msg=field.name)  # exact, NaN == NaN


# ----------------------------------------------------------------- round trips
@pytest.mark.parametrize("suffix", SUFFIXES)
def test_a_simulated_run_round_trips_exactly(contact_log, tmp_path, suffix):
    path = save_log(contact_log, tmp_path / f"run{suffix}")
    assert path == tmp_path / f"run{suffix}" and path.is_file()
    assert_logs_equal(load_log(path), contact_log)


@pytest.mark.parametrize("suffix", SUFFIXES)
def test_a_log_without_the_optional_fields_round_trips(contact_log, tmp_path, suffix):
    log = dataclasses.replace(contact_log, force_normal_true=None, force_true=None, force_held=None)
    loaded = load_log(save_log(log, tmp_path / f"loop{suffix}"))
    assert loaded.force_normal_true is None and loaded.force_true is None
    assert loaded.force_held is None
    assert_logs_equal(loaded, log)


@pytest.mark.parametrize("suffix", SUFFIXES)
@pytest.mark.parametrize("sizes", [(6, 3, 6), (7, 3, 3), (2, 2, 2)])
def test_every_task_shape_round_trips(tmp_path, suffix, sizes):
    nq, k, m = sizes
    log = synthetic_log(nq=nq, k=k, m=m, seed=nq + k + m)
    assert_logs_equal(load_log(save_log(log, tmp_path / f"log{suffix}")), log)


def test_csv_keeps_every_double_bit_for_bit(tmp_path):
    awkward = np.array(
        [0.1 + 0.2, 1 / 3, np.pi * 1e300, 5e-324, -0.0, np.nan, np.inf, -np.inf, 2.0**53 + 2]
    )
    log = dataclasses.replace(synthetic_log(ticks=len(awkward)), force_normal=awkward)
    loaded = load_log(save_log(log, tmp_path / "log.csv"))
    assert loaded.force_normal.tobytes() == awkward.tobytes()
    # The documented bound holds a fortiori for random values.
    np.testing.assert_allclose(loaded.q, log.q, rtol=1e-15, atol=0.0)


def test_an_empty_log_round_trips(tmp_path):
    log = synthetic_log(ticks=0)
    for suffix in SUFFIXES:
        assert_logs_equal(load_log(save_log(log, tmp_path / f"empty{suffix}")), log)


def test_path_may_be_a_string_and_parents_are_created(tmp_path):
    target = tmp_path / "a" / "b" / "log.npz"
    assert save_log(synthetic_log(), str(target)) == target
    assert_logs_equal(load_log(str(target)), synthetic_log())


# ------------------------------------------------------------------ csv layout
def test_csv_columns_carry_index_and_unit(tmp_path):
    path = save_log(synthetic_log(nq=6, k=3, m=6), tmp_path / "log.csv")
    lines = path.read_text(encoding="utf-8").splitlines()
    assert lines[0].startswith("# hic-log ")
    meta = json.loads(lines[0][len("# hic-log ") :])
    assert meta["control_period"] == 0.002
    assert meta["fields"]["constraint_rotation"]["shape"] == [3, 3]
    header = next(csv.reader([lines[1]]))
    for name in (
        "time [s]",
        "q_0 [rad]",
        "v_5 [rad/s]",
        "position_2 [m]",
        "force_1 [N]",
        "force_normal [N]",
        "constraint_rotation_0_1 [1]",
        "error_world_2 [m]",
        "error_world_3 [rad]",
        "tau_0 [N m]",
        "in_contact [1]",
        "force_true_2 [N]",
        "force_held [1]",
    ):
        assert name in header, name
    assert len(header) == 1 + 6 + 6 + 3 + 3 + 6 + 3 + 9 + 3 + 1 + 1 + 1 + 6 + 6 + 1 + 1 + 3 + 1
    assert len(lines) == 2 + 7  # metadata, header, one row per tick
    row = next(csv.reader([lines[2]]))
    assert row[header.index("in_contact [1]")] in ("0", "1")


def test_csv_reads_with_the_standard_library_and_numpy(tmp_path):
    log = synthetic_log()
    path = save_log(log, tmp_path / "log.csv")
    table = np.genfromtxt(path, delimiter=",", skip_header=2)
    assert table.shape == (7, len(path.read_text().splitlines()[1].split(",")))
    np.testing.assert_array_equal(table[:, 0], log.time)


# ---------------------------------------------------------------------- errors
@pytest.mark.parametrize("name", ["log.json", "log", "log.npy", "log.csv.gz"])
def test_an_unknown_suffix_names_path_and_the_formats(tmp_path, name):
    with pytest.raises(InvalidInput, match=r"^path: .*\.npz.*\.csv"):
        save_log(synthetic_log(), tmp_path / name)
    with pytest.raises(InvalidInput, match=r"^path: .*\.npz.*\.csv"):
        load_log(tmp_path / name)
    assert not list(tmp_path.iterdir())


def test_a_non_path_and_a_non_log_are_rejected(tmp_path):
    with pytest.raises(InvalidInput, match=r"^path"):
        save_log(synthetic_log(), 42)
    with pytest.raises(InvalidInput, match=r"^log"):
        save_log({"time": [0.0]}, tmp_path / "x.npz")
    short = dataclasses.replace(synthetic_log(), tau=np.zeros((3, 6)))
    with pytest.raises(InvalidInput, match=r"^log\.tau"):
        save_log(short, tmp_path / "x.npz")
    complex_force = dataclasses.replace(synthetic_log(), force_normal=np.ones(7) * 1j)
    with pytest.raises(InvalidInput, match=r"^log\.force_normal"):
        save_log(complex_force, tmp_path / "x.csv")
    assert not list(tmp_path.iterdir())


def test_files_that_are_not_hic_logs_name_path(tmp_path):
    other_npz = tmp_path / "other.npz"
    np.savez(other_npz, time=np.zeros(3))
    text_npz = tmp_path / "text.npz"
    text_npz.write_text("hello")
    other_csv = tmp_path / "other.csv"
    other_csv.write_text("a,b\n1,2\n")
    binary_csv = tmp_path / "binary.csv"
    binary_csv.write_bytes(b"\x89PNG\x00\xff")
    bad_header = tmp_path / "header.csv"
    bad_header.write_text(
        '# hic-log {"format":"hic.SimulationLog","version":1,"control_period":0.002,'
        '"ticks":1,"fields":{"time":3}}\n'
    )
    for path in (other_npz, text_npz, other_csv, binary_csv, bad_header):
        with pytest.raises(InvalidInput, match=rf"^path: .*{path.name}"):
            load_log(path)


def test_a_damaged_csv_is_reported(tmp_path):
    path = save_log(synthetic_log(), tmp_path / "log.csv")
    lines = path.read_text().splitlines()
    (tmp_path / "truncated.csv").write_text("\n".join(lines[:-1]) + "\n")
    (tmp_path / "renamed.csv").write_text("\n".join([lines[0], lines[1].replace("q_0", "x")]))
    (tmp_path / "garbled.csv").write_text("\n".join([*lines[:2], lines[2].replace(",", ",x", 1)]))
    (tmp_path / "version.csv").write_text(
        "\n".join([lines[0].replace('"version":1', '"version":99'), *lines[1:]])
    )
    for name, reason in [
        ("truncated", "rows"),
        ("renamed", "column names"),
        ("garbled", "rows|column"),
        ("version", "version"),
    ]:
        with pytest.raises(InvalidInput, match=rf"^path: .*{name}\.csv.*({reason})"):
            load_log(tmp_path / f"{name}.csv")


def test_a_missing_file_is_an_os_error(tmp_path):
    with pytest.raises(FileNotFoundError):
        load_log(tmp_path / "missing.npz")
    with pytest.raises(FileNotFoundError):
        load_log(tmp_path / "missing.csv")


# ---------------------------------------------------------------------- atomic
@pytest.mark.parametrize("suffix", SUFFIXES)
def test_a_failed_write_leaves_the_previous_file_and_no_temporary(tmp_path, monkeypatch, suffix):
    path = save_log(synthetic_log(seed=1), tmp_path / f"log{suffix}")
    before = path.read_bytes()

    def fail(f, *args, **kwargs):
        f.write(b"partial" if "b" in f.mode else "partial")
        raise OSError("disk full")

    monkeypatch.setattr(hic.logs.io, "_write_csv", fail)
    monkeypatch.setattr(hic.logs.io.np, "savez", fail)
    with pytest.raises(OSError, match="disk full"):
        save_log(synthetic_log(seed=2), path)
    assert path.read_bytes() == before
    assert [p.name for p in tmp_path.iterdir()] == [path.name]


def test_written_files_get_the_usual_permissions(tmp_path):
    umask = os.umask(0o022)
    try:
        path = save_log(synthetic_log(), tmp_path / "log.npz")
    finally:
        os.umask(umask)
    assert path.stat().st_mode & 0o777 == 0o644
    assert [p.name for p in Path(tmp_path).iterdir()] == ["log.npz"]


def test_a_damaged_npz_is_reported_briefly(tmp_path):
    path = save_log(synthetic_log(), tmp_path / "log.npz")
    data = bytearray(path.read_bytes())
    middle = len(data) // 2
    data[middle : middle + 50] = b"x" * 50
    path.write_bytes(bytes(data))
    with pytest.raises(InvalidInput, match=r"^path: .*log\.npz.*damaged") as error:
        load_log(path)
    assert len(str(error.value)) < 400
