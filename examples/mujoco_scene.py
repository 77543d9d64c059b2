"""Embedding hic in an existing MuJoCo scene: a Panda wiping a table at 10 N.

The scene (``examples/scenes/panda_table.xml``) is a Panda standing on a
table, torque-driven through geared motors, with a soft 30 g wiping pad at
its flange and a force/torque site between the flange and the pad. hic only
computes the torques: the loop is MuJoCo's own (``mj_step`` at the 500 Hz
control rate, four scene timesteps each), the force comes from the wrist
sensor through ``hic.WristSensor``, never from MuJoCo's contact (which is
read only to check the run). The steps (docs/embedding-a-simulator.md):

1. the robot: ``--source mjcf`` builds it from the scene itself
   (``hic.RobotModel.from_mjcf``, the arm's subtree, the pad's site as TCP);
   ``--source urdf`` takes example-robot-data's Panda, mounts it where the
   scene has it (``with_base``), swaps its hand for the pad (``with_tool``),
   gives it the scene's joint armature (a URDF has none; ``--no-armature``
   leaves it out) and believes 0.8× the masses (``--mass-scale``);
2. the joint order (``mujoco_joint_order``) and the motors' gears;
3. the sensor (``"force_on_environment"``, MuJoCo's site convention) and the
   tool and sensor bias, identified from four static poses
   (``hic.model.identify_tool``);
4. gains scheduled on the arm's inertia (``hic.ScheduledGains``), with the
   run-time check and the watchdog;
5. the path, from where the arm is (nothing steps at t = 0): above the
   path's start with the pad flat, down into the table, then a 15 cm line or
   a circle of 5 cm radius at 5 cm/s on average, pressing 10 N (pose task,
   m = 6: the pad stays flat);
6. the loop, recorded by ``hic.LogRecorder``, and its check.

    python examples/mujoco_scene.py                     # every law, robot source and path
    python examples/mujoco_scene.py --law dob --source urdf --path circle
    python examples/mujoco_scene.py --plot docs/mujoco_scene.png --json docs/mujoco_scene.json
    python examples/mujoco_scene.py --default-friction-reference   # MuJoCo's chatter
"""

from __future__ import annotations

import argparse
import inspect
import json
import math
import warnings
from collections import Counter
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import mujoco
import numpy as np
import pinocchio as pin

import hic
from hic.model.mjcf_loading import mujoco_joint_order

SCENE = Path(__file__).resolve().parent / "scenes" / "panda_table.xml"
PERIOD = 1.0 / 500.0  # control period [s]
FORCE = 10.0  # λ_d [N]
SPEED = 0.05  # average speed along the path [m/s]
TABLE_TOP = 0.40  # z of the table top, the scene's [m]
DEPTH = 0.002  # the path lies this far into the table [m]
HOVER = 0.001  # the approach ends this far above the table [m]
LINE = ((0.34, 0.02), (0.34, 0.17))  # on the table, world x, y [m]: 15 cm
CIRCLE = ((0.39, 0.09), 0.05)  # centre, world x, y [m], radius [m]; starts at its −x point
PATH_START = 2.0  # approach 0–1.2 s, touch down 1.2–2.0 s, then the path [s]
PAD_DOWN = pin.rpy.rpyToMatrix(math.pi, 0.0, math.radians(15.0))  # the pad's face flat
MASS_SCALE = 0.8  # the URDF model's masses over the true ones
SENSOR_BIAS = np.array([0.8, -0.5, 1.2, 0.02, -0.03, 0.01])  # unloaded reading [N, N m]
HAND = ["panda_hand", "panda_leftfinger", "panda_rightfinger"]  # what the pad replaces
TOOL_IN_FLANGE = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, math.radians(-45.0)), np.zeros(3))
TCP_IN_TOOL = np.array([0.0, 0.0, 0.03])  # the pad's face in the tool [m] (site pad_tcp)
IDENTIFY_OFFSETS = [  # static poses for the tool, as joint offsets from home [rad]
    (0.0, -0.4, 0.0, 0.3, 0.0, 0.0, 0.0),
    (0.0, -0.4, 0.0, 0.3, 0.0, -0.8, 0.0),
    (0.0, -0.4, 0.0, 0.3, 1.0, -0.5, 0.0),
    (0.0, -0.4, 0.0, 0.3, -1.0, -0.5, 0.0),
]
_HAS_PROFILES = "profile" in inspect.signature(hic.LineTrajectory).parameters
PROFILE = {"profile": "trapezoid"} if _HAS_PROFILES else {}  # constant speed, else min-jerk


