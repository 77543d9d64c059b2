"""Headless Chromium for screenshots of exported runs (selenium, no browser download)."""

from __future__ import annotations

import os
import shutil
import tempfile
import time
import weakref
from pathlib import Path
from typing import Any

from hic.exceptions import InvalidInput, MissingDependency, ViewerError

CHROMIUM_FLAGS: tuple[str, ...] = (
    "--headless=new",
    "--no-sandbox",
    "--disable-gpu",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-dev-shm-usage",
    "--no-first-run",
)
"""Flags of the headless Chromium of :func:`screenshot_html` (software WebGL)."""

_COUNT_OBJECTS_JS = """
if (typeof viewer === 'undefined' || !viewer.scene) { return -1; }
let count = 0;
viewer.scene.traverse(o => { if (o.isMesh || o.isLine || o.isPoints) { count += 1; } });
return count;
"""
_SEEK_JS = """
const animator = viewer.animator, seconds = arguments[0];
if (animator.actions.length > 0) {
    animator.pause();
    // A first seek straight to t can leave tracks unapplied (three.js's mixer
    // has not evaluated them yet); seeking to 0 first makes it reliable.
    animator.seek(0);
    animator.seek(seconds === null ? animator.duration : seconds);
}
if (arguments[1]) { document.querySelectorAll('.dg.main').forEach(g => g.style.display = 'none'); }
viewer.scene_tree.find(['Grid']).set_property('visible', arguments[2]);
viewer.set_dirty();
"""
_NEXT_FRAMES_JS = """
const done = arguments[arguments.length - 1];
requestAnimationFrame(() => requestAnimationFrame(() => done(true)));
"""


def wait_for_scene(driver: Any, timeout: float = 20.0, *, settle: int = 3) -> int:
    """Wait until a MeshCat page has drawn its objects (count stable ``settle`` polls).

    Args:
        driver: A selenium WebDriver showing a MeshCat page.
        timeout: Bound on the wait [s].
        settle: Consecutive polls, 0.2 s apart, with the same object count.

    Returns:
        The number of meshes, lines and point clouds in the scene.

    Raises:
        ViewerError: If the scene does not settle within ``timeout``.
    """
    deadline = time.monotonic() + timeout
    counts: list[int] = []
    while time.monotonic() < deadline:
        counts.append(int(driver.execute_script(_COUNT_OBJECTS_JS)))
        if len(counts) >= settle and counts[-1] > 0 and len(set(counts[-settle:])) == 1:
            driver.execute_async_script(_NEXT_FRAMES_JS)
            return counts[-1]
        time.sleep(0.2)
    raise ViewerError(
        f"the MeshCat page did not finish drawing within {timeout:g} s ({counts[-3:]})"
    )


def start_chromium(
    width: int = 1280,
    height: int = 800,
    *,
    browser: str | None = None,
    driver: str | None = None,
    profile: str | os.PathLike[str] | None = None,
) -> Any:
    """Start headless Chromium through selenium, with software WebGL and no network use.

    The driver is given by path, so Selenium Manager never downloads anything.

    Args:
        width: Page width [pixels].
        height: Page height [pixels].
        browser: Chromium binary; found on ``PATH`` if None.
        driver: chromedriver binary; found on ``PATH`` if None.
        profile: Fresh user-data directory, kept; if None a temporary one,
            removed when the driver object is garbage-collected.

    Returns:
        A ``selenium.webdriver.Chrome``; call ``quit()`` when done.

    Raises:
        MissingDependency: If selenium is not installed.
        ViewerError: If Chromium or chromedriver is missing or does not start.
    """
    try:
        from selenium import webdriver
        from selenium.common.exceptions import WebDriverException
        from selenium.webdriver.chrome.service import Service
    except ImportError as err:
        raise MissingDependency("selenium", "viz") from err
    names = ("chromium", "chromium-browser", "google-chrome", "chrome")
    browser = browser or next(filter(None, map(shutil.which, names)), None)
    driver = driver or shutil.which("chromedriver")
    if browser is None or driver is None:
        raise ViewerError(
            "Chromium and chromedriver are needed (apt install chromium chromium-driver)"
        )
    options = webdriver.ChromeOptions()
    options.binary_location = browser
    for flag in CHROMIUM_FLAGS:
        options.add_argument(flag)
    temporary = profile is None
    if profile is None:
        profile = tempfile.mkdtemp(prefix="hic-chromium-")
    options.add_argument(f"--user-data-dir={profile}")
    options.add_argument(f"--window-size={int(width)},{int(height)}")
    try:
        chromium = webdriver.Chrome(options=options, service=Service(driver))
    except WebDriverException as err:
        if temporary:
            shutil.rmtree(profile, ignore_errors=True)
        raise ViewerError(f"Chromium did not start: {err.msg}") from err
    # The window includes the browser's frame: make the page itself width × height.
    viewport = {"width": int(width), "height": int(height), "deviceScaleFactor": 1, "mobile": False}
    try:
        chromium.execute_cdp_cmd("Emulation.setDeviceMetricsOverride", viewport)
    except WebDriverException as err:
        chromium.quit()
        raise ViewerError(f"Chromium cannot set the page size: {err.msg}") from err
    if temporary:  # removed with the driver object
        weakref.finalize(chromium, shutil.rmtree, profile, ignore_errors=True)
    return chromium


def screenshot_html(
    html_path: str | os.PathLike[str],
    png_path: str | os.PathLike[str],
    *,
    time_s: float | None = None,
    width: int = 1280,
    height: int = 800,
    timeout: float = 20.0,
    hide_controls: bool = True,
    show_grid: bool = False,
) -> Path:
    """Render an HTML file of :func:`export_html` to a PNG with headless Chromium.

    Args:
        html_path: The HTML file.
        png_path: Output PNG file.
        time_s: Animation time to show [s] from the first tick; None: the end.
        width: Image width [pixels].
        height: Image height [pixels].
        timeout: Bound on loading and drawing [s].
        hide_controls: Hide MeshCat's control panel.
        show_grid: Show MeshCat's ground grid (software WebGL drops the grid
            lines that pass behind the camera, so it is off by default).

    Returns:
        The PNG path written.

    Raises:
        MissingDependency: If selenium is not installed.
        ViewerError: If Chromium is missing or the page does not draw in time.
    """
    html = Path(html_path).resolve()
    if not html.is_file():
        raise InvalidInput("html_path", "an existing HTML file", str(html_path))
    with tempfile.TemporaryDirectory(prefix="hic-chromium-") as profile:
        browser = start_chromium(width, height, profile=profile)
        try:
            browser.set_page_load_timeout(timeout)
            browser.set_script_timeout(timeout)
            browser.get(html.as_uri())
            wait_for_scene(browser, timeout)
            browser.execute_script(_SEEK_JS, time_s, hide_controls, show_grid)
            browser.execute_async_script(_NEXT_FRAMES_JS)
            png = browser.get_screenshot_as_png()
        finally:
            browser.quit()
    target = Path(png_path)
    target.write_bytes(png)
    return target
