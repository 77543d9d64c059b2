"""Pictures of a sweep: heat maps per pair of parameters, and prediction against simulation.

Each heat map shows, for two swept parameters, the outcome of every cell
(:data:`hic.apps.sweep.bases.OUTCOMES`) or a chosen metric, the other swept
parameters held at one value each (their first, unless given), with the
boundary of :mod:`hic.control.stability`'s prediction drawn over it: the edges
between cells predicted stable and cells it refuses. Cells it refuses carry
a small cross. Axes are the grid's indices labelled with the values (a
log-spaced axis is thus drawn in log scale). Needs matplotlib (``hic[plot]``).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from hic.apps.sweep.bases import OUTCOMES
from hic.apps.sweep.grid import Grid, Value
from hic.apps.sweep.parameters import PARAMETERS
from hic.exceptions import InvalidParameter, MissingDependency

OUTCOME_COLOURS = {
    "settled": "#4daf4a",
    "unsettled": "#ffd92f",
    "chattering": "#e41a1c",
    "contact_lost": "#984ea3",
    "refused": "#bdbdbd",
    "failed": "#252525",
}
"""Colour of each outcome in the heat maps."""


def _pyplot() -> Any:
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as err:
        raise MissingDependency("matplotlib", "plot") from err
    return plt


def _fmt(value: Value) -> str:
    return f"{value:.3g}" if isinstance(value, float) else str(value)


def _rows(table: Any) -> list[dict[str, Any]]:
    return list(table.to_pylist()) if hasattr(table, "to_pylist") else list(table)


def _lookup(rows: list[dict[str, Any]], grid: Grid) -> dict[tuple[Value, ...], dict[str, Any]]:
    return {tuple(row[name] for name in grid.names): row for row in rows}


def _boundary(ax: Any, stable: np.ndarray) -> None:
    """Draw the edges between predicted-stable and refused cells (NaN: unknown)."""
    ny, nx = stable.shape
    label = "hic.control.stability boundary"
    for j, i in itertools.product(range(ny), range(nx)):
        if np.isnan(stable[j, i]):
            continue
        if i + 1 < nx and not np.isnan(stable[j, i + 1]) and stable[j, i] != stable[j, i + 1]:
            ax.plot([i + 0.5, i + 0.5], [j - 0.5, j + 0.5], "k-", lw=2.5, label=label)
            label = "_"
        if j + 1 < ny and not np.isnan(stable[j + 1, i]) and stable[j, i] != stable[j + 1, i]:
            ax.plot([i - 0.5, i + 0.5], [j + 0.5, j + 0.5], "k-", lw=2.5, label=label)
            label = "_"


def plot_heat_map(
    table: Any,
    grid: Grid,
    x: str,
    y: str,
    path: str | Path,
    *,
    metric: str | None = None,
    at: Mapping[str, Value] | None = None,
    title: str | None = None,
) -> Path:
    """One heat map of the sweep over parameters ``x`` × ``y`` (see the module docstring).

    Args:
        table: The sweep's table (a ``pyarrow.Table`` or a list of row dicts).
        grid: The sweep's grid.
        x: Parameter along the columns.
        y: Parameter along the rows.
        path: Image file to write.
        metric: A numeric column to show instead of the outcome.
        at: Values of the other swept parameters (default: each one's first).
        title: Title of the figure (default: what it shows).

    Returns:
        The path written.

    Raises:
        InvalidParameter: On a parameter that is not swept, or a bad ``at`` value.
        MissingDependency: If matplotlib is not installed.
    """
    plt = _pyplot()
    x_axis, y_axis = grid.axis(x), grid.axis(y)
    fixed = {axis.name: axis.values[0] for axis in grid.axes if axis.name not in (x, y)}
    for name, value in (at or {}).items():
        if value not in grid.axis(name).values:
            raise InvalidParameter("at", f"a value of {name} in the grid", repr(value))
        fixed[name] = value
    cells = _lookup(_rows(table), grid)
    shape = (len(y_axis.values), len(x_axis.values))
    stable, shown = np.full(shape, np.nan), np.full(shape, np.nan)
    refused = []
    for (j, yv), (i, xv) in itertools.product(enumerate(y_axis.values), enumerate(x_axis.values)):
        values = {**fixed, x: xv, y: yv}
        row = cells.get(tuple(values[name] for name in grid.names))
        if row is None:
            continue
        if row["predicted_stable"] is not None:
            stable[j, i] = float(row["predicted_stable"])
            if not row["predicted_stable"]:
                refused.append((i, j))
        if metric is None:
            shown[j, i] = OUTCOMES.index(row["outcome"])
        elif row.get(metric) is not None:
            shown[j, i] = float(row[metric])
    figure, ax = plt.subplots(figsize=(1.2 + 0.9 * max(4, shape[1]), 1.6 + 0.7 * max(4, shape[0])))
    if metric is None:
        from matplotlib.colors import BoundaryNorm, ListedColormap
        from matplotlib.patches import Patch

        colours = ListedColormap([OUTCOME_COLOURS[o] for o in OUTCOMES])
        norm = BoundaryNorm(np.arange(len(OUTCOMES) + 1) - 0.5, len(OUTCOMES))
        ax.imshow(shown, origin="lower", cmap=colours, norm=norm, aspect="auto")
        present = sorted({int(v) for v in shown[~np.isnan(shown)]})
        handles = [Patch(color=OUTCOME_COLOURS[OUTCOMES[k]], label=OUTCOMES[k]) for k in present]
    else:
        image = ax.imshow(shown, origin="lower", cmap="viridis", aspect="auto")
        figure.colorbar(image, ax=ax, label=metric)
        handles = []
    if refused:
        ax.plot(*zip(*refused, strict=True), "kx", ms=7, label="refused by hic.control.stability")
    _boundary(ax, stable)
    ax.set_xticks(range(shape[1]), [_fmt(v) for v in x_axis.values], rotation=45)
    ax.set_yticks(range(shape[0]), [_fmt(v) for v in y_axis.values])
    ax.set_xlabel(PARAMETERS[x].axis_label() + (" (log)" if x_axis.log else ""))
    ax.set_ylabel(PARAMETERS[y].axis_label() + (" (log)" if y_axis.log else ""))
    line_handles, _ = ax.get_legend_handles_labels()
    ax.legend(
        handles=handles + line_handles, fontsize=7, loc="upper left", bbox_to_anchor=(1.02, 1.0)
    )
    where = ", ".join(f"{k} = {_fmt(v)}" for k, v in fixed.items())
    ax.set_title(title or f"{metric or 'outcome'}" + (f" at {where}" if where else ""), fontsize=9)
    figure.tight_layout()
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(target, dpi=110)
    plt.close(figure)
    return target


def plot_heat_maps(
    table: Any, grid: Grid, directory: str | Path, *, metric: str | None = None
) -> list[Path]:
    """:func:`plot_heat_map` for every pair of swept parameters with 2+ values.

    Writes ``map_<x>__<y>.png`` (``map_<x>__<y>__<metric>.png``) under ``directory``.
    """
    names = [axis.name for axis in grid.axes if len(axis.values) > 1]
    suffix = f"__{metric}" if metric else ""
    return [
        plot_heat_map(
            table, grid, x, y, Path(directory) / f"map_{x}__{y}{suffix}.png", metric=metric
        )
        for x, y in itertools.combinations(names, 2)
    ]


def agreement(rows: Sequence[dict[str, Any]]) -> dict[str, int]:
    """Counts of prediction against simulation over the simulated cells.

    Keys ``stable_settled``, ``stable_not_settled``, ``refused_settled`` and
    ``refused_not_settled`` (failed and unsimulated cells are left out);
    prediction and simulation agree on ``stable_settled + refused_not_settled``.
    """
    counts = dict.fromkeys(
        ("stable_settled", "stable_not_settled", "refused_settled", "refused_not_settled"), 0
    )
    for row in rows:
        if row["outcome"] in ("failed", "refused") or row["predicted_stable"] is None:
            continue
        predicted = "stable" if row["predicted_stable"] else "refused"
        simulated = "settled" if row["outcome"] == "settled" else "not_settled"
        counts[f"{predicted}_{simulated}"] += 1
    return counts


def plot_agreement(table: Any, grid: Grid, path: str | Path) -> Path:
    """How often prediction and simulation agree: overall, and per value of each parameter.

    Left: the confusion matrix (predicted stable / refused against simulated
    settled / not). Right: the fraction of agreeing cells at each value of
    each swept parameter (over the others).

    Raises:
        MissingDependency: If matplotlib is not installed.
    """
    plt = _pyplot()
    rows = _rows(table)
    counts = agreement(rows)
    axes_shown = [axis for axis in grid.axes if len(axis.values) > 1]
    figure, axes = plt.subplots(
        1, 1 + len(axes_shown), figsize=(4.2 + 3.4 * len(axes_shown), 3.6), squeeze=False
    )
    ax = axes[0, 0]
    matrix = np.array(
        [
            [counts["stable_settled"], counts["stable_not_settled"]],
            [counts["refused_settled"], counts["refused_not_settled"]],
        ]
    )
    ax.imshow(matrix, cmap="Blues")
    for (j, i), count in np.ndenumerate(matrix):
        ax.text(i, j, str(count), ha="center", va="center", fontsize=12)
    ax.set_xticks([0, 1], ["settled", "not settled"])
    ax.set_yticks([0, 1], ["stable", "refused"])
    ax.set_xlabel("simulation")
    ax.set_ylabel("hic.control.stability")
    total = int(matrix.sum())
    agree = counts["stable_settled"] + counts["refused_not_settled"]
    share = f"{agree / total:.0%}" if total else "—"
    ax.set_title(f"agree on {agree} of {total} cells ({share})", fontsize=9)
    for ax, axis in zip(axes[0, 1:], axes_shown, strict=True):
        fractions = []
        for value in axis.values:
            part = agreement([row for row in rows if row[axis.name] == value])
            n = sum(part.values())
            ok = part["stable_settled"] + part["refused_not_settled"]
            fractions.append(ok / n if n else math.nan)
        ax.bar(range(len(axis.values)), fractions, color="tab:blue")
        ax.set_xticks(range(len(axis.values)), [_fmt(v) for v in axis.values], rotation=45)
        ax.set_ylim(0.0, 1.05)
        ax.set_xlabel(PARAMETERS[axis.name].axis_label())
        ax.set_ylabel("agreement")
    figure.tight_layout()
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(target, dpi=110)
    plt.close(figure)
    return target


__all__ = ["OUTCOME_COLOURS", "agreement", "plot_agreement", "plot_heat_map", "plot_heat_maps"]
