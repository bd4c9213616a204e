"""The replay page in a real browser: headless Debian chromium driven by Playwright, offline.

It must load without console or page errors and without asking the network for anything, draw
a scene that is not blank, and the time slider must move the robot. Without chromium the test
fails under CI (``CI`` set) and is skipped elsewhere.
"""

import io
import os
import re
import shutil

import numpy as np
import pytest
from matplotlib import image as mpimg

from uvms.viz import write_replay

pytestmark = pytest.mark.live  # a headless chromium driven by Playwright

CHROMIUM = shutil.which("chromium")
ARGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--no-sandbox"]


def _need_chromium():
    if CHROMIUM is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is not installed (apt-get install -y chromium)")
        pytest.skip("chromium is not installed (apt-get install -y chromium); CI runs this")


def _pixels(png: bytes) -> np.ndarray:
    return mpimg.imread(io.BytesIO(png), format="png")[..., :3]


@pytest.fixture(scope="module")
def browser_page(short_run, tmp_path_factory):
    _need_chromium()
    from playwright.sync_api import sync_playwright

    path = write_replay(short_run, tmp_path_factory.mktemp("browser") / "replay.html")
    errors, requested_net = [], []

    def route(r):
        if r.request.url.startswith(("file:", "data:", "blob:")):
            r.continue_()
        else:
            requested_net.append(r.request.url)
            r.abort()

    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            page = browser.new_page(viewport={"width": 900, "height": 640})
            page.on("console", lambda m: m.type == "error" and errors.append(m.text))
            page.on("pageerror", lambda e: errors.append(str(e)))
            page.route("**/*", route)
            page.goto(path.as_uri())
            page.wait_for_function("window.uvmsReplay !== undefined", timeout=20_000)
            page.wait_for_timeout(300)
            yield page, errors, requested_net
        finally:
            browser.close()


def _shot(page) -> np.ndarray:
    page.wait_for_timeout(250)  # the viewer renders on its next animation frame
    return _pixels(page.locator("#meshcat-pane").screenshot())


def test_loads_offline_without_errors(browser_page):
    page, errors, requested_net = browser_page
    assert errors == []
    assert requested_net == []
    assert page.evaluate("window.uvmsReplay.duration") == pytest.approx(2.0, abs=0.01)
    assert page.locator("#meshcat-pane canvas").count() == 1


def test_scene_is_not_blank(browser_page):
    """The scene draws: hiding the robot, surface and paths changes many pixels."""
    page, errors, _ = browser_page
    with_scene = _shot(page)
    assert with_scene.std() > 0.05
    page.evaluate(
        "window.uvmsReplay.viewer.set_property(['uvms'], 'visible', false);"
        "window.uvmsReplay.viewer.set_dirty()"
    )
    background = _shot(page)
    page.evaluate(
        "window.uvmsReplay.viewer.set_property(['uvms'], 'visible', true);"
        "window.uvmsReplay.viewer.set_dirty()"
    )
    changed = np.any(np.abs(with_scene - background) > 0.1, axis=-1).mean()
    assert changed > 0.02  # more than 2 % of the view is robot, surface or path
    assert errors == []


def test_slider_moves_the_robot(browser_page):
    page, errors, _ = browser_page
    slider = page.locator("#time")
    slider.fill("0")
    start = _shot(page)
    tool0 = page.evaluate(
        "window.uvmsReplay.viewer.scene_tree.find(['uvms','tool']).object.position.toArray()"
    )
    slider.fill("2")
    end = _shot(page)
    tool1 = page.evaluate(
        "window.uvmsReplay.viewer.scene_tree.find(['uvms','tool']).object.position.toArray()"
    )
    assert np.any(np.abs(start - end) > 0.1, axis=-1).mean() > 0.002
    assert tool0[1] - tool1[1] == pytest.approx(0.2, abs=0.03)  # the tool went 0.2 m along -y
    shown = float(re.match(r"t = ([\d.]+) s", page.locator("#clock").inner_text()).group(1))
    assert shown == pytest.approx(float(slider.input_value()), abs=0.01)  # the row shown
    assert shown > 1.9
    assert errors == []


def test_play_advances_time(browser_page):
    page, errors, _ = browser_page
    page.locator("#time").fill("0")
    page.select_option("#speed", "1")
    page.locator("#play").click()
    page.wait_for_timeout(400)
    page.locator("#play").click()  # pause
    t = float(page.locator("#time").input_value())
    assert 0.0 < t < 2.0
    assert page.locator("#play").inner_text() == "Play"
    assert errors == []
