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
def browser():
    """One headless chromium for the module's pages."""
    _need_chromium()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=ARGS)
        try:
            yield b
        finally:
            b.close()


def _open(browser, path):
    """A page showing the replay at ``path``, offline: (page, console errors, network asks)."""
    errors, requested_net = [], []

    def route(r):
        if r.request.url.startswith(("file:", "data:", "blob:")):
            r.continue_()
        else:
            requested_net.append(r.request.url)
            r.abort()

    page = browser.new_page(viewport={"width": 900, "height": 640})
    page.on("console", lambda m: m.type == "error" and errors.append(m.text))
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.route("**/*", route)
    page.goto(path.as_uri())
    page.wait_for_function("window.uvmsReplay !== undefined", timeout=20_000)
    page.wait_for_timeout(300)
    return page, errors, requested_net


@pytest.fixture(scope="module")
def browser_page(browser, short_run, tmp_path_factory):
    path = write_replay(short_run, tmp_path_factory.mktemp("browser") / "replay.html")
    page, errors, requested_net = _open(browser, path)
    yield page, errors, requested_net
    page.close()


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


def test_a_urdf_arm_on_a_tilted_vehicle_draws_in_the_browser(browser, elbow_run, tmp_path):
    """The elbow URDF arm's replay with veh_z, veh_roll, veh_pitch logged: it loads offline
    without errors, its links are visible (hiding them changes pixels), and the slider puts
    the last link and the vehicle where the scene's numbers say."""
    import dataclasses

    from uvms.arms.select import arm_of_scenario
    from uvms.frames import zenom_mounting
    from uvms.spatial import rot_to_quat
    from uvms.viz.scene import replay_frames

    ramp = np.linspace(0.0, 1.0, elbow_run.t.size)
    extra = {"veh_z": -0.2 * ramp, "veh_roll": 0.3 * ramp, "veh_pitch": 0.2 * ramp}
    data = elbow_run.data.copy()  # every run logs these columns (0 for a planar vehicle)
    for name, v in extra.items():
        data[:, elbow_run.names.index(name)] = v
    run = dataclasses.replace(elbow_run, data=data)
    frames = replay_frames(run, arm_of_scenario(run.scenario), zenom_mounting())
    page, errors, requested_net = _open(browser, write_replay(run, tmp_path / "replay.html"))
    try:
        page.evaluate("window.uvmsReplay.seek(window.uvmsReplay.duration)")  # the last frame
        shown = _shot(page)
        node = "window.uvmsReplay.viewer.scene_tree.find(%s).object"
        n_bodies = page.evaluate(f"{node % ['uvms', 'links']}.children.length")
        link = page.evaluate(f"{node % ['uvms', 'links', 'l6']}.position.toArray()")
        veh = page.evaluate(f"{node % ['uvms', 'vehicle']}.quaternion.toArray()")
        page.evaluate(
            "window.uvmsReplay.viewer.set_property(['uvms','links'], 'visible', false);"
            "window.uvmsReplay.viewer.set_dirty()"
        )
        hidden = _shot(page)
    finally:
        page.close()
    assert errors == [] and requested_net == []
    assert n_bodies == 6  # one body per joint
    np.testing.assert_allclose(link, frames.poses["links/l6"][-1][:3, 3], atol=1e-5)
    w, x, y, z = rot_to_quat(frames.poses["vehicle"][-1][:3, :3])
    assert abs(np.dot(veh, [x, y, z, w])) == pytest.approx(1.0, abs=1e-5)
    assert np.any(np.abs(shown - hidden) > 0.1, axis=-1).mean() > 0.005  # the arm is drawn


def test_a_urdf_mesh_file_is_drawn_by_the_viewer(browser, short_run, tmp_path):
    """A link's STL visual, embedded in the page, loads in the viewer as its 4 triangles."""
    from test_viz_urdf import mesh_arm

    page, errors, requested_net = _open(
        browser, write_replay(short_run, tmp_path / "mesh.html", arm=mesh_arm(tmp_path))
    )
    try:
        node = page.evaluate(
            "(() => { let n = null; window.uvmsReplay.viewer.scene.traverse(o => {"
            " if (o.geometry && o.geometry.attributes && o.geometry.attributes.position &&"
            " o.geometry.attributes.position.count === 12) n = o.type; }); return n; })()"
        )
    finally:
        page.close()
    assert errors == [] and requested_net == []
    assert node == "Mesh"


def test_the_slider_reaches_the_last_frame(browser, elbow_run, tmp_path):
    """A run of 0.994 s at 25 frames per second: the slider's end shows the last row."""
    page, errors, _ = _open(browser, write_replay(elbow_run, tmp_path / "end.html"))
    try:
        page.locator("#time").fill("100")  # past the end: the slider's largest value
        shown = float(re.match(r"t = ([\d.]+) s", page.locator("#clock").inner_text()).group(1))
    finally:
        page.close()
    assert shown == pytest.approx(elbow_run.t[-1], abs=0.006)  # shown to 0.01 s; a step short: 0.96
    assert errors == []
