"""The C++ kernel core (``cpp/kernel.cpp``) against the numba kernel, tick by tick.

The C++ translation of :func:`hic._kernel.step` is built here, with its test
harness (``cpp/tests``), into a temporary directory. Both kernels get
identical copies of a FastStep's ``mem`` and the same Pinocchio terms, tick
after tick, each continuing from its own ``mem``: params, state and out must
agree to 1e-12 and the statuses must be equal, on the recorded closed loops of
every benchmark case (free motion and contact, both laws, postures), with
friction and ``normal_only`` feedback, saturation, the regularised W near a
singularity, and every failure status.
"""

from __future__ import annotations

import dataclasses
import importlib.util
import shutil
import site
import subprocess
import sys
import sysconfig
import warnings
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

import hic
from hic import _kernel as K
from hic.benchmark.cases import build_cases, select_cases
from hic.benchmark.recording import record_inputs

pytestmark = pytest.mark.skipif(not K.AVAILABLE, reason="numba not installed")

CPP = Path(__file__).resolve().parent.parent / "cpp"

TOLERANCE = 1e-12
"""Relative and absolute tolerance between the two kernels' ``mem``."""

CALLS = 150
"""Ticks of the recorded contact window, after the free motion and the approach."""

CONSTANT_PREFIXES = ("P_", "S_", "STATUS_", "SURFACE_", "LAW_")


# ------------------------------------------------------------------ the harness
def _eigen_include() -> Path | None:
    """Eigen's headers: cmeel's (the Pinocchio wheels ship them), else the system's."""
    roots = [*site.getsitepackages(), sysconfig.get_paths()["purelib"]]
    candidates = [Path(root) / "cmeel.prefix" / "include" / "eigen3" for root in roots]
    candidates.append(Path("/usr/include/eigen3"))
    for candidate in candidates:
        if (candidate / "Eigen" / "Eigenvalues").exists():
            return candidate
    return None


@pytest.fixture(scope="session")
def harness(tmp_path_factory):
    """The ``kernel_harness`` module, built with cmake (-O2 -ffp-contract=off)."""
    cmake = shutil.which("cmake")
    if cmake is None:
        pytest.skip("cmake is not on PATH: the C++ kernel harness cannot be built")
    if not any(shutil.which(name) for name in ("c++", "g++", "clang++")):
        pytest.skip("no C++ compiler (c++, g++ or clang++) on PATH")
    eigen = _eigen_include()
    if eigen is None:
        pytest.skip("Eigen headers not found (cmeel-eigen or /usr/include/eigen3)")
    build = tmp_path_factory.mktemp("kernel_harness")
    for command in (
        [
            cmake,
            "-S",
            str(CPP / "tests"),
            "-B",
            str(build),
            "-DCMAKE_BUILD_TYPE=Release",
            f"-DPython_EXECUTABLE={sys.executable}",
            f"-DEIGEN_INCLUDE_DIR={eigen}",
        ],
        [cmake, "--build", str(build), "-j2"],
    ):
        result = subprocess.run(command, capture_output=True, text=True)
        assert result.returncode == 0, f"{' '.join(command)}\n{result.stdout}\n{result.stderr}"
    (library,) = build.glob("kernel_harness*" + sysconfig.get_config_var("EXT_SUFFIX"))
    spec = importlib.util.spec_from_file_location("kernel_harness", library)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# ------------------------------------------------------------------ the lockstep
