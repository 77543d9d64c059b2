"""The sentences of the analysis: what is unstable, and which B_fd, α or T would not be."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from hic.control.stability.boundary import (
    _SEARCH_PER_DECADE,
    _damping_scale,
    stable_damping_interval,
)
from hic.control.stability.loop import ContactLoop, ContactStability, _spectrum
from hic.control.stability.worst_case import _best_damping, _WorstCase


def _period_text(period: float) -> str:
    return f"{period * 1e3:.3g} ms"


def _spec_text(value: float | tuple[float, float]) -> str:
    """A value or a ``(low, high)`` range, 3 significant digits."""
    if isinstance(value, (tuple, list)):
        return "–".join(f"{float(v):.3g}" for v in value)
    return f"{float(value):.3g}"


def _alternatives(loop: ContactLoop, worst: _WorstCase) -> str:
    """What would be stable when no B_fd is: the nearest α, or the longest shorter T."""
    scale = _damping_scale(loop, float(worst.stiffness.max()), float(worst.inertia.max()))
    grid = scale * np.logspace(-6.0, 3.0, 9 * _SEARCH_PER_DECADE + 1)
    options = []
    alphas = np.geomspace(0.01, 4.0, 53)
    radius, _ = _spectrum(
        loop,
        worst.stiffness[None, None, :],
        alphas[:, None, None],
        grid[None, :, None],
        worst.inertia[None, None, :],
    )
    stable_alphas = alphas[(radius.max(axis=2) < 1.0).any(axis=1)]
    if stable_alphas.size:
        nearest = stable_alphas[np.argmin(np.abs(np.log(stable_alphas / loop.alpha)))]
        options.append(f"α = {nearest:.2g}")
    for step in range(1, 21):
        period = loop.control_period * 2.0 ** (-step / 2.0)
        shorter = _WorstCase(replace(loop, control_period=period), worst.stiffness, worst.inertia)
        if (shorter(grid)[1] > 0.0).any():
            options.append(f"T = {_period_text(period)} ({1.0 / period:.4g} Hz)")
            break
    if not options:
        return "no α in [0.01, 4] and no T down to T/1000 would be stable either"
    return " or ".join(options) + " would be stable"


def _loop_text(loop: ContactLoop) -> str:
    """``k_e = …, α = …, W_nn = … at T = …`` plus the DOB and delay settings."""
    text = (
        f"k_e = {loop.environment_stiffness:.3g} N/m, α = {loop.alpha:.3g}, "
        f"W_nn = {loop.normal_inertia:.3g} kg at T = {_period_text(loop.control_period)}"
    )
    if loop.law == "dob":
        text += f" (DOB, Ŵ/W = {loop.nominal_inertia_ratio:.3g}, Q {loop.q_cutoff_hz:.3g} Hz)"
    if loop.delay_ticks:
        text += f" with the force {loop.delay_ticks} tick(s) late"
    return text


def describe_instability(stability: ContactStability) -> str:
    """One sentence on a loop's stability, for warnings and errors.

    Says which limit is broken and what would be stable: the stable B_fd
    interval and a good value in it, or, when no B_fd is stable at this α
    and k_e, an α or a shorter T that would be.

    Args:
        stability: A result of :func:`contact_stability`.

    Returns:
        The sentence (for a stable loop, its margin and damping ratio).
    """
    loop = stability.loop
    where = f"damping_force = {loop.damping_force:.3g} N s/m with {_loop_text(loop)}"
    numbers = f"spectral radius {stability.spectral_radius:.3g}, margin {stability.margin:.3g}"
    if stability.stable:
        return f"{where} is stable ({numbers}, ζ = {stability.damping_ratio:.3g})"
    interval = stable_damping_interval(loop)
    worst = _WorstCase(
        loop, np.array([loop.environment_stiffness]), np.array([loop.normal_inertia])
    )
    if interval is None:
        return (
            f"{where} is unstable ({numbers}); no B_fd is stable at α = {loop.alpha:.3g} and "
            f"k_e = {loop.environment_stiffness:.3g} N/m; {_alternatives(loop, worst)}"
        )
    low, high = interval
    grid = np.geomspace(max(low, high * 1e-6), min(high, low * 1e6 if low else high), 60)
    example = _best_damping(worst, grid, worst(grid)[0])
    if low == 0.0:
        span = f"below {high:.3g} N s/m"
    elif math.isinf(high):
        span = f"above {low:.3g} N s/m"
    else:
        span = f"{low:.3g}–{high:.3g} N s/m"
    return f"{where} is unstable ({numbers}); stable B_fd: {span}, e.g. {example:.3g}"


__all__ = ["describe_instability"]
