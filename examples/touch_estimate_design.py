"""Touch, estimate, design, run again: B_fd for the contact stiffness measured from a first touch.

The paper's arm presses 20 N on its plane (hic.apps.study), whose true
stiffness is ``--true-stiffness`` (1e5 N/m). The user does not know it and
guesses ``--guess`` (1e4 N/m):

1. touch: B_fd designed in discrete time for the guess at ζ = 1
   (hic.force_damping_for_ratio, with the contact's W_nn), and a first run
   with it, through a sensor with noise (σ 0.05 N, encoders 1e-6 rad);
2. estimate: k_e from that run's log (hic.logs.stiffness.estimate_contact_stiffness:
   the measured λ against the penetration δ of the controller's model),
   with its 95 % interval; the online estimator
   (hic.control.stiffness_estimator.OnlineStiffness) ran alongside;
3. design: B_fd again, worst case over the estimate's interval (or give
   the interval to hic.ScheduledGains, which designs B_fd at every tick);
4. run again, and print both runs' overshoot and settling of λ.

    python examples/touch_estimate_design.py
    python examples/touch_estimate_design.py --true-stiffness 1e4 --guess 1e5   # over-damped
"""

from __future__ import annotations

import argparse
import dataclasses
import warnings

import numpy as np

import hic
import hic.apps.study
import hic.sim
from hic.control.stiffness_estimator import OnlineStiffness
from hic.logs.stiffness import StiffnessEstimateFailed, estimate_contact_stiffness

SURFACE = hic.apps.study.PAPER_SURFACE  # φ = 5x + y − 2
MASS_SCALE = {"model_based": 1.0, "dob": 0.5}  # the study's nominal models
SETTLING_BAND = 0.05  # λ within 5 % of λ_d


def touch(
    config: hic.apps.study.StudyConfig, law: str, damping_force: float
) -> tuple[hic.SimulationLog, OnlineStiffness]:
    """One run with ``damping_force``; its log carries the controller's positions."""
    online = OnlineStiffness(SURFACE)
    positions: list[np.ndarray] = []

    def on_tick(tick: hic.sim.Tick) -> None:
        position = tick.output.dynamics.position  # what the controller computed [m]
        positions.append(np.array(position))
        online.update(position, tick.output.force_normal, tick.output.in_contact)

    run = dataclasses.replace(config, damping_force=damping_force)
    result = hic.apps.study.run_case(
        run, hic.apps.study.single_case(law, MASS_SCALE[law]), on_tick=on_tick
    )
    return dataclasses.replace(result.log, position=np.array(positions)), online


def response(log: hic.SimulationLog, force_desired: float) -> tuple[float, float | None]:
    """Overshoot of λ over λ_d [%] and settling time into ±5 % after touchdown [s] (None: never)."""
    first = int(np.argmax(log.force_normal > 0.0))
    force = log.force_normal[first:]
    outside = np.flatnonzero(np.abs(force - force_desired) > SETTLING_BAND * force_desired)
    if len(outside) and outside[-1] == len(force) - 1:
        settling = None
    else:
        settling = (
            0.0 if not len(outside) else float(log.time[first + outside[-1] + 1] - log.time[first])
        )
    return 100.0 * (force.max() - force_desired) / force_desired, settling


def design(
    study: hic.apps.study.StudyConfig,
    law: str,
    stiffness: float | tuple[float, float],
    normal_inertia: float,
    damping_ratio: float,
) -> float:
    """B_fd [N s/m] at ζ for k_e (a value or a range (low, high)), the law and its model error."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # "ζ not reachable" (the DOB): the best ζ is returned
        return hic.force_damping_for_ratio(
            damping_ratio,
            study.alpha,
            stiffness,
            normal_inertia,
            control_period=study.control_period,
            law=law,
            nominal_inertia_ratio=MASS_SCALE[law],
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--true-stiffness", type=float, default=1e5, help="k_e of the plant [N/m]")
    parser.add_argument("--guess", type=float, default=1e4, help="the user's k_e [N/m]")
    parser.add_argument("--law", choices=["model_based", "dob", "both"], default="both")
    parser.add_argument("--damping-ratio", type=float, default=1.0, help="ζ of the design")
    parser.add_argument("--duration", type=float, default=1.8, help="[s]; contact at 1.33 s")
    args = parser.parse_args()
    study = hic.apps.study.StudyConfig(
        environment_stiffness=args.true_stiffness,
        duration_s=args.duration,
        sensor_faults=hic.sim.SensorFaults(force_noise=0.05, position_noise=1e-6, seed=1),
    )
    inertia = hic.apps.study.first_contact_inertia(study)  # W_nn [kg]
    laws = ["model_based", "dob"] if args.law == "both" else [args.law]
    print(f"true k_e = {args.true_stiffness:.3g} N/m, guessed {args.guess:.3g} N/m")
    print(f"W_nn = {inertia:.3f} kg at the first contact")
    rows, notes = [], []
    for law in laws:
        guessed = design(study, law, args.guess, inertia, args.damping_ratio)
        log, online = touch(study, law, guessed)
        try:
            estimate = estimate_contact_stiffness(log, SURFACE)
        except StiffnessEstimateFailed as err:  # e.g. a --duration that ends before contact
            notes.append(f"{law}: no estimate, the guess stays: {err}")
            continue
        interval = (estimate.low, estimate.high)
        measured = design(study, law, interval, inertia, args.damping_ratio)
        again, _ = touch(study, law, measured)
        for label, stiffness, damping, run in (
            ("1: guess", f"{args.guess:.3g}", guessed, log),
            ("2: estimate", f"{estimate.low:.4g} … {estimate.high:.4g}", measured, again),
        ):
            overshoot, settling = response(run, study.force_desired)
            shown = "never" if settling is None else f"{1e3 * settling:.0f}"
            rows.append(
                f"| {law} | {label} | {stiffness} | {damping:.1f} | {overshoot:.1f} | {shown} |"
            )
        online_text = "none" if online.stiffness is None else f"{online.stiffness:.4g} N/m"
        notes.append(
            f"{law}: estimated k_e = {estimate.stiffness:.4g} N/m, 95 % [{estimate.low:.4g}, "
            f"{estimate.high:.4g}], from {estimate.samples} rows; online {online_text}"
        )
    print("\n".join(notes))
    print("| law | run | k_e designed for [N/m] | B_fd [N s/m] | overshoot [%] | settling [ms] |")
    print("|---|---|---|---|---|---|")
    print("\n".join(rows))


if __name__ == "__main__":
    main()