class Lockstep:
    """A FastStep's ``mem`` twice, one stepped by numba and one by C++, compared every tick.

    The Pinocchio terms are computed as :meth:`hic._fast_step.FastStep._make_call`
    computes them, on a Data of our own.
    """

    def __init__(self, controller: hic.HybridImpedanceController, harness) -> None:
        import pinocchio as pin

        fast = controller._fast
        self.pin = pin
        self.harness = harness
        self.model, self.data, self.frame_id = fast.model, fast.model.createData(), fast.frame_id
        self.pose, self.posture = fast.pose, fast.posture
        self.zero_v = np.zeros(fast.nv)
        self.mass_dummy = np.zeros((fast.nv, fast.nv), order="F")
        self.numba_mem = fast.mem.copy()
        self.cpp_mem = fast.mem.copy()
        self.end = int(fast.mem[K.P_WORK])  # params, state, out; the scratch may differ
        self.flags = int(fast.mem[K.P_FLAGS])
        self.statuses: list[int] = []
        self.max_abs = self.max_rel = 0.0

    def both(self, index: int, value: float) -> None:
        """Set ``mem[index]`` in both buffers (a parameter or a state the test forces)."""
        self.numba_mem[index] = value
        self.cpp_mem[index] = value

    def terms(self, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, ...]:
        """(J6, drift6, Minv, nle, M, placement) at (q, v), column-major, as FastStep has them."""
        pin, model, data, fid = self.pin, self.model, self.data, self.frame_id
        lwa = pin.LOCAL_WORLD_ALIGNED
        pin.forwardKinematics(model, data, q, v, self.zero_v)
        pin.computeJointJacobians(model, data)
        J6 = np.asfortranarray(pin.getFrameJacobian(model, data, fid, lwa))
        drift6 = np.array(pin.getFrameClassicalAcceleration(model, data, fid, lwa).vector)
        Minv = np.asfortranarray(pin.computeMinverse(model, data, q))
        nle = np.array(pin.nonLinearEffects(model, data, q, v))
        M = np.asfortranarray(pin.crba(model, data, q)) if self.posture else self.mass_dummy
        placement = np.asfortranarray(data.oMf[fid].homogeneous)
        return J6, drift6, Minv, nle, M, placement

    def step(self, q, v, force, reference: hic.TaskReference) -> int:
        """One tick on both kernels; both ``mem`` compared. Returns the (common) status."""
        q = np.ascontiguousarray(q, dtype=float)
        v = np.ascontiguousarray(v, dtype=float)
        rotation = reference.rotation if self.pose else None
        inputs = (
            q,
            v,
            np.ascontiguousarray(force, dtype=float),
            np.ascontiguousarray(reference.position, dtype=float),
            np.ascontiguousarray(reference.velocity, dtype=float),
            np.ascontiguousarray(reference.acceleration, dtype=float),
            float(reference.force_normal),
            np.eye(3) if rotation is None else np.ascontiguousarray(rotation, dtype=float),
        )
        # The Pinocchio calls need finite inputs; a NaN q or v is refused before them.
        finite = np.isfinite(q).all() and np.isfinite(v).all()
        terms = self.terms(q, v) if finite else self.terms(*self.last_state)
        if finite:
            self.last_state = (q, v)
        expected = K.step(self.numba_mem, *inputs, *terms)
        status = self.harness.step(self.cpp_mem, *inputs, *terms)
        tick = len(self.statuses)
        assert status == expected[0], f"status at tick {tick}"
        actual, reference_mem = self.cpp_mem[: self.end], self.numba_mem[: self.end]
        np.testing.assert_allclose(
            actual,
            reference_mem,
            rtol=TOLERANCE,
            atol=TOLERANCE,
            err_msg=f"mem at tick {tick} (status {status})",
        )
        both_finite = np.isfinite(reference_mem) & np.isfinite(actual)
        difference = np.abs(actual[both_finite] - reference_mem[both_finite])
        if difference.size:
            self.max_abs = max(self.max_abs, float(difference.max()))
            scale = np.maximum(np.abs(reference_mem[both_finite]), 1.0)
            self.max_rel = max(self.max_rel, float((difference / scale).max()))
        self.statuses.append(status)
        return status

    def flag(self, index: int) -> float:
        """Out's flag ``index`` (0: σ, 1: saturated, 6: W regularised) after the last tick."""
        return float(self.numba_mem[self.flags + index])


@dataclasses.dataclass(frozen=True)
class Tick:
    """What a controller was given at one control tick."""

    q: np.ndarray
    v: np.ndarray
    force: np.ndarray
    reference: hic.TaskReference


def _recorder(ticks: list[Tick]):
    def on_tick(tick) -> None:
        ticks.append(
            Tick(
                np.array(tick.state.q), np.array(tick.state.v), np.array(tick.force), tick.reference
            )
        )

    return on_tick