class Scene:
    """The simulator side, on MuJoCo's API only: what a user already has.

    Args:
        default_friction_reference: Zero the pad pair's ``solreffriction``
            (MuJoCo's default: the friction rows take the normal's ``solref``).
    """

    def __init__(self, default_friction_reference: bool = False) -> None:
        self.model = mujoco.MjModel.from_xml_path(str(SCENE))
        if default_friction_reference:
            self.model.pair_solreffriction[:] = 0.0
        self.data = mujoco.MjData(self.model)
        self.substeps = round(PERIOD / self.model.opt.timestep)  # 4 steps of 0.5 ms
        sensors = [self.model.sensor(name) for name in ("wrist_force", "wrist_torque")]
        self.wrench_index = np.concatenate([s.adr[0] + np.arange(3) for s in sensors])
        self.pad, self.table = self.model.geom("pad").id, self.model.geom("table_top").id
        self.tcp = self.model.site("pad_tcp").id
        self.reset()

    def reset(self) -> None:
        """Back to the keyframe ``home``, at rest."""
        mujoco.mj_resetDataKeyframe(self.model, self.data, self.model.key("home").id)
        mujoco.mj_forward(self.model, self.data)

    def motors(self, joint_names: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
        """The motor of each joint, in that order, and its gear."""
        joints = [self.model.joint(name).id for name in joint_names]
        trn = self.model.actuator_trnid[:, 0]
        ids = np.array([int(np.flatnonzero(trn == joint)[0]) for joint in joints])
        return ids, self.model.actuator_gear[ids, 0].copy()

    def wrench(self) -> np.ndarray:
        """The F/T reading, sensor frame, (F, T), shape (6,) [N, N m], with the sensor's bias."""
        return self.data.sensordata[self.wrench_index] + SENSOR_BIAS

    def contact_force(self) -> np.ndarray:
        """The force the pad exerts on the table, world frame, shape (3,) [N] (checks only)."""
        total, buffer = np.zeros(3), np.zeros(6)
        for index in range(self.data.ncon):
            contact = self.data.contact[index]
            if {contact.geom1, contact.geom2} == {self.pad, self.table}:
                mujoco.mj_contactForce(self.model, self.data, index, buffer)
                world = contact.frame.reshape(3, 3).T @ buffer[:3]  # on geom2
                total += world if contact.geom2 == self.table else -world
        return total

    def step(self, motors: tuple[np.ndarray, np.ndarray], tau: np.ndarray) -> None:
        """Hold the joint torques ``tau`` [N m] for one control period."""
        ids, gear = motors
        self.data.ctrl[ids] = tau / gear  # the motors clip at their ctrlrange
        mujoco.mj_step(self.model, self.data, nstep=self.substeps)


@dataclass
class Setup:
    """hic's side of one robot source: its model, where its joints are, its sensor."""

    robot: hic.RobotModel
    order: Any  # hic.model.mjcf_loading.MujocoJointOrder
    motors: tuple[np.ndarray, np.ndarray]
    sensor: hic.WristSensor
    tool: Any  # hic.model.ToolEstimate


def with_armature(robot: hic.RobotModel, armature: np.ndarray) -> hic.RobotModel:
    """The robot with its joints' armature [kg m²] (a URDF has none; the scene's MJCF does)."""
    model = pin.Model(robot.model)  # a copy: the robot's own model is left alone
    model.armature = np.asarray(armature, dtype=float)
    return hic.RobotModel(
        model, robot.end_effector_frame, robot.task_axes, urdf_path=robot.urdf_path, name=robot.name
    )


def identify(scene: Scene, robot: hic.RobotModel, frame: str, placement, order, motors):
    """The tool's mass and COM and the sensor bias, from four static poses; then home again."""
    home = scene.data.qpos[order.qpos].copy()
    data, samples = robot.model.createData(), []
    for offset in IDENTIFY_OFFSETS:
        start, target = scene.data.qpos[order.qpos].copy(), home + np.array(offset)
        readings = []
        for tick in range(600):  # 0.8 s to move (min-jerk), 0.4 s to settle; read the last 0.2 s
            s = min(tick / 400.0, 1.0)
            q_d = start + (10 * s**3 - 15 * s**4 + 6 * s**5) * (target - start)
            q, v = scene.data.qpos[order.qpos], scene.data.qvel[order.dof]
            gravity = pin.computeGeneralizedGravity(robot.model, data, q)
            scene.step(motors, gravity + 200.0 * (q_d - q) - 20.0 * v)  # a joint PD [N m]
            if tick >= 500:
                readings.append(scene.wrench())
        samples.append((scene.data.qpos[order.qpos].copy(), np.mean(readings, axis=0)))
    scene.reset()
    return hic.model.identify_tool(
        robot, frame, samples, convention="force_on_environment", placement=placement
    )


def make_setup(
    source: str, scene: Scene, mass_scale: float = MASS_SCALE, armature: bool = True
) -> Setup:
    """Steps 1-3: the robot, its joints in the scene, the identified tool and the sensor."""
    if source == "mjcf":  # the arm's subtree of the scene, the pad included
        robot = hic.RobotModel.from_mjcf(
            SCENE, "pad_tcp", "pose", root_body="panda_link0", mujoco_model=scene.model
        )
        frame, placement = "ft_sensor", None
    else:  # the Panda of example-robot-data, where the scene mounts it
        base = scene.data.body("panda_link0")
        robot = hic.load_robot("panda", "pose").with_base((base.xpos, base.xmat.reshape(3, 3)))
        frame, placement = "panda_link8", TOOL_IN_FLANGE  # at the flange, turned as the tool
    order = mujoco_joint_order(robot, scene.model)
    motors = scene.motors(order.names)
    tool = identify(scene, robot, frame, placement, order, motors)
    if source == "urdf":  # the pad for the hand, the scene's armature, the model's error
        robot = robot.with_tool(
            "pad_tcp",
            TOOL_IN_FLANGE * pin.SE3(np.eye(3), TCP_IN_TOOL),
            mass=tool.mass,
            com=tool.com - TCP_IN_TOOL,  # from the sensor frame to the TCP's
            replacing=HAND,
            parent_frame="panda_link8",
        )
        if armature:
            robot = with_armature(robot, scene.model.dof_armature[order.dof])
        robot = robot.with_mass_scale(mass_scale)
    sensor = hic.WristSensor.from_estimate(
        robot, frame, tool, convention="force_on_environment", placement=placement
    )
    return Setup(robot, order, motors, sensor, tool)


def make_trajectory(path: str, robot: hic.RobotModel, q: np.ndarray):
    """Step 5: from the current pose to just above the path, down into the table, the path."""
    z = TABLE_TOP - DEPTH
    if path == "line":
        start, end = (np.array([*point, z]) for point in LINE)
        motion = hic.LineTrajectory(
            start, end, float(np.linalg.norm(end - start)) / SPEED, start_time=PATH_START,
            force_normal=FORCE, rotation=PAD_DOWN, **PROFILE,
        )  # fmt: skip
    else:
        (x, y), radius = CIRCLE
        motion = hic.CircleTrajectory(
            (x, y, z), (0.0, 0.0, 1.0), radius, 2.0 * math.pi * radius / SPEED,
            start_angle=math.pi, start_time=PATH_START, force_normal=FORCE, rotation=PAD_DOWN,
            reference_direction=(1.0, 0.0, 0.0), **PROFILE,
        )  # fmt: skip
    above = motion.sample(PATH_START).position + np.array([0.0, 0.0, DEPTH + HOVER])
    touch_down = hic.approach_then(motion, above, 0.8, start_time=1.2)
    here = robot.frame_placement(q)  # where the arm is: nothing steps at t = 0
    trajectory = hic.approach_then(
        touch_down, here.translation, 1.2, approach_rotation=here.rotation
    )
    return trajectory, motion


def make_controller(
    law: str, robot: hic.RobotModel, q: np.ndarray
) -> hic.HybridImpedanceController:
    """Step 4: gains for the arm's inertia over a range of pad stiffness, the check, a watchdog."""
    gains = hic.ScheduledGains(
        environment_stiffness=(1e4, 1e5),  # the pad: about 2.6e4 N/m [N/m]
        stiffness=(1600.0, 1600.0, 1600.0, 100.0, 100.0, 100.0),  # [N/m] × 3, [N m/rad] × 3
        inertia_range=(0.5, 50.0),  # the W_nn the force row's table covers [kg]
    )
    return hic.HybridImpedanceController(
        robot,
        hic.Plane.table(TABLE_TOP),
        gains,
        law,
        control_period=PERIOD,
        posture=hic.NullSpacePosture(robot, q),  # the one redundant joint
        watchdog=hic.WatchdogSettings(),  # reaction "warn"
    )


@dataclass
class RunResult:
    """One run: what it was and the numbers of the table (λ: MuJoCo's contact force)."""

    law: str
    source: str
    path: str
    first_contact_s: float | None
    path_window_s: tuple[float, float]
    force_mean_n: float
    force_std_n: float
    force_max_error_n: float
    sensed_mean_n: float
    tangential_max_mm: float
    tangential_rms_mm: float
    contact_losses: int
    saturated: bool | None
    warnings: dict[str, int]
    watchdog_events: int
    tool_mass_kg: float


def run(law, source, path, duration=None, setups=None, default_friction_reference=False):
    """One run, through MuJoCo's API; returns its result and its log."""
    scene = Scene(default_friction_reference)
    setup = (setups or {}).get(source) or make_setup(source, scene)
    q0 = scene.data.qpos[setup.order.qpos].copy()
    trajectory, motion = make_trajectory(path, setup.robot, q0)
    end = motion.start_time + motion.duration
    ticks = round((end + 0.5 if duration is None else duration) / PERIOD)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        controller = make_controller(law, setup.robot, q0)
        recorder = hic.LogRecorder(controller, capacity=ticks)
        for _ in range(ticks):  # step 6: the loop
            q, v = scene.data.qpos[setup.order.qpos], scene.data.qvel[setup.order.dof]
            force = setup.sensor.world_force(q, scene.wrench())  # on the table, world [N]
            reference = trajectory.sample(scene.data.time)
            output = controller.compute(q, v, force, reference)
            true = scene.contact_force()  # MuJoCo's, to check the run only
            recorder.append(
                scene.data.time, reference, output, force,
                position=scene.data.site_xpos[scene.tcp].copy(),
                force_true=true, force_normal_true=float(-true[2]),
            )  # fmt: skip
            scene.step(setup.motors, output.tau)
    log = recorder.log()
    window = (PATH_START, min(end, float(log.time[-1])))
    return summarize(law, source, path, log, window, controller, caught, setup), log


def summarize(law, source, path, log, window, controller, caught, setup) -> RunResult:
    """The table's numbers on the path (``window``), contact losses over the whole run."""
    on_path = (log.time >= window[0]) & (log.time <= window[1])
    error, normal = log.error_world[:, :3], log.normal
    tangential = np.linalg.norm(error - np.sum(error * normal, 1)[:, None] * normal, axis=1)
    force, sensed, tangential = (  # NaN if the run ended before the path
        values[on_path] if on_path.any() else np.full(1, np.nan)
        for values in (log.force_normal_true, log.force_normal, tangential)
    )
    metrics = hic.compute_metrics(log)  # losses: true contact to none, after the first contact
    return RunResult(
        law, source, path, metrics.first_contact_time_s, window,
        force_mean_n=float(force.mean()), force_std_n=float(force.std()),
        force_max_error_n=float(np.abs(force - FORCE).max()), sensed_mean_n=float(sensed.mean()),
        tangential_max_mm=1e3 * float(tangential.max()),
        tangential_rms_mm=1e3 * float(np.sqrt(np.mean(tangential**2))),
        contact_losses=metrics.contact_losses, saturated=metrics.saturated,
        warnings=dict(Counter(type(w.message).__name__ for w in caught)),
        watchdog_events=len(controller.instability_events), tool_mass_kg=float(setup.tool.mass),
    )  # fmt: skip


def format_table(results: list[RunResult]) -> str:
    """The results as a Markdown table."""
    rows = [
        "| law | robot | path | λ mean ± std [N] | max abs(λ − 10) [N] | tangential error max / "
        "rms [mm] | contact losses | warnings | watchdog events |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        rows.append(
            f"| {r.law} | {r.source} | {r.path} | {r.force_mean_n:.3f} ± {r.force_std_n:.3f} "
            f"| {r.force_max_error_n:.2f} | {r.tangential_max_mm:.2f} / {r.tangential_rms_mm:.2f} "
            f"| {r.contact_losses} | {sum(r.warnings.values())} | {r.watchdog_events} |"
        )
    return "\n".join(rows)


def plot(runs: list[tuple[RunResult, Any]], path: Path) -> None:
    """λ over time: a panel per path and robot source, both laws."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = sorted({(r.path, r.source) for r, _ in runs}, key=lambda k: (k[0] != "line", k[1]))
    columns = sorted({source for _, source in panels}, key=["mjcf", "urdf"].index)
    rows = sorted({kind for kind, _ in panels}, key=["line", "circle"].index)
    figure, axes = plt.subplots(
        len(rows), len(columns), figsize=(5.2 * len(columns), 2.8 * len(rows)), squeeze=False
    )
    for (kind, source), axis in ((k, axes[rows.index(k[0]), columns.index(k[1])]) for k in panels):
        for result, log in runs:
            if (result.path, result.source) != (kind, source):
                continue
            label = result.law
            if abs(result.force_mean_n - FORCE) > 1.5:
                label += f" (mean {result.force_mean_n:.1f} N, off the scale)"
            shown = log.time >= 1.0
            axis.plot(log.time[shown], log.force_normal_true[shown], lw=0.9, label=label)
            window = result.path_window_s
        axis.axvspan(*window, color="0.93", zorder=0)
        axis.axhspan(FORCE - 0.5, FORCE + 0.5, color="tab:green", alpha=0.15, zorder=0)
        axis.set_ylim(FORCE - 2.0, FORCE + 2.0)
        axis.set_title(f"{kind}, robot from the {source.upper()}", fontsize=9)
        axis.set_ylabel("λ [N]")
        axis.set_xlabel("time [s]")
        axis.legend(loc="lower right", fontsize=7)
    figure.suptitle("MuJoCo's contact force; grey: on the path, green: 10 ± 0.5 N", fontsize=9)
    figure.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110)
    plt.close(figure)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    laws, sources, paths = ["model_based", "dob"], ["mjcf", "urdf"], ["line", "circle"]
    parser.add_argument("--law", nargs="+", choices=laws, default=laws)
    parser.add_argument("--source", nargs="+", choices=sources, default=sources)
    parser.add_argument("--path", nargs="+", choices=paths, default=paths)
    parser.add_argument("--duration", type=float, default=None, help="simulated time [s]")
    parser.add_argument("--mass-scale", type=float, default=MASS_SCALE, help="URDF model / true")
    parser.add_argument("--no-armature", action="store_true", help="URDF model without armature")
    parser.add_argument(
        "--default-friction-reference", action="store_true", help="MuJoCo's, on the pad's pair"
    )
    parser.add_argument("--plot", type=Path, default=None, help="figure of λ (PNG)")
    parser.add_argument("--json", type=Path, default=None, help="the numbers (JSON)")
    args = parser.parse_args()

    setups = {}
    for source in args.source:
        setups[source] = make_setup(source, Scene(), args.mass_scale, not args.no_armature)
        tool = setups[source].tool
        print(f"{source}: tool {1e3 * tool.mass:.1f} g, sensor bias {np.round(tool.bias, 3)}")
    runs = [
        run(law, source, path, args.duration, setups, args.default_friction_reference)
        for path in args.path
        for source in args.source
        for law in args.law
    ]
    print(f"paths: {PROFILE.get('profile', 'min_jerk')} profile, {100 * SPEED:g} cm/s on average")
    print(format_table([result for result, _ in runs]))
    if args.plot is not None:
        plot(runs, args.plot)
        print(f"wrote {args.plot}")
    if args.json is not None:
        setup = {
            "profile": PROFILE.get("profile", "min_jerk"),
            "speed_m_s": SPEED,
            "force_desired_n": FORCE,
            "urdf_mass_scale": args.mass_scale,
            "urdf_armature": not args.no_armature,
            "default_friction_reference": args.default_friction_reference,
            "mujoco": mujoco.__version__,
        }
        text = json.dumps({"setup": setup, "runs": [asdict(r) for r, _ in runs]}, indent=1)
        args.json.parent.mkdir(parents=True, exist_ok=True)
        args.json.write_text(text + "\n")
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
