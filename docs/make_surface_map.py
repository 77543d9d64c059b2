"""The robustness map of a wrong prior: docs/surface_map.png and docs/surface_map.csv.

The paper's arm (hic sweep paper) with μ = 0.3 and σ = 0.5 N, its
controller given a prior of the plane tilted −20°…20° and moved
−30…30 mm (positive: into the material, contact comes early), taken as
exact (``surface_mode=prior``) or estimated online (``estimate``, stating
the error plus 5° and 5 mm as its uncertainty), for the model-based law
on a perfect model and the DOB on half the masses. The same as::

    hic sweep paper --law dob --mass-scale 0.5 --grid surface_tilt_deg=-20:20:9 \\
        --grid surface_offset_mm=-30:30:7 --grid surface_mode=prior,estimate \\
        --grid friction=0.3 --grid force_noise=0.5 --out build/surface_map_dob

Each panel shows the steady force error [N] (over the last 0.5 s); a red
cross marks a cell that lost contact, a white dot one that held it but did
not settle (RMS error above 10 % of λ_d). Needs ``pip install 'hic[sweep,plot]'``;
about two minutes on two cores.

    python docs/make_surface_map.py
"""

from __future__ import annotations

import argparse
import csv
from pathlib import Path

from hic.apps.sweep import sweep
from hic.apps.sweep.bases import PaperBase

DOCS = Path(__file__).resolve().parent
GRID = [
    "surface_tilt_deg=-20:20:9",
    "surface_offset_mm=-30:30:7",
    "surface_mode=prior,estimate",
    "friction=0.3",
    "force_noise=0.5",
]
LAWS = {"model_based": 1.0, "dob": 0.5}
"""The law of each row of panels and its nominal mass scale (the paper's cases)."""


def run(out: Path, workers: int | None, serial: bool) -> list[dict[str, object]]:
    """Both sweeps' rows, with the law."""
    rows: list[dict[str, object]] = []
    for law, scale in LAWS.items():
        result = sweep(
            PaperBase(law=law, mass_scale=scale),
            GRID,
            out / law,
            scheduler="serial" if serial else None,
            workers=workers,
            progress=True,
        )
        print(f"{law}: {result.cells} cells in {result.wall_time_s:.0f} s: {result.counts}")
        for row in result.table.to_pylist():
            rows.append({"law": law, **row})
    return rows


def figure(rows: list[dict[str, object]], path: Path) -> None:
    """Force error over tilt × offset, prior against estimate, one row per law."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.colors import LogNorm

    tilts = sorted({float(r["surface_tilt_deg"]) for r in rows})
    offsets = sorted({float(r["surface_offset_mm"]) for r in rows})
    panels, axes = plt.subplots(
        len(LAWS), 2, figsize=(10, 4.2 * len(LAWS)), squeeze=False, constrained_layout=True
    )
    norm = LogNorm(vmin=0.1, vmax=100.0)
    image = None
    for i, law in enumerate(LAWS):
        for j, mode in enumerate(("prior", "estimate")):
            grid = np.full((len(offsets), len(tilts)), np.nan)
            lost, unsettled = [], []
            for r in rows:
                if r["law"] != law or r["surface_mode"] != mode:
                    continue
                a = offsets.index(float(r["surface_offset_mm"]))
                b = tilts.index(float(r["surface_tilt_deg"]))
                error = r["steady_force_error_n"]
                grid[a, b] = max(float(error), 0.1) if error is not None else 100.0
                if (r["contact_losses"] or 0) > 0 or r["outcome"] == "contact_lost":
                    lost.append((b, a))
                elif r["outcome"] != "settled":
                    unsettled.append((b, a))
            axis = axes[i][j]
            image = axis.imshow(grid, origin="lower", cmap="viridis", norm=norm, aspect="auto")
            for b, a in lost:
                axis.plot(b, a, "x", color="red", markersize=9, markeredgewidth=2)
            for b, a in unsettled:
                axis.plot(b, a, "o", color="white", markersize=5)
            axis.set_xticks(range(len(tilts)), [f"{t:g}" for t in tilts])
            axis.set_yticks(range(len(offsets)), [f"{o:g}" for o in offsets])
            axis.set_xlabel("prior tilt [deg]")
            axis.set_ylabel("prior offset [mm]")
            label = "prior taken as exact" if mode == "prior" else "EstimatedSurface"
            axis.set_title(f"{law}: {label}", fontsize=10)
    if image is not None:
        panels.colorbar(image, ax=axes, label="steady force error [N]", shrink=0.8)
    panels.savefig(path, dpi=110)
    plt.close(panels)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, default=DOCS.parent / "build" / "surface_map")
    parser.add_argument("--workers", type=int, default=None, help="LocalCluster workers (cores)")
    parser.add_argument("--serial", action="store_true", help="run in this process")
    args = parser.parse_args()
    rows = run(args.out, args.workers, args.serial)
    keep = [
        "law",
        "surface_tilt_deg",
        "surface_offset_mm",
        "surface_mode",
        "outcome",
        "steady_force_error_n",
        "contact_losses",
        "first_contact_time_s",
        "impact_speed_m_s",
    ]
    with (DOCS / "surface_map.csv").open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=keep, extrasaction="ignore")
        writer.writeheader()
        writer.writerows(sorted(rows, key=lambda r: [str(r[k]) for k in keep[:4]]))
    figure(rows, DOCS / "surface_map.png")
    for law in LAWS:
        for mode in ("prior", "estimate"):
            cells = [r for r in rows if r["law"] == law and r["surface_mode"] == mode]
            held = [
                r for r in cells if r["outcome"] == "settled" and not (r["contact_losses"] or 0)
            ]
            print(f"{law:12s} {mode:9s} held contact and settled in {len(held)}/{len(cells)}")


if __name__ == "__main__":
    main()