def _run(lockstep: Lockstep, ticks) -> Iterator[int]:
    for tick in ticks:
        yield lockstep.step(tick.q, tick.v, tick.force, tick.reference)


# ------------------------------------------------------------------ the cases
@pytest.fixture(scope="session")
def bench_cases():
    """Every benchmark case, by name, with its recorded closed-loop inputs."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cases = build_cases(select_cases(None))
        return {case.name: (case, record_inputs(case, CALLS)) for case in cases}


def _controller(case) -> hic.HybridImpedanceController:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return case.make_controller(True)


# ------------------------------------------------------------------ tests
def test_every_constant_equals_the_numba_kernels(harness):
    constants = harness.constants
    expected = {
        name: getattr(K, name)
        for name in dir(K)
        if name.startswith(CONSTANT_PREFIXES) or name == "NV_MAX"
    }
    expected["FORCE_SQUARED_FAST"] = K.FORCE_SQUARED_FAST
    expected["ROTATION_TOLERANCE"] = K.ROTATION_TOLERANCE
    expected["LOG3_PRECISION"] = K._LOG3_PRECISION
    assert set(constants) == set(expected)
    for name, value in expected.items():
        assert constants[name] == value, name  # exact, floats included
        assert type(constants[name]) is type(value), name


@pytest.mark.parametrize("name", select_cases(None))
def test_recorded_closed_loop_in_lockstep(name, bench_cases, harness):
    case, recorded = bench_cases[name]
    lockstep = Lockstep(_controller(case), harness)
    contact = 0
    for status in _run(lockstep, recorded.ticks):
        assert status == K.STATUS_OK
        contact += lockstep.flag(0) > 0.0
    assert contact >= CALLS // 2  # in contact...
    assert len(recorded.ticks) - contact > 10  # ...and in free motion before it


def test_cases_cover_both_laws_every_task_and_a_posture(bench_cases):
    params = [_controller(case)._fast.params for case, _ in bench_cases.values()]
    assert {p[K.P_LAW] for p in params} == {K.LAW_MODEL_BASED, K.LAW_DOB}
    assert {p[K.P_M] for p in params} >= {2.0, 3.0, 6.0}
    assert {p[K.P_SURFACE] for p in params} == {
        K.SURFACE_PLANE,
        K.SURFACE_SPHERE,
        K.SURFACE_CYLINDER,
    }
    assert any(p[K.P_POSTURE] > 0.0 for p in params)


@pytest.mark.parametrize("law", ["model_based", "dob"])
def test_friction_with_normal_only_feedback_in_lockstep(law, harness):
    """Coulomb friction: the sensor measures a tangential force that normal_only drops."""
    from hic.scenarios import SCENARIOS, prepare_scenario, scenario_cases, scenario_controller

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        prepared = prepare_scenario(SCENARIOS["panda_tilted_plane"])
        case = scenario_cases(prepared.scenario)[0 if law == "model_based" else 1]
        ticks: list[Tick] = []
        hic.scenarios.run_scenario(
            prepared,
            case,
            duration_s=1.6,
            friction=0.3,
            tangential_force_feedback="normal_only",
            on_tick=_recorder(ticks),
        )
        controller = scenario_controller(
            prepared, case, tangential_force_feedback="normal_only", fast=True
        )
    lockstep = Lockstep(controller, harness)
    assert lockstep.numba_mem[K.P_NORMAL_ONLY] == 1.0
    contact = sum(
        status == K.STATUS_OK and lockstep.flag(0) > 0.0 for status in _run(lockstep, ticks)
    )
    assert contact > 100


@pytest.mark.parametrize("name", ["ideal-model-based", "panda_sphere_circle/dob"])
def test_saturation_in_lockstep(name, bench_cases, harness):
    """Effort limits at a third of the run's peak torque: priority saturation on most ticks."""
    case, recorded = bench_cases[name]
    lockstep = Lockstep(_controller(case), harness)
    nv = int(lockstep.numba_mem[K.P_NV])
    peak = np.max([np.abs(tick.tau) for tick in recorded.ticks], axis=0)
    for i in range(nv):
        lockstep.both(K.P_LIMIT + i, peak[i] / 3.0)
    saturated = 0
    for status in _run(lockstep, recorded.ticks):
        assert status == K.STATUS_OK
        saturated += lockstep.flag(1) > 0.0
    assert saturated > 50


