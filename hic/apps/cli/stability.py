"""``hic stability``: the discrete-time contact stability of given gains.

The analysis is :mod:`hic.control.stability`.

Prints the spectral radius, damping ratio and margin of the sampled contact
loop, the stable B_fd interval and the largest stable k_e; ``--damping-ratio``
designs B_fd instead of taking it; ``--plot`` draws the stability maps
k_e × B_fd and k_e × α. Exit status 0 when stable, 1 when unstable (2 on an
error, e.g. no stable B_fd for ``--damping-ratio``).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import warnings
from pathlib import Path
from typing import Any

import numpy as np

from hic.control.stability import (
    LAWS,
    ContactLoop,
    ContactStability,
    ForceDampingDesign,
    contact_stability,
    describe_instability,
    design_force_damping,
    max_stable_stiffness,
    stability_map,
    stable_damping_interval,
)
from hic.exceptions import (
    ContactStabilityWarning,
    InvalidParameter,
    MissingDependency,
    UnstableContact,
)

PAPER_NORMAL_INERTIA = 0.369
"""Inertia of the contact mode of the paper's 2-link arm (``robots/planar_2link``) where
the study's path first meets 5x + y − 2 = 0, at (0.374, 0.131) m [kg]: 0.3688 =
1/(n̂ᵀ W⁻¹ n̂) (:func:`~hic.control.stability.effective_normal_inertia`), computed once with
hic; n̂ᵀ W n̂ there is 0.494 kg. The arm's closed loop loses contact between
B_fd = 330 and 360 N s/m, as 0.369 kg predicts (335) and 0.494 kg does not (460)."""


def add_stability_parser(commands: argparse._SubParsersAction) -> None:
    """Register the ``stability`` sub-command on ``commands``."""
    parser = commands.add_parser(
        "stability",
        help="contact stability of gains at the control period",
        description="Discrete-time stability of the contact mode along n̂ "
        "(hic.control.stability): the "
        "plant held over the control period (exact ZOH), Eq. (14) or the DOB of Eqs. (15)-(19) "
        "sampled, the wall acting continuously. Defaults: the paper's point (T = 2 ms, α = 0.8, "
        "B_fd = 100 N s/m, k_e = 1e5 N/m, W_nn = 0.369 kg of the 2-link arm at first contact). "
        "Exit status: 0 stable, 1 unstable (over the whole of any range), 2 on an error.",
    )
    add = parser.add_argument
    add("--law", choices=LAWS, default="model_based", help="control law (default: %(default)s)")
    add("--control-rate", type=float, default=500.0, help="control rate [Hz] (default: 500)")
    add("--alpha", type=float, default=0.8, help="α of Eq. (10) (default: %(default)s)")
    damping = parser.add_mutually_exclusive_group()
    damping.add_argument(
        "--damping-force", type=float, default=None, help="B_fd [N s/m] (default: 100)"
    )
    damping.add_argument(
        "--damping-ratio",
        type=float,
        default=None,
        help="design B_fd for this discrete damping ratio ζ in (0, 1], worst case over the ranges",
    )
    stiffness = parser.add_mutually_exclusive_group()
    stiffness.add_argument(
        "--environment-stiffness", type=float, default=None, help="k_e [N/m] (default: 1e5)"
    )
    stiffness.add_argument(
        "--stiffness-range", type=float, nargs=2, metavar=("LO", "HI"), help="k_e range [N/m]"
    )
    inertia = parser.add_mutually_exclusive_group()
    inertia.add_argument(
        "--normal-inertia",
        type=float,
        default=None,
        help="inertia of the contact mode along n̂ [kg]; for a multi-axis arm "
        "1/(n̂ᵀ W⁻¹ n̂), hic.control.stability.effective_normal_inertia (default: 0.369, the paper "
        "arm's at first contact, computed once with hic; its n̂ᵀ W n̂ is 0.494)",
    )
    inertia.add_argument(
        "--inertia-range", type=float, nargs=2, metavar=("LO", "HI"), help="W_nn range [kg]"
    )
    add(
        "--mass-scale",
        type=float,
        default=1.0,
        help="nominal-model masses as a multiple of the true ones, Ŵ/W of the DOB "
        "(default: %(default)s; unused by model_based)",
    )
    add("--q-cutoff", type=float, default=60.0, help="Q-filter −3 dB frequency [Hz] (default: 60)")
    add("--delay-ticks", type=int, default=0, help="force-sample delay [ticks] (default: 0)")
    add("--json", type=Path, default=None, metavar="FILE", help="write the analysis as JSON")
    add(
        "--plot",
        type=Path,
        default=None,
        metavar="FILE",
        help="draw the maps k_e × B_fd and k_e × α, stable region shaded, the point marked "
        "(needs matplotlib: pip install 'hic[plot]')",
    )


def _samples(
    flag: str, value: float | None, bounds: list[float] | None, default: float, count: int
) -> list[float]:
    """The value (or default), or ``count`` log-spaced samples of ``bounds``."""
    if bounds is None:
        return [default if value is None else value]
    low, high = bounds
    if not (math.isfinite(low) and math.isfinite(high) and 0.0 < low <= high):
        raise InvalidParameter(flag, "LO HI with 0 < LO <= HI", f"{low} {high}")
    return [float(x) for x in np.geomspace(low, high, 1 if low == high else count)]


def run_stability_command(args: argparse.Namespace) -> int:
    """Run ``hic stability``: print the analysis; 0 if stable, 1 if not."""
    if not (math.isfinite(args.control_rate) and args.control_rate > 0.0):
        raise InvalidParameter("--control-rate", "a finite rate > 0 [Hz]", repr(args.control_rate))
    period = 1.0 / args.control_rate
    stiffnesses = _samples(
        "--stiffness-range", args.environment_stiffness, args.stiffness_range, 1e5, 7
    )
    inertias = _samples(
        "--inertia-range", args.normal_inertia, args.inertia_range, PAPER_NORMAL_INERTIA, 5
    )
    stiffness_spec = tuple(args.stiffness_range) if args.stiffness_range else stiffnesses[0]
    inertia_spec = tuple(args.inertia_range) if args.inertia_range else inertias[0]
    design: ForceDampingDesign | None = None
    if args.damping_ratio is not None:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ContactStabilityWarning)
            design = design_force_damping(
                args.damping_ratio,
                args.alpha,
                stiffness_spec,
                inertia_spec,
                period,
                law=args.law,
                nominal_inertia_ratio=args.mass_scale,
                q_cutoff_hz=args.q_cutoff,
                delay_ticks=args.delay_ticks,
            )
        for warning in caught:
            print(f"hic: warning: {warning.message}", file=sys.stderr)
        damping = design.damping_force
    else:
        damping = 100.0 if args.damping_force is None else args.damping_force
    loops = [
        ContactLoop(
            period,
            k,
            args.alpha,
            damping,
            w,
            law=args.law,
            nominal_inertia_ratio=args.mass_scale,
            q_cutoff_hz=args.q_cutoff,
            delay_ticks=args.delay_ticks,
        )
        for k in stiffnesses
        for w in inertias
    ]
    results = [contact_stability(loop) for loop in loops]
    worst = max(results, key=lambda r: r.spectral_radius)
    interval = _common_interval([stable_damping_interval(loop) for loop in loops])
    largest = min(
        max_stable_stiffness(loop) for loop in loops if loop.environment_stiffness == stiffnesses[0]
    )
    stable = all(r.stable for r in results)
    _print_report(args, worst, len(results), interval, largest, design, stable)
    if args.json is not None:
        payload = _to_dict(worst, len(results), interval, largest, design, stable)
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(json.dumps(payload, indent=2) + "\n")
        print(f"wrote {args.json}")
    if args.plot is not None:
        bounds = (stiffnesses[0], stiffnesses[-1]) if len(stiffnesses) > 1 else None
        plot_stability_maps(worst.loop, args.plot, stiffness_range=bounds)
        print(f"wrote {args.plot}")
    return 0 if stable else 1


def _common_interval(intervals: list[tuple[float, float] | None]) -> tuple[float, float] | None:
    """The B_fd interval stable at every sample (intersection), or None."""
    if any(interval is None for interval in intervals):
        return None
    low = max(interval[0] for interval in intervals if interval is not None)
    high = min(interval[1] for interval in intervals if interval is not None)
    return (low, high) if low < high else None


def _print_report(
    args: argparse.Namespace,
    worst: ContactStability,
    samples: int,
    interval: tuple[float, float] | None,
    largest: float,
    design: ForceDampingDesign | None,
    stable: bool,
) -> None:
    loop = worst.loop
    scope = f"worst of {samples} samples of the ranges: " if samples > 1 else ""
    print(f"hic stability ({loop.law}, T = {loop.control_period * 1e3:.4g} ms)")
    if design is not None:
        status = "reached" if design.achieved else "NOT reachable"
        print(
            f"  designed B_fd = {design.damping_force:.4g} N s/m for ζ = {design.requested_ratio:g}"
            f" ({status}; achieved ζ = {design.damping_ratio:.3g})"
        )
    print(
        f"  {scope}k_e = {loop.environment_stiffness:.4g} N/m, W_nn = {loop.normal_inertia:.4g} kg"
    )
    print(f"  spectral radius  {worst.spectral_radius:.4f}")
    print(f"  damping ratio    {worst.damping_ratio:.4f}")
    print(f"  margin           {worst.margin:+.4f}")
    if interval is None:
        print("  stable B_fd      none")
    else:
        print(f"  stable B_fd      {interval[0]:.4g} – {interval[1]:.4g} N s/m")
    limit = "none (unstable as k_e → 0 too)" if largest == 0.0 else f"{largest:.4g} N/m"
    print(f"  largest stable k_e  {limit}")
    print(f"  {'STABLE' if stable else 'UNSTABLE'}: {describe_instability(worst)}")


def _to_dict(
    worst: ContactStability,
    samples: int,
    interval: tuple[float, float] | None,
    largest: float,
    design: ForceDampingDesign | None,
    stable: bool,
) -> dict[str, Any]:
    loop = worst.loop
    fields = {
        name: getattr(loop, name)
        for name in (
            "control_period",
            "environment_stiffness",
            "alpha",
            "damping_force",
            "normal_inertia",
            "law",
            "nominal_inertia_ratio",
            "q_cutoff_hz",
            "prewarp",
            "delay_ticks",
        )
    }
    return {
        "loop": fields,
        "samples": samples,
        "stable": stable,
        "spectral_radius": worst.spectral_radius,
        "damping_ratio": worst.damping_ratio,
        "margin": worst.margin,
        "eigenvalues": [[float(z.real), float(z.imag)] for z in worst.eigenvalues],
        "stable_damping_interval": None if interval is None else list(interval),
        "max_stable_stiffness": None if math.isinf(largest) else largest,
        "design": None
        if design is None
        else {
            "damping_force": design.damping_force,
            "damping_ratio": design.damping_ratio,
            "requested_ratio": design.requested_ratio,
            "margin": design.margin,
            "achieved": design.achieved,
        },
        "description": describe_instability(worst),
    }


def plot_stability_maps(
    loop: ContactLoop,
    path: str | Path,
    *,
    both_laws: bool = False,
    stiffness_range: tuple[float, float] | None = None,
) -> Path:
    """Draw the maps k_e × B_fd and k_e × α with the stable region shaded and ``loop`` marked.

    The k_e × B_fd panel also shows the continuous-time ``B_fd = 2 √(α k_e W_nn)``
    (ζ = 1 as T → 0) and the discrete design of
    :func:`~hic.control.stability.design_force_damping` at ζ = 1 (or its best ζ).

    Args:
        loop: The point to mark; its other parameters hold across the maps.
        path: Image file to write.
        both_laws: One row per law (``loop.law`` ignored) instead of one row.
        stiffness_range: A k_e range to mark as a bar [N/m].

    Returns:
        The path written.

    Raises:
        MissingDependency: If matplotlib is not installed.
    """
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as err:
        raise MissingDependency("matplotlib", "plot") from err
    laws = LAWS if both_laws else (loop.law,)
    figure, axes = plt.subplots(len(laws), 2, figsize=(11, 4.2 * len(laws)), squeeze=False)
    k = loop.environment_stiffness * np.geomspace(1e-2, 1e3, 121)
    damping = loop.damping_force * np.geomspace(1e-2, 1e2, 121)
    alpha = np.linspace(0.05, 2.5, 100)
    for row, law in enumerate(laws):
        point = loop.with_(law=law)
        maps = (
            stability_map(point, "environment_stiffness", k, "damping_force", damping),
            stability_map(point, "environment_stiffness", k, "alpha", alpha),
        )
        for ax, grid in zip(axes[row], maps, strict=True):
            ax.contourf(grid.x, grid.y, grid.spectral_radius, levels=[0.0, 1.0], colors=["#b8e0b8"])
            ax.contour(grid.x, grid.y, grid.spectral_radius, levels=[1.0], colors="tab:green")
            ax.set_xscale("log")
            ax.set_xlabel("k_e [N/m]")
            value = getattr(point, grid.y_name)
            ax.plot(point.environment_stiffness, value, "r*", ms=14, label="given point")
            if stiffness_range is not None:
                ax.plot(stiffness_range, [value, value], "r-", lw=2)
        ax_b, ax_a = axes[row]
        ax_b.set_yscale("log")
        ax_b.set_ylabel("B_fd [N s/m]")
        ax_b.plot(
            k, 2.0 * np.sqrt(point.alpha * k * point.normal_inertia), "k--", label="2√(α k_e W_nn)"
        )
        ax_b.plot(k, _design_curve(point, k), "b-", lw=1.2, label="design ζ = 1 (or best)")
        ax_b.set_ylim(damping[0], damping[-1])
        ax_b.legend(loc="lower right", fontsize=8)
        ax_a.set_ylabel("α")
        title = (
            f"{law}, T = {point.control_period * 1e3:.3g} ms, W_nn = {point.normal_inertia:.3g} kg"
        )
        ax_b.set_title(f"{title}: stable shaded (α = {point.alpha:.3g})", fontsize=9)
        ax_a.set_title(
            f"{title}: stable shaded (B_fd = {point.damping_force:.3g} N s/m)", fontsize=9
        )
    figure.tight_layout()
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(target, dpi=120)
    plt.close(figure)
    return target


def _design_curve(loop: ContactLoop, stiffness: np.ndarray) -> np.ndarray:
    """The designed B_fd at ζ = 1 for each k_e (NaN where none is stable)."""
    values = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactStabilityWarning)
        for k in stiffness[::4]:
            try:
                design = design_force_damping(
                    1.0,
                    loop.alpha,
                    float(k),
                    loop.normal_inertia,
                    loop.control_period,
                    law=loop.law,
                    nominal_inertia_ratio=loop.nominal_inertia_ratio,
                    q_cutoff_hz=loop.q_cutoff_hz,
                    delay_ticks=loop.delay_ticks,
                    prewarp=loop.prewarp,
                )
                values.append(design.damping_force)
            except UnstableContact:  # nothing stable at this k_e
                values.append(math.nan)
    return np.interp(np.log(stiffness), np.log(stiffness[::4]), values)


__all__ = [
    "PAPER_NORMAL_INERTIA",
    "add_stability_parser",
    "plot_stability_maps",
    "run_stability_command",
]
