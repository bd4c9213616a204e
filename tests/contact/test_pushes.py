"""External pushes (chapter 8): raised-cosine ramps, flat top, zero outside; checked against
the closed-form area, symmetry, continuity of value and slope, and sums of pushes. A push is
the scenario's PushSpec."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from uvms.contact import push_force, push_profile
from uvms.scenarios.schema import PushSpec

F = np.array([-20.0, 5.0, 0.0])


def test_zero_outside_and_flat_top():
    p = PushSpec(t_start_s=2.0, duration_s=6.0, force_n=F, rise_s=1.5)
    for t in (0.0, 1.999, 8.0, 8.001, 100.0):
        assert np.array_equal(push_force([p], t), np.zeros(3))
    for t in (3.5, 5.0, 6.5):
        assert np.array_equal(push_force([p], t), F)


def test_raised_cosine_ramp_values():
    p = PushSpec(t_start_s=1.0, duration_s=4.0, force_n=F, rise_s=1.0)
    for frac in (0.1, 0.25, 0.5, 0.9):
        expected = 0.5 * (1 - math.cos(math.pi * frac))
        assert push_profile(p, 1.0 + frac) == pytest.approx(expected, abs=1e-15)
        assert push_profile(p, 5.0 - frac) == pytest.approx(expected, abs=1e-14)  # ramp down
    assert np.allclose(push_force([p], 1.5), 0.5 * F)


@pytest.mark.parametrize(("duration", "rise"), [(6.0, 1.5), (4.0, 2.0), (3.0, 0.0), (1.0, 0.1)])
def test_area_is_force_times_duration_minus_rise(duration, rise):
    p = PushSpec(t_start_s=0.5, duration_s=duration, force_n=F, rise_s=rise)
    pts = [0.5, 0.5 + rise, 0.5 + duration - rise, 0.5 + duration]
    area, _ = quad(lambda t: push_profile(p, t), 0.0, duration + 1.0, points=pts, limit=200)
    assert area == pytest.approx(duration - rise, rel=1e-9)  # each ramp has area rise / 2


def test_value_and_slope_are_continuous():
    p = PushSpec(t_start_s=0.5, duration_s=3.0, force_n=F, rise_s=0.8)
    t = np.linspace(0.0, 4.0, 40001)
    s = np.array([push_profile(p, x) for x in t])
    dt = t[1] - t[0]
    max_slope = math.pi / (2 * 0.8)
    assert np.max(np.abs(np.diff(s))) <= max_slope * dt * (1 + 1e-9)
    slope = np.diff(s) / dt
    assert np.max(np.abs(np.diff(slope))) < 1e-2  # no corner: slope changes smoothly
    assert np.all((s >= 0.0) & (s <= 1.0))


def test_rectangular_push_when_rise_is_zero():
    p = PushSpec(t_start_s=1.0, duration_s=2.0, force_n=F, rise_s=0.0)
    assert push_profile(p, 0.999) == 0.0 and push_profile(p, 1.0) == 1.0
    assert push_profile(p, 2.999) == 1.0 and push_profile(p, 3.0) == 0.0


def test_push_force_sums_pushes():
    a = PushSpec(0.0, 4.0, (1.0, 0.0, 0.0), 1.0)
    b = PushSpec(2.0, 4.0, (0.0, -3.0, 2.0), 0.5)
    for t in (-1.0, 0.5, 2.2, 3.0, 4.5, 7.0):
        each = push_profile(a, t) * np.array(a.force_n) + push_profile(b, t) * np.array(b.force_n)
        assert np.allclose(push_force([a, b], t), each)
    assert np.allclose(push_force([a, b], 3.0), (1.0, -3.0, 2.0))
    assert np.array_equal(push_force([], 1.0), np.zeros(3))
    assert np.array_equal(push_force((), 1.0), np.zeros(3))


def test_force_is_a_new_array():
    p = PushSpec(0.0, 2.0, F, 0.5)
    f = push_force([p], 1.0)
    f[0] = 99.0
    assert np.array_equal(push_force([p], 1.0), F)


def test_a_push_is_the_schema_s_push_spec():
    """The defaults are the [[pushes]] table's: a 10 N push from 5 s for 10 s, 1 s ramps."""
    p = PushSpec()
    assert push_profile(p, 4.999) == 0.0 and push_profile(p, 6.0) == 1.0
    assert push_profile(p, 5.5) == pytest.approx(0.5)
    assert np.array_equal(push_force([p], 10.0), (-10.0, 0.0, 0.0))
    with pytest.raises(TypeError, match=r"^pushes\[1\]: expected a PushSpec"):
        push_force([p, {"t_start": 1.0}], 1.0)  # type: ignore[list-item]


def test_two_ramps_may_fill_the_whole_push():
    p = PushSpec(0.0, 2.0, F, rise_s=1.0)
    assert push_profile(p, 1.0) == pytest.approx(1.0)
    with pytest.raises(ValueError, match="^t"):
        push_force([p], np.nan)
    with pytest.raises(ValueError, match="^t"):
        push_profile(p, np.inf)