def test_regularised_inertia_near_the_stretched_arm_in_lockstep(harness):
    """A line 1 mm inside the planar arm's reach: W capped (eigh) near the stretched pose."""
    robot = hic.RobotModel(hic.load_robot("planar_2link").model, "ee", "xy", max_task_inertia=100.0)
    far_plane = hic.Plane((1.0, 0.0, 0.0), -5.0)
    line = hic.LineTrajectory((0.549, -0.03), (0.549, 0.03), 1.0, start_time=1.0)
    trajectory = hic.approach_then(line, (0.40, -0.03), 0.8, start_time=0.1)
    q0 = hic.solve_position_ik(robot, (0.40, -0.03), [0.0, 1.5])

    def controller(fast: bool) -> hic.HybridImpedanceController:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return hic.HybridImpedanceController(
                robot, far_plane, hic.ImpedanceGains(), effort_limit=np.inf, fast=fast
            )

    plant = hic.Plant(robot, None, q0, substeps=20, integrator="euler", effort_limit=np.inf)
    ticks: list[Tick] = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        hic.simulate(controller(False), plant, trajectory, 2.3, on_tick=_recorder(ticks))
    lockstep = Lockstep(controller(True), harness)
    regularized = 0
    for status in _run(lockstep, ticks):
        assert status == K.STATUS_OK
        regularized += lockstep.flag(6) > 0.0
    assert regularized > 10


def _planar_lockstep(harness, law: str = "dob", max_task_inertia: float = 100.0):
    planar = hic.load_robot("planar_2link")
    robot = hic.RobotModel(planar.model, "ee", "xy", max_task_inertia=max_task_inertia)
    plane = hic.Plane((5.0, 1.0, 0.0), -2.0)
    q0 = hic.solve_position_ik(robot, [0.39, 0.08], [0.0, 1.5])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        controller = hic.HybridImpedanceController(robot, plane, law=law, fast=True)
    reference = hic.TaskReference(
        position=robot.frame_position(q0)[:2] + np.array([0.0, 0.01]),
        velocity=np.array([0.0, 0.05]),
        acceleration=np.zeros(2),
        force_normal=10.0,
    )
    return Lockstep(controller, harness), q0, reference


def _good(lockstep: Lockstep, q0, reference, ticks: int = 3) -> None:
    """A few good ticks (in contact): both kernels still agree, their states untouched."""
    for i in range(ticks):
        v = np.array([0.01, -0.02]) * (i + 1)
        assert lockstep.step(q0, v, np.array([3.0, -40.0]), reference) == K.STATUS_OK


def test_bad_inputs_fail_alike_and_change_no_state(harness):
    lockstep, q0, ref = _planar_lockstep(harness)
    v, force = np.zeros(2), np.array([3.0, -40.0])
    nan = np.nan
    bad = [
        (K.STATUS_BAD_INPUT, np.array([nan, 0.0]), v, force, ref),
        (K.STATUS_BAD_INPUT, q0, np.array([0.0, np.inf]), force, ref),
        (K.STATUS_BAD_FORCE, q0, v, np.array([nan, 0.0]), ref),
        (K.STATUS_BAD_FORCE, q0, v, np.array([2e6, 0.0]), ref),
        (K.STATUS_BAD_INPUT, q0, v, force, dataclasses.replace(ref, position=np.array([nan, 0.0]))),
        (K.STATUS_BAD_INPUT, q0, v, force, dataclasses.replace(ref, velocity=np.array([0.0, nan]))),
        (
            K.STATUS_BAD_INPUT,
            q0,
            v,
            force,
            dataclasses.replace(ref, acceleration=np.array([np.inf, 0.0])),
        ),
    ]
    _good(lockstep, q0, ref)
    for status, q, vel, f, reference in bad:
        state = lockstep.cpp_mem[K.P_SIZE : K.P_SIZE + K.S_SIZE].copy()
        assert lockstep.step(q, vel, f, reference) == status
        np.testing.assert_array_equal(lockstep.cpp_mem[K.P_SIZE : K.P_SIZE + K.S_SIZE], state)
        _good(lockstep, q0, ref, 1)
    lockstep.both(K.P_TRUSTED, 1.0)  # the shell validated the force: the kernel skips its check
    assert lockstep.step(q0, v, np.array([2e6, 0.0]), ref) == K.STATUS_OK


