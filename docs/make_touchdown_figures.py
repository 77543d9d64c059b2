"""One clean switch at touchdown: the figure and numbers of the release (issue 22, item 2).

    python docs/make_touchdown_figures.py      # about 10 s

The Panda (pose task, 500 Hz, the DOB law and the model-based one, λ_d =
10 N) touches a table in two plants where σ of Eq. (11) flickers at
touchdown:

- **MuJoCo, a soft pad of many contact points** (:func:`soft_pad_run`): the
  tool is an 8 × 8 grid of 3 mm spheres over 4 cm, tilted 0.3°, with a soft
  ``solref = (0.2, 1)``; the load moves among 15–64 contact points. A soft
  MuJoCo contact answers the commanded force at once: each switch to the
  force row's damping B_fd brakes the arm and the contact force read back
  drops to zero for a tick, so the symmetric test hands the normal back to
  position control, which pushes in again (the chatter of the issue). The
  loop is MuJoCo's own (``mj_step``), the force the sum of the pad's contact
  forces, as a wrist sensor would read it.
- **hic's plant, a bouncing approach** (:func:`bouncing_run`): a table of
  k_e = 1e6 N/m under gains designed for 3e4 N/m (the soft pad the user
  guessed); the arm bounces off it at touchdown, three times or more.

Each runs with today's options (no dwell: the robust defaults; thresholds
of 0.5 N and 2 N; a 10 ms dwell) and with :meth:`hic.ContactDetection.touchdown`
(switch on at once, off only after λ has stayed below the off-threshold for
50 ms or the end effector is clearly off the surface). The figure shows the
true λ and σ around touchdown, the switches and the impact peak (the
largest true λ within :data:`PEAK_WINDOW_S` of the first contact) of every
option. Writes ``docs/touchdown_switch.png`` and ``docs/touchdown_switch.json``.
Needs matplotlib and mujoco (``pip install 'hic[plot,mujoco]'``). The tests
tests/test_contact_touchdown_plant.py and tests/test_contact_touchdown_mujoco.py
run the same scenes.
"""

from __future__ import annotations

import json
import math
import warnings
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin

import hic
import hic.control.stability

DOCS = Path(__file__).resolve().parent
TABLE_HEIGHT = 0.30  # [m]
PERIOD = 1.0 / 500.0  # control period T [s]
FORCE = 10.0  # λ_d [N]
DEPTH = 0.003  # the path lies this far into the table [m]
READY = (0.0, -0.785398, 0.0, -2.35619, 0.0, 1.5707, 0.785398)  # the Panda's ready pose [rad]
LINE = ((0.45, -0.05), (0.45, 0.10))  # the path on the table, x, y [m]
MASS_SCALE = 0.8  # the controller's model: the true masses x 0.8
DAMPING_RATIO = {"dob": 0.4, "model_based": 1.0}  # ζ of the contact mode, at the guessed k_e
BOUNCING_STIFFNESS = 1.0e6
"""k_e of the table on hic's plant [N/m] ..."""
BOUNCING_GUESS = 3.0e4
"""... and the k_e its gains are designed for (a soft pad's, the issue's guess) [N/m]."""
PEAK_WINDOW_S = 0.2
"""The impact peak is the largest true λ within this long after the first contact [s]."""
TOUCHDOWN_WINDOW_S = 0.3
"""Switches at touchdown are those within this long after the first contact [s]."""

OPTIONS: dict[str, hic.ContactDetection] = {
    "no dwell": hic.ContactDetection(),
    "0.5 N threshold": hic.ContactDetection(on_threshold=0.5, off_threshold=0.5),
    "2 N threshold": hic.ContactDetection(on_threshold=2.0, off_threshold=2.0),
    "10 ms dwell": hic.ContactDetection(dwell_s=0.01),
    "touchdown() (50 ms release)": hic.ContactDetection.touchdown(),
}
"""Today's options (the first four) and the release."""
TODAY = tuple(list(OPTIONS)[:4])
"""The options of today, among which the best impact peak is taken."""
MAX_SWITCHES_GOAL = 3
"""The issue's goal: at most this many switches at touchdown..."""
MAX_PEAK_RATIO_GOAL = 1.2
"""... with an impact peak at most this many times the best of today's options."""


