"""The MeshCat scene as headless Chromium draws it (software WebGL).

Skipped without selenium, Chromium or chromedriver. The driver is given by
path, so Selenium Manager never runs; nothing touches the network. Each check
compares screenshots after a state that the page itself reports (polled,
bounded), never after a fixed sleep.
"""

from __future__ import annotations

import io
import os
import shutil
import time
from collections.abc import Callable, Iterator
from pathlib import Path

import numpy as np
import pytest

from hic.model.robot import RobotModel
from hic.model.surfaces import Plane
from hic.sim.loop import SimulationLog

pytest.importorskip("meshcat")
pytest.importorskip("selenium", reason="selenium is not installed (pip install 'hic[dev]')")
Image = pytest.importorskip("PIL.Image")

CHROMIUM = next(
    filter(None, map(shutil.which, ("/usr/bin/chromium", "chromium", "chromium-browser"))), None
)
CHROMEDRIVER = shutil.which("/usr/bin/chromedriver") or shutil.which("chromedriver")
if CHROMIUM is None or CHROMEDRIVER is None:
    pytest.skip(
        "Chromium and chromedriver are needed (apt-get install chromium chromium-driver)",
        allow_module_level=True,
    )

from hic.apps.visualization import (  # noqa: E402 - after the skip
    Viewer,
    export_html,
    screenshot_html,
    start_chromium,
    wait_for_scene,
)

WIDTH, HEIGHT = 640, 480
TIMEOUT_S = 20.0
CHANGED = 8  # a channel differing by more than this marks a pixel as changed
NOISE = 10  # changed pixels between two renderings of the same scene (0 with SwiftShader)
NODE = "['meshcat', 'hic', {name}]"


# ------------------------------------------------------------------ helpers
def changed_pixels(first: np.ndarray, second: np.ndarray) -> int:
    difference = np.abs(first.astype(int) - second.astype(int)).max(axis=2)
    return int(np.count_nonzero(difference > CHANGED))


def poll(condition: Callable[[], bool], what: str, timeout: float = TIMEOUT_S) -> None:
    deadline = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out after {timeout} s waiting for {what}")
        time.sleep(0.05)


class Page:
    """A Chromium tab on a MeshCat page."""

    def __init__(self, driver) -> None:
        self.driver = driver

    def open(self, url: str) -> None:
        self.driver.get(url)
        wait_for_scene(self.driver, TIMEOUT_S)
        self.driver.execute_script(
            "document.querySelectorAll('.dg.main').forEach(g => g.style.display = 'none');"
            "viewer.scene_tree.find(['Grid']).set_property('visible', false);"
        )

    def visible(self, name: str) -> bool:
        node = NODE.format(name=repr(name))
        return bool(
            self.driver.execute_script(f"return viewer.scene_tree.find({node}).object.visible")
        )

    def arrow_drawn(self) -> bool:
        """The force arrow is visible and not collapsed (recordings collapse it)."""
        shaft = NODE.format(name="'force', 'shaft'")
        return self.visible("force") and bool(
            self.driver.execute_script(
                f"return viewer.scene_tree.find({shaft}).object.scale.y > 1e-5"
            )
        )

    def set_visible(self, name: str, flag: bool) -> None:
        node = NODE.format(name=repr(name))
        self.driver.execute_script(
            f"viewer.scene_tree.find({node}).set_property('visible', {str(flag).lower()});"
            "viewer.set_dirty();"
        )

    def screenshot(self) -> np.ndarray:
        self.driver.execute_async_script(
            "const done = arguments[arguments.length - 1];"
            "viewer.set_dirty();"
            "requestAnimationFrame(() => requestAnimationFrame(() => done(true)));"
        )
        png = self.driver.get_screenshot_as_png()
        return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"))


# ----------------------------------------------------------------- fixtures
@pytest.fixture(scope="module")
def page(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Page]:
    previous = os.environ.get("SE_OFFLINE")
    os.environ["SE_OFFLINE"] = "1"  # belt and braces: Selenium Manager stays offline
    driver = start_chromium(
        WIDTH,
        HEIGHT,
        browser=CHROMIUM,
        driver=CHROMEDRIVER,
        profile=tmp_path_factory.mktemp("chromium-profile"),
    )
    driver.set_page_load_timeout(TIMEOUT_S)
    driver.set_script_timeout(TIMEOUT_S)
    try:
        yield Page(driver)
    finally:
        driver.quit()
        if previous is None:
            os.environ.pop("SE_OFFLINE", None)
        else:
            os.environ["SE_OFFLINE"] = previous