def test_a_reference_rotation_that_is_not_one_fails_alike(harness, bench_cases):
    case, recorded = bench_cases["panda_tilted_plane/dob"]
    lockstep = Lockstep(_controller(case), harness)
    assert lockstep.pose
    ticks = recorded.ticks[:40]
    for status in _run(lockstep, ticks):
        assert status == K.STATUS_OK
    tick = ticks[-1]
    rotation = np.asarray(tick.reference.rotation)
    for bad in (2.0 * rotation, rotation[::-1].copy(), np.full((3, 3), np.nan)):
        reference = dataclasses.replace(tick.reference, rotation=bad)
        assert lockstep.step(tick.q, tick.v, tick.force, reference) == K.STATUS_BAD_ROTATION
        lockstep.both(K.P_TRUSTED, 1.0)  # trusted: not checked, log3 of whatever it is
        if np.isfinite(bad).all():
            assert lockstep.step(tick.q, tick.v, tick.force, reference) == K.STATUS_OK
        lockstep.both(K.P_TRUSTED, 0.0)
    for status in _run(lockstep, recorded.ticks[40:80]):
        assert status == K.STATUS_OK


def test_a_singular_inertia_fails_alike(harness):
    """The stretched planar arm without the cap: J M⁻¹ Jᵀ is singular."""
    lockstep, q0, ref = _planar_lockstep(harness, max_task_inertia=np.inf)
    _good(lockstep, q0, ref)
    stretched = np.zeros(2)
    assert lockstep.step(stretched, np.zeros(2), np.zeros(2), ref) == K.STATUS_SINGULAR
    _good(lockstep, q0, ref)
    # With the cap, the same configuration is regularised instead.
    lockstep.both(K.P_MAX_INERTIA, 100.0)
    assert lockstep.step(stretched, np.zeros(2), np.zeros(2), ref) == K.STATUS_OK
    assert lockstep.flag(6) > 0.0


def test_degenerate_surface_and_non_finite_results_fail_alike(harness):
    lockstep, q0, ref = _planar_lockstep(harness)
    _good(lockstep, q0, ref)
    # A sphere centred at the end effector: no normal.
    params = lockstep.numba_mem[: K.P_SIZE].copy()
    start = int(params[K.P_OUT]) + K.out_layout(2, 2, 2)["position"][0]
    position = lockstep.numba_mem[start : start + 3].copy()
    lockstep.both(K.P_SURFACE, K.SURFACE_SPHERE)
    for i in range(3):
        lockstep.both(K.P_SURF + i, position[i])
    lockstep.both(K.P_SURF + 6, 0.1)
    assert lockstep.step(q0, np.zeros(2), np.zeros(2), ref) == K.STATUS_DEGENERATE
    for i, value in enumerate(params):
        lockstep.both(i, value)
    _good(lockstep, q0, ref)
    # An infinite applied force in the DOB's memory: f_dist of Eq. (16) is not finite.
    applied = lockstep.numba_mem[K.P_SIZE + K.S_APPLIED]
    lockstep.both(K.P_SIZE + K.S_APPLIED, np.inf)
    assert lockstep.step(q0, np.zeros(2), np.zeros(2), ref) == K.STATUS_BAD_DISTURBANCE
    lockstep.both(K.P_SIZE + K.S_APPLIED, applied)
    _good(lockstep, q0, ref)
    # An infinite stiffness: the torque is not finite.
    lockstep.both(K.P_STIFF, np.inf)
    assert lockstep.step(q0, np.zeros(2), np.zeros(2), ref) == K.STATUS_BAD_TORQUE
    lockstep.both(K.P_STIFF, params[K.P_STIFF])
    _good(lockstep, q0, ref)