class SoftPad(NamedTuple):
    """The MuJoCo pad: an ``rows`` × ``rows`` grid of spheres on the end effector."""

    rows: int = 8
    width_m: float = 0.04  # the grid's side [m]
    radius_m: float = 0.003  # each sphere's [m]
    tilt_deg: float = 0.3  # the pad's tilt to the table, about x [deg]
    solref: tuple[float, float] = (0.2, 1.0)  # MuJoCo's (time constant [s], damping ratio)
    solimp: tuple[float, float, float] = (0.9, 0.95, 0.001)
    armature: float = 0.1  # every joint's reflected rotor inertia [kg m²]
    joint_damping: float = 1.0  # every joint's viscous friction [N m s/rad]
    substeps: int = 2  # MuJoCo steps per control period


class Touchdown(NamedTuple):
    """One run around its touchdown."""

    log: hic.SimulationLog
    metrics: Any  # hic.logs.RunMetrics
    switches: int  # σ switches within TOUCHDOWN_WINDOW_S of the first contact
    impact_peak_n: float  # the largest true λ within PEAK_WINDOW_S of it [N]
    first_tick: int  # the first tick in true contact
    contact_points: int  # the most contact points at one tick (MuJoCo; 1 on hic's plant)
    damping_force: float  # B_fd [N s/m]


def touchdown_controller(
    robot: hic.RobotModel,
    q0: np.ndarray,
    law: str,
    stiffness_guess: float,
    detection: hic.ContactDetection,
    backend: str = "auto",
    controller_class: type[hic.HybridImpedanceController] = hic.HybridImpedanceController,
) -> hic.HybridImpedanceController:
    """The controller: B_fd designed at the guessed k_e [N/m], the model's masses x MASS_SCALE."""
    table = hic.Plane.table(TABLE_HEIGHT)
    normal = table.normal(np.zeros(3))
    inertia = robot.compute_task_dynamics(q0, np.zeros(robot.nv)).inertia
    w_nn = hic.control.stability.effective_normal_inertia(inertia, np.r_[normal, 0.0, 0.0, 0.0])
    model = robot.with_mass_scale(MASS_SCALE)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # the design at a guessed k_e (the point of the runs)
        design = hic.control.stability.design_force_damping(
            DAMPING_RATIO[law],
            0.8,
            stiffness_guess,
            w_nn,
            PERIOD,
            law=law,
            nominal_inertia_ratio=MASS_SCALE,
        )
    gains = hic.ImpedanceGains(
        alpha=0.8,
        damping_position=(80.0, 80.0, 80.0, 5.0, 5.0, 5.0),
        damping_force=design.damping_force,
        stiffness=(1600.0, 1600.0, 1600.0, 50.0, 50.0, 50.0),
    )
    return controller_class(
        model,
        table,
        gains,
        law,
        control_period=PERIOD,
        posture=hic.NullSpacePosture(model, q0),
        contact_detection=detection,
        backend=backend,
    )


def touchdown_setup(height: float, approach_s: float) -> tuple[hic.RobotModel, np.ndarray, Any]:
    """The Panda (pose), its start ``height`` [m] above the table and the trajectory.

    A min-jerk approach of ``approach_s`` [s] to the line's start, which lies
    DEPTH into the table, then the line at λ_d.
    """
    robot = hic.load_robot("panda", "pose")
    normal = hic.Plane.table(TABLE_HEIGHT).normal(np.zeros(3))
    on_table = [np.array([x, y, TABLE_HEIGHT]) for x, y in LINE]
    start, end = (point + DEPTH * normal for point in on_table)
    above = on_table[0] - height * normal
    q0 = hic.solve_position_ik(robot, above, np.array(READY))
    rotation = robot.frame_placement(q0).rotation
    line = hic.LineTrajectory(
        start, end, 2.0, start_time=approach_s + 0.4, force_normal=FORCE, rotation=rotation
    )
    return robot, q0, hic.approach_then(line, above, approach_s, start_time=0.1)