@pytest.fixture
def live(planar_robot: RobotModel, paper_plane: Plane, page: Page) -> Iterator[Viewer]:
    with Viewer(planar_robot, paper_plane, verbose=False) as viewer:
        viewer.show_path([[0.38, -0.03], [0.37, 0.23]])
        assert viewer.url is not None
        page.open(viewer.url)
        yield viewer


def row(log: SimulationLog, index: int) -> dict:
    return {
        "q": log.q[index],
        "rotation": log.constraint_rotation[index],
        "force": log.force[index],
        "in_contact": bool(log.in_contact[index]),
        "desired": log.position_desired[index],
    }


# -------------------------------------------------------------------- tests
def test_robot_and_surface_are_drawn(live: Viewer, page: Page, contact_log: SimulationLog) -> None:
    live.display(**row(contact_log, 0))
    poll(lambda: page.visible("desired"), "the first state")
    drawn = page.screenshot()
    for name in ("robot", "surface"):
        live.meshcat[f"hic/{name}"].set_property("visible", False)
        poll(lambda name=name: not page.visible(name), f"{name} hidden")
        without = page.screenshot()
        assert changed_pixels(drawn, without) > 500, name
        live.meshcat[f"hic/{name}"].set_property("visible", True)
        poll(lambda name=name: page.visible(name), f"{name} shown")
    assert changed_pixels(drawn, page.screenshot()) <= NOISE  # the same scene again


def test_force_arrow_appears_with_contact(
    live: Viewer, page: Page, contact_log: SimulationLog
) -> None:
    free, pressing = 0, len(contact_log.time) - 1
    live.display(**row(contact_log, free))
    poll(lambda: page.visible("frame") and not page.visible("force"), "the free state")
    before = page.screenshot()
    page.set_visible("force", False)  # already hidden: nothing changes
    assert changed_pixels(before, page.screenshot()) <= NOISE

    live.display(**row(contact_log, pressing))
    poll(lambda: page.visible("force"), "the arrow")
    after = page.screenshot()
    page.set_visible("force", False)
    assert changed_pixels(after, page.screenshot()) > 6 * NOISE  # the arrow itself (~180 px)
    assert changed_pixels(before, after) > 6 * NOISE


def test_exported_animation_differs_between_two_instants(
    planar_robot: RobotModel,
    paper_plane: Plane,
    contact_log: SimulationLog,
    page: Page,
    tmp_path: Path,
) -> None:
    html = export_html(planar_robot, paper_plane, contact_log, tmp_path / "run.html")
    page.open(html.as_uri())
    duration = page.driver.execute_script("return viewer.animator.duration")
    assert duration == pytest.approx(contact_log.time[-1], abs=1.0 / 30)

    def at(seconds: float) -> np.ndarray:
        page.driver.execute_script(
            "viewer.animator.pause(); viewer.animator.seek(0); viewer.animator.seek(arguments[0]);",
            seconds,
        )
        return page.screenshot()

    start = at(0.0)
    assert not page.arrow_drawn()  # free motion at the start
    end = at(duration)
    assert page.arrow_drawn()  # pressing on the plane at the end
    assert changed_pixels(start, end) > 500


def test_screenshot_html_writes_a_png_of_the_page(
    planar_robot: RobotModel, paper_plane: Plane, contact_log: SimulationLog, tmp_path: Path
) -> None:
    html = export_html(planar_robot, paper_plane, contact_log, tmp_path / "run.html")
    png = screenshot_html(html, tmp_path / "run.png", time_s=0.5, width=320, height=240)
    image = Image.open(png)
    assert image.size == (320, 240)
    pixels = np.asarray(image.convert("RGB"))
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 50  # a drawn scene, not a blank page


def test_force_arrow_is_drawn_in_a_panda_recording_after_one_seek(
    panda_robot: RobotModel, page: Page, tmp_path: Path
) -> None:
    """Regression: with the Panda's meshes the arrow used to stay hidden through contact."""
    from test_visualization import synthetic_log

    log = synthetic_log(panda_robot)
    table = Plane((0.0, 0.0, -1.0), 0.0)
    html = export_html(panda_robot, table, log, tmp_path / "panda.html", fps=20)
    page.open(html.as_uri())
    page.driver.execute_script(
        "viewer.animator.pause(); viewer.animator.seek(0); viewer.animator.seek(arguments[0]);",
        float(log.time[-2]),
    )
    assert page.arrow_drawn()
    with_arrow = page.screenshot()
    page.set_visible("force", False)
    assert changed_pixels(with_arrow, page.screenshot()) > NOISE  # the arrow is on screen
