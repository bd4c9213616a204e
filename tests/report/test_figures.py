"""The thesis's figures: their numbers, their data in the right units and places, the files."""

import dataclasses

import numpy as np
import pytest
from test_claims import X_E0, synthetic

from uvms.report.figures import GENERIC_FIGURES, thesis_figures, write_run_figures
from uvms.sim.result import Result

EXPECTED = {
    "line-contact": [f"7.{k}" for k in range(1, 8)],
    "line-approach": [f"7.{k}" for k in range(8, 15)],
    "circle": [f"7.{k}" for k in range(15, 22)],
    "regulation": [f"8.{k}" for k in range(1, 7)],
    "tracking": [f"8.{k}" for k in range(7, 13)],
}
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize("name", list(EXPECTED))
def test_each_case_gives_the_thesis_figure_numbers_with_data(name):
    figs = thesis_figures(name, synthetic(name))
    assert list(figs) == EXPECTED[name]
    for number, fig in figs.items():
        assert fig._suptitle.get_text().startswith(f"Fig. {number} — ")
        assert fig._suptitle.get_text().endswith("(this run)")
        assert fig.axes
        for ax in fig.axes:
            assert ax.has_data(), (number, ax.get_ylabel())


def test_titles_follow_the_captions():
    figs = thesis_figures("line-contact", synthetic("line-contact"))
    title = figs["7.1"]._suptitle.get_text()
    assert title == "Fig. 7.1 — Tool position, straight line with contact at t = 0 (this run)"
    assert (
        "ZENOM in the x-y and x-z planes"
        in thesis_figures("tracking", synthetic("tracking"))["8.11"]._suptitle.get_text()
    )


def test_unknown_name_is_refused():
    with pytest.raises(ValueError, match="name"):
        thesis_figures("spiral", synthetic("line-contact"))


def test_position_error_is_drawn_in_millimetres():
    # the tool is held 10 mm behind its reference by the plane (7.3): 10 on the e_x axis
    ax = thesis_figures("line-contact", synthetic("line-contact"))["7.3"].axes[0]
    assert "[mm]" in ax.get_ylabel()
    np.testing.assert_allclose(ax.lines[0].get_ydata(), 10.0, atol=1e-9)


def test_joints_are_drawn_in_degrees():
    axes = thesis_figures("regulation", synthetic("regulation"))["8.6"].axes
    assert len(axes) == 6
    np.testing.assert_allclose(axes[1].lines[0].get_ydata(), 45.0)  # q2 of q* (6.4)


def _artist(ax, gid):
    (line,) = [a for a in ax.lines if a.get_gid() == gid]
    return line


def test_top_view_puts_the_tool_tip_at_the_thesis_start_point():
    ax = thesis_figures("line-contact", synthetic("line-contact"))["7.6"].axes[0]
    x, y = _artist(ax, "arm-0").get_data()
    np.testing.assert_allclose((x[-1], y[-1]), X_E0[:2], atol=5e-5)  # (7.1b)
    # the vehicle's front at heading 0 is world +x (D.1)
    fx, fy = _artist(ax, "front-0").get_data()
    np.testing.assert_allclose((fx[-1] - fx[0], fy[-1] - fy[0]), (0.30, 0.0), atol=1e-12)


def test_front_of_a_turned_vehicle_is_column_two_of_R_wv():
    # heading 90 deg: R_wv's second column (cos, sin) points along world +y
    r = synthetic("regulation", veh_yaw=np.pi / 2, q1=0.0)
    ax = thesis_figures("regulation", r)["8.5"].axes[0]
    fx, fy = _artist(ax, "front-0").get_data()
    np.testing.assert_allclose((fx[-1] - fx[0], fy[-1] - fy[0]), (0.0, 0.30), atol=1e-12)
    # and the arm turns with it: its tip is then ahead of the vehicle along +y
    x, y = _artist(ax, "arm-0").get_data()
    np.testing.assert_allclose((x[-1], y[-1]), (-X_E0[1], X_E0[0]), atol=5e-5)


def test_circle_is_drawn_at_three_instants_and_tracking_in_two_views():
    circle = thesis_figures("circle", synthetic("circle"))["7.20"].axes[0]
    gids = sorted(a.get_gid() for a in circle.lines if (a.get_gid() or "").startswith("arm-"))
    assert gids == ["arm-0", "arm-1", "arm-2"]
    assert "t = 7 s" in [a.get_label() for a in circle.lines]
    assert len(thesis_figures("tracking", synthetic("tracking"))["8.11"].axes) == 2


def _is_png(path):
    return path.stat().st_size > 1000 and path.read_bytes()[:8] == PNG_MAGIC


def test_write_run_figures_of_a_thesis_case(tmp_path):
    paths = write_run_figures(synthetic("line-approach"), tmp_path)
    assert [p.name for p in paths] == [f"fig_7_{k}.png" for k in range(8, 15)]
    assert all(_is_png(p) for p in paths)
    assert sorted(tmp_path.iterdir()) == sorted(paths)  # nothing else, no temporary files


def test_write_run_figures_of_another_scenario(tmp_path):
    r = synthetic("tracking")
    custom = Result(dataclasses.replace(r.scenario, name="my-run"), r.data, r.names)
    paths = write_run_figures(custom, tmp_path / "out")
    assert [p.name for p in paths] == [f"{stem}.png" for stem in GENERIC_FIGURES]
    assert {"tool_position", "force", "errors", "vehicle", "plane_xy", "joints"} <= set(
        GENERIC_FIGURES
    )
    assert all(_is_png(p) for p in paths)
    assert sorted((tmp_path / "out").iterdir()) == sorted(paths)