def _touchdown(log: hic.SimulationLog, points: int, damping: float) -> Touchdown:
    metrics = hic.compute_metrics(log)
    force = log.force_normal if log.force_normal_true is None else log.force_normal_true
    first = int(np.argmax(force > 0.0)) if (force > 0.0).any() else len(force)
    window = round(TOUCHDOWN_WINDOW_S / PERIOD)
    switches = sum(first - 1 <= tick <= first + window for tick in metrics.contact_switch_ticks)
    peak = float(force[first : first + round(PEAK_WINDOW_S / PERIOD)].max(initial=0.0))
    return Touchdown(log, metrics, switches, peak, first, points, damping)


def bouncing_run(
    detection: hic.ContactDetection,
    law: str = "dob",
    backend: str = "auto",
    controller_class: type[hic.HybridImpedanceController] = hic.HybridImpedanceController,
) -> Touchdown:
    """hic's plant: k_e = 1e6 N/m under gains designed for 3e4 N/m, touched at 0.044 m/s."""
    robot, q0, trajectory = touchdown_setup(0.02, 0.6)
    controller = touchdown_controller(
        robot, q0, law, BOUNCING_GUESS, detection, backend, controller_class
    )
    table = hic.Plane.table(TABLE_HEIGHT)
    plant = hic.Plant(
        robot,
        hic.SpringEnvironment(table, BOUNCING_STIFFNESS),
        q0,
        control_period=PERIOD,
        substeps=20,
    )
    log = hic.simulate(controller, plant, trajectory, 1.2)
    return _touchdown(log, 1, controller.gains.damping_force)


def soft_pad_model(robot: hic.RobotModel, q0: np.ndarray, pad: SoftPad) -> Any:
    """The MuJoCo model: the robot's URDF, one motor per joint, the pad and the table.

    The pad's face is at the end-effector frame's origin, level with the
    table at ``q0`` but for ``pad.tilt_deg``; only the pad and the table
    collide. Joints are named as the robot's; the finger joints are welded.
    """
    import mujoco

    root = ET.parse(robot.urdf_path).getroot()
    for link in root.iter("link"):  # no meshes: only the pad collides
        for element in link.findall("visual") + link.findall("collision"):
            link.remove(element)
    spec = mujoco.MjSpec.from_string(ET.tostring(root, encoding="unicode"))
    names = [str(name) for name in robot.model.names[1:]]
    for equality in list(spec.equalities):  # the fingers' mimic
        spec.delete(equality)
    for joint in list(spec.joints):
        if joint.name not in names:
            spec.delete(joint)
    for name in names:
        joint = spec.joint(name)
        joint.limited = mujoco.mjtLimited.mjLIMITED_FALSE
        joint.armature = pad.armature
        size = np.size(joint.damping)  # MuJoCo 4: polynomial coefficients
        joint.damping = (
            pad.joint_damping
            if np.ndim(joint.damping) == 0
            else [pad.joint_damping] + [0.0] * (size - 1)
        )
        motor = spec.add_actuator(name=f"motor_{name}", target=name)
        motor.trntype = mujoco.mjtTrn.mjTRN_JOINT
        motor.set_to_motor()
    frame = robot.model.frames[robot.frame_id]
    tilt = pin.rpy.rpyToMatrix(math.radians(pad.tilt_deg), 0.0, 0.0)
    level = np.diag([1.0, -1.0, -1.0]) @ tilt  # the pad's z axis into the table
    placement = frame.placement.rotation @ robot.frame_placement(q0).rotation.T @ level
    body = spec.joint(names[-1]).parent.add_body(
        name="pad", pos=np.array(frame.placement.translation), quat=_quaternion(placement)
    )
    offsets = (np.arange(pad.rows) - (pad.rows - 1) / 2.0) * pad.width_m / (pad.rows - 1)
    for i, x in enumerate(offsets):
        for j, y in enumerate(offsets):
            body.add_geom(
                name=f"pad_{i}_{j}",
                type=mujoco.mjtGeom.mjGEOM_SPHERE,
                size=[pad.radius_m, 0.0, 0.0],
                pos=[x, y, -pad.radius_m],
                mass=0.03 / pad.rows**2,
                solref=list(pad.solref),
                solimp=[*pad.solimp, 0.5, 2.0],
                contype=1,
                conaffinity=0,
                condim=1,
            )
    spec.worldbody.add_geom(
        name="table",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[2.0, 2.0, 0.01],
        pos=[0.0, 0.0, TABLE_HEIGHT],
        contype=0,
        conaffinity=1,
        condim=1,
    )
    spec.option.timestep = PERIOD / pad.substeps
    spec.option.gravity = np.array(robot.model.gravity.linear)
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    return spec.compile()


