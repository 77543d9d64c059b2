"""Interim: step µs of the reference and compiled paths vs the bare-Pinocchio floor (no assertions).

Interleaved round by round in one process, medians over recorded closed-loop
inputs of the sphere scenario and the planar arm (in contact).

    python benchmarks/bench_fast_step.py
"""

import time
import warnings

import numpy as np
import pinocchio as pin

import hic
from hic import scenarios as sc
from hic.laws import make_law


def floor(robot):
    model, data, fid = robot.model, robot.model.createData(), robot.frame_id
    zero = np.zeros(robot.nv)

    def call(q, v):
        pin.forwardKinematics(model, data, q, v, zero)
        pin.computeJointJacobians(model, data)
        pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        pin.getFrameClassicalAcceleration(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        pin.computeMinverse(model, data, q)
        pin.nonLinearEffects(model, data, q, v)

    return call


def record(name, law):
    recorded = []

    class Recorder(hic.HybridImpedanceController):
        def compute(self, q, v, force, reference):
            out = super().compute(q, v, force, reference)
            if out.in_contact:
                recorded.append((q.copy(), v.copy(), np.array(force, float), reference))
            return out

    original = sc.HybridImpedanceController
    sc.HybridImpedanceController = Recorder
    try:
        prepared = sc.prepare_scenario(sc.SCENARIOS[name])
        case = sc.scenario_cases(prepared.scenario)[0 if law == "model_based" else 1]
        sc.run_scenario(prepared, case, substeps=10, duration_s=2.6)
    finally:
        sc.HybridImpedanceController = original
    return prepared, case, recorded[:400]


def main():
    warnings.simplefilter("ignore")
    print(
        f"{'scenario':<22}{'law':<12}{'floor':>8}{'fast':>8}{'ref':>8}{'fast/floor':>11}{'ref/floor':>10}"
    )
    for name in sorted(sc.SCENARIOS):
        for law in ("model_based", "dob"):
            prepared, case, inputs = record(name, law)
            robot = prepared.robot
            nominal = robot if case.mass_scale == 1.0 else robot.with_mass_scale(case.mass_scale)
            posture = (
                hic.NullSpacePosture(nominal, prepared.q_start)
                if robot.task_dimension < robot.nv
                else None
            )
            kw = dict(law=make_law(law), posture=posture)
            fast = hic.HybridImpedanceController(
                nominal, prepared.scenario.surface, prepared.gains, fast=True, **kw
            )
            kw["law"] = make_law(law)
            ref = hic.HybridImpedanceController(
                nominal, prepared.scenario.surface, prepared.gains, **kw
            )
            fl = floor(nominal)
            times = {"floor": [], "fast": [], "ref": []}
            for _ in range(3):
                for q, v, f, r in inputs:
                    t = time.perf_counter()
                    fl(q, v)
                    times["floor"].append(time.perf_counter() - t)
                    t = time.perf_counter()
                    fast.compute(q, v, f, r)
                    times["fast"].append(time.perf_counter() - t)
                    t = time.perf_counter()
                    ref.compute(q, v, f, r)
                    times["ref"].append(time.perf_counter() - t)
            med = {k: 1e6 * float(np.median(x)) for k, x in times.items()}
            print(
                f"{name:<22}{law:<12}{med['floor']:>8.1f}{med['fast']:>8.1f}{med['ref']:>8.1f}"
                f"{med['fast'] / med['floor']:>11.2f}{med['ref'] / med['floor']:>10.1f}"
            )


if __name__ == "__main__":
    main()
