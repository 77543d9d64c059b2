"""The study's configuration reaches the controller, the law and the plant it builds.

``test_study.py`` checks the outcome of the paper's three cases; a parameter
wired to the wrong place (B_pd as B_fd, the Q-filter cut-off left at its
default, k_e not given to the spring) can leave those bounds met. Here a
short run is intercepted where :func:`hic.apps.study.run_case` hands its parts to
:func:`hic.sim.loop.simulate`.
"""

from __future__ import annotations

import numpy as np
import pytest

import hic.apps.study
from hic.apps.study import Case, StudyConfig, run_case
from hic.control.gains import ImpedanceGains

CONFIG = StudyConfig(
    alpha=0.6,
    damping_position=31.0,
    damping_force=83.0,
    impedance_stiffness=333.0,
    environment_stiffness=7.0e4,
    force_desired=12.0,
    control_rate_hz=1000.0,
    substeps=7,
    q_cutoff_hz=45.0,
    mass_scale=0.8,
    start=(0.36, -0.02),
    end=(0.36, 0.21),
    move_start_s=0.01,
    move_duration_s=1.3,
    duration_s=0.02,
)


def test_config_gives_the_gains_and_the_path():
    assert CONFIG.gains() == ImpedanceGains(
        alpha=0.6, damping_position=31.0, damping_force=83.0, stiffness=333.0
    )
    assert CONFIG.control_period == pytest.approx(1e-3)
    trajectory = CONFIG.trajectory()
    np.testing.assert_allclose(trajectory.sample(0.0).position, CONFIG.start, atol=1e-12)
    np.testing.assert_allclose(trajectory.sample(0.01).position, CONFIG.start, atol=1e-12)
    np.testing.assert_allclose(trajectory.sample(1.31).position, CONFIG.end, atol=1e-12)
    assert trajectory.sample(0.5).force_normal == 12.0
    assert trajectory.sample(0.66).velocity @ np.subtract(CONFIG.end, CONFIG.start) > 0.0


@pytest.mark.parametrize("law", ["model_based", "dob"])
def test_run_case_builds_its_parts_from_the_config(monkeypatch, law):
    parts = {}
    real_simulate = hic.apps.study.simulate

    def recording_simulate(controller, plant, trajectory, duration, *args, **kwargs):
        parts.update(controller=controller, plant=plant, trajectory=trajectory, duration=duration)
        return real_simulate(controller, plant, trajectory, duration, *args, **kwargs)

    monkeypatch.setattr(hic.apps.study, "simulate", recording_simulate)
    result = run_case(CONFIG, Case("probe", law, CONFIG.mass_scale))
    controller, plant = parts["controller"], parts["plant"]
    assert controller.gains == CONFIG.gains()
    assert controller.law.name == law
    if law == "dob":
        assert controller.law.params.cutoff_hz == CONFIG.q_cutoff_hz
    assert controller.control_period == pytest.approx(CONFIG.control_period)
    assert plant.control_period == pytest.approx(CONFIG.control_period)
    assert plant.substeps == CONFIG.substeps
    assert plant.environment.stiffness == CONFIG.environment_stiffness
    assert parts["duration"] == CONFIG.duration_s
    # The controller's model is the true one with its masses scaled; the plant's is the true one.
    true_masses = np.array([inertia.mass for inertia in plant.robot.model.inertias])
    nominal_masses = np.array([inertia.mass for inertia in controller.robot.model.inertias])
    np.testing.assert_allclose(nominal_masses, CONFIG.mass_scale * true_masses, rtol=1e-12)
    # The run starts at rest at the path's start.
    np.testing.assert_allclose(result.log.position[0, :2], CONFIG.start, atol=1e-9)
    assert len(result.log.time) == round(CONFIG.duration_s / CONFIG.control_period)