def _quaternion(rotation: np.ndarray) -> list[float]:
    x, y, z, w = pin.Quaternion(np.asarray(rotation, dtype=float)).coeffs()
    return [float(w), float(x), float(y), float(z)]


def soft_pad_run(
    detection: hic.ContactDetection,
    law: str = "dob",
    pad: SoftPad = SoftPad(),  # noqa: B008 (a NamedTuple, immutable)
    duration: float = 1.0,
    backend: str = "auto",
    controller_class: type[hic.HybridImpedanceController] = hic.HybridImpedanceController,
) -> Touchdown:
    """MuJoCo's own loop: the soft pad touched at about 0.08 m/s, gains for k_e = 1e5 N/m."""
    import mujoco

    robot, q0, trajectory = touchdown_setup(0.03, 0.4)
    controller = touchdown_controller(robot, q0, law, 1.0e5, detection, backend, controller_class)
    model = soft_pad_model(robot, q0, pad)
    data = mujoco.MjData(model)
    joints = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, n) for n in robot.model.names[1:]]
    qpos = np.array([model.jnt_qposadr[j] for j in joints])
    qvel = np.array([model.jnt_dofadr[j] for j in joints])
    data.qpos[qpos] = q0
    mujoco.mj_forward(model, data)
    table = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, "table")
    normal = controller.surface.normal(np.zeros(3))
    recorder = hic.LogRecorder(controller)
    buffer, most = np.zeros(6), 0
    for tick in range(round(duration / PERIOD)):
        force, points = _pad_force(mujoco, model, data, table, buffer)
        most = max(most, points)
        reference = trajectory.sample(tick * PERIOD)
        output = controller.compute(data.qpos[qpos], data.qvel[qvel], force, reference)
        recorder.append(
            tick * PERIOD,
            reference,
            output,
            force,
            force_true=force,
            force_normal_true=float(force @ normal),
        )
        data.ctrl[:] = output.tau
        mujoco.mj_step(model, data, pad.substeps)
    return _touchdown(recorder.log(), most, controller.gains.damping_force)


def _pad_force(mujoco: Any, model: Any, data: Any, table: int, buffer: np.ndarray) -> tuple:
    """The pad's force on the table, world [N], and its number of loaded contact points."""
    force, points = np.zeros(3), 0
    for index in range(data.ncon):
        contact = data.contact[index]
        if table not in (contact.geom1, contact.geom2):
            continue
        mujoco.mj_contactForce(model, data, index, buffer)
        on_second = contact.frame.reshape(3, 3).T @ buffer[:3]
        force += on_second if contact.geom2 == table else -on_second
        points += bool(buffer[0] > 0.0)
    return force, points


def _runs() -> dict[str, dict[str, Touchdown]]:
    runs: dict[str, dict[str, Touchdown]] = {
        "hic plant, bouncing (dob)": {n: bouncing_run(d) for n, d in OPTIONS.items()}
    }
    for law in ("dob", "model_based"):
        runs[f"MuJoCo soft pad ({law})"] = {n: soft_pad_run(d, law) for n, d in OPTIONS.items()}
    return runs


def _numbers(runs: dict[str, dict[str, Touchdown]]) -> dict[str, object]:
    numbers: dict[str, object] = {}
    for label, by_option in runs.items():
        best = min(by_option[name].impact_peak_n for name in TODAY)
        numbers[label] = {
            "damping_force_n_s_m": next(iter(by_option.values())).damping_force,
            "best_impact_peak_today_n": best,
            "options": {
                name: {
                    "switches_at_touchdown": run.switches,
                    "contact_switches": run.metrics.contact_switches,
                    "contact_switch_ticks": run.metrics.contact_switch_ticks[:40],
                    "impact_peak_n": run.impact_peak_n,
                    "peak_over_best_today": run.impact_peak_n / best,
                    "true_contact_losses": run.metrics.contact_losses,
                    "most_contact_points": run.contact_points,
                    "final_force_n": float(run.log.force_normal[-1]),
                }
                for name, run in by_option.items()
            },
        }
    return numbers


SHORT = dict(
    zip(OPTIONS, ("no dwell", "0.5 N", "2 N", "10 ms\ndwell", "release\n50 ms"), strict=True)
)
"""The options' labels on the bars."""


def _figure(runs: dict[str, dict[str, Touchdown]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    shown = ("no dwell", "10 ms dwell", "touchdown() (50 ms release)")
    colours = dict(zip(OPTIONS, ("C0", "C1", "C4", "C2", "C3"), strict=True))
    labels = list(runs)
    fig, axes = plt.subplots(
        len(labels), 3, figsize=(16, 3.8 * len(labels)), gridspec_kw={"width_ratios": [5, 4, 3]}
    )
    for row, label in enumerate(labels):
        by_option = runs[label]
        first = min(run.first_tick for run in by_option.values())
        force_axis, sigma_axis, bar_axis = axes[row]
        ticks = np.arange(first - 10, first + round(PEAK_WINDOW_S / PERIOD))
        time_ms = (ticks - first) * PERIOD * 1e3
        for name in shown:
            log = by_option[name].log
            force = log.force_normal if log.force_normal_true is None else log.force_normal_true
            force_axis.plot(time_ms, force[ticks], color=colours[name], label=name, lw=1.2)
        force_axis.axhline(FORCE, color="k", ls=":", lw=0.8)
        damping = next(iter(by_option.values())).damping_force
        force_axis.set(
            title=f"{label}: true λ (B_fd {damping:.0f} N s/m)",
            xlabel="time after touchdown [ms]",
            ylabel="λ [N]",
        )
        force_axis.legend(fontsize=8)
        ticks = np.arange(first - 10, first + 60)
        time_ms = (ticks - first) * PERIOD * 1e3
        for offset, name in enumerate(OPTIONS):
            sigma = by_option[name].log.in_contact[ticks].astype(float)
            sigma_axis.step(time_ms, sigma * 0.8 + 1.2 * offset, where="post", color=colours[name])
        sigma_axis.set_yticks(
            [1.2 * i + 0.4 for i in range(len(OPTIONS))],
            [SHORT[name].replace("\n", " ") for name in OPTIONS],
            fontsize=8,
        )
        sigma_axis.set(
            title="σ: S on the normal (1 = force control)", xlabel="time after touchdown [ms]"
        )
        best = min(by_option[name].impact_peak_n for name in TODAY)
        names = list(OPTIONS)
        positions = np.arange(len(names))
        switches = [by_option[n].switches for n in names]
        bars = bar_axis.bar(positions, switches, 0.6, color=[colours[n] for n in names])
        bar_axis.bar_label(bars, fontsize=8)
        bar_axis.axhline(MAX_SWITCHES_GOAL, color="k", ls=":", lw=0.8)
        bar_axis.set_ylabel(f"switches at touchdown (dotted: {MAX_SWITCHES_GOAL})")
        bar_axis.set_xticks(positions, [SHORT[n] for n in names], fontsize=8)
        peak_axis = bar_axis.twinx()
        ratios = [by_option[n].impact_peak_n / best for n in names]
        peak_axis.plot(positions, ratios, "kD", ms=5)
        peak_axis.axhline(MAX_PEAK_RATIO_GOAL, color="k", ls="--", lw=0.8)
        peak_axis.set_ylim(0.8, 1.3)
        peak_axis.set_ylabel(f"impact peak / best today (◆; dashed: {MAX_PEAK_RATIO_GOAL})")
        bar_axis.set_title(f"best impact peak today: {best:.1f} N", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    runs = _runs()
    numbers = _numbers(runs)
    (DOCS / "touchdown_switch.json").write_text(json.dumps(numbers, indent=2) + "\n")
    _figure(runs, DOCS / "touchdown_switch.png")
    for label, entry in numbers.items():
        print(label)
        for name, values in entry["options"].items():  # type: ignore[index]
            print(
                f"  {name:26s} {values['switches_at_touchdown']:3d} switches, impact peak "
                f"{values['impact_peak_n']:6.1f} N ({values['peak_over_best_today']:.2f} x best)"
            )
    print(f"wrote {DOCS / 'touchdown_switch.png'} and {DOCS / 'touchdown_switch.json'}")


if __name__ == "__main__":
    main()
