"""Wrist force/torque sensor (section 6.2): the contact wrench in the wrist frame with the
thesis's sign (compression negative, chapter 7), and the sensor model: bias, seeded noise,
first-order filter, saturation, sample and hold, rejection of non-finite input."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from uvms.contact import (
    CompliantTip,
    Plane,
    contact,
    contact_wrench_in_wrist,
    filter_factor,
    sensor_init,
    sensor_step,
)
from uvms.scenarios.schema import SensorSpec

L3 = 0.1763  # tool length (m), appendix D.3


def _frame_with_z(z, seed):
    """A rotation R_wp whose third column is the unit vector z (built without uvms.spatial)."""
    a = np.random.default_rng(seed).normal(size=3)
    x = a - (a @ z) * z
    x /= np.linalg.norm(x)
    return np.column_stack((x, np.cross(z, x), z))


def _run(params, wrenches, times, state=None):
    state = sensor_init(params) if state is None else state
    out = []
    for w, t in zip(wrenches, times, strict=True):
        reading, state = sensor_step(params, state, w, t)
        out.append(reading)
    return out, state


# --- the contact wrench in the wrist frame ---------------------------------------------------


@pytest.mark.parametrize("seed", range(6))
def test_pressing_along_the_tool_axis_reads_negative_fz(seed):
    n = Rotation.random(rng=seed).as_matrix()[:, 2]
    plane = Plane(np.random.default_rng(seed).normal(size=3), n)
    R_wp = _frame_with_z(-n, seed)  # tool axis p_z points into the surface
    x_rigid = plane.point - 0.0125 * n
    x_p = x_rigid - R_wp @ (0.0, 0.0, L3)  # Eq. (D.8)
    c = contact(CompliantTip(), plane, x_rigid)
    wrench = contact_wrench_in_wrist(R_wp, x_p, c.force_w, c.x_tip_w)
    assert np.allclose(wrench, (0.0, 0.0, -10.0, 0.0, 0.0, 0.0), atol=1e-10)


def test_pulling_reads_positive_fz():
    R_wp = np.eye(3)
    wrench = contact_wrench_in_wrist(R_wp, np.zeros(3), (0.0, 0.0, 3.0), (0.0, 0.0, L3))
    assert wrench[2] == pytest.approx(3.0)


@pytest.mark.parametrize("seed", range(5))
def test_moment_about_the_wrist_matches_world_route(seed):
    rng = np.random.default_rng(seed)
    R_wp = Rotation.random(rng=seed).as_matrix()
    x_p, f_w = rng.normal(size=3), rng.normal(size=3)
    x_c = x_p + R_wp @ (0.01 * rng.normal(), 0.01 * rng.normal(), L3)
    wrench = contact_wrench_in_wrist(R_wp, x_p, f_w, x_c)
    m_w = np.cross(x_c - x_p, f_w)  # moment about p, world axes, then rotated into p
    assert np.allclose(wrench[:3], R_wp.T @ f_w)
    assert np.allclose(wrench[3:], R_wp.T @ m_w)


def test_inclined_contact_gives_lateral_force_and_moment():
    # Tool tilted by 0.2 rad about p_y against the plane z = 0 (normal +z): a force on p_x
    # appears (case 7.2), and a moment about p_y of L3 times the lateral force.
    th = 0.2
    R_wp = Rotation.from_euler("y", np.pi + th).as_matrix()
    plane = Plane((0.0, 0.0, 0.0), (0.0, 0.0, 1.0))
    x_rigid = np.array([0.0, 0.0, -0.01])
    x_p = x_rigid - R_wp @ (0.0, 0.0, L3)
    c = contact(CompliantTip(), plane, x_rigid)
    f = 8.0
    wrench = contact_wrench_in_wrist(R_wp, x_p, c.force_w, c.x_tip_w)
    f_p = R_wp.T @ (0.0, 0.0, f)
    assert np.allclose(wrench[:3], f_p)
    assert wrench[2] == pytest.approx(-f * math.cos(th))
    assert abs(wrench[0]) == pytest.approx(f * math.sin(th))
    x_c_p = R_wp.T @ (c.x_tip_w - x_p)
    assert np.allclose(wrench[3:], np.cross(x_c_p, f_p))
    assert abs(wrench[4]) > 0.1


# --- the sensor model ------------------------------------------------------------------------


def test_bias_is_added_exactly():
    bias = np.array([0.5, -1.0, 2.0, 0.01, -0.02, 0.03])
    params = SensorSpec(bias=bias, sample_rate_hz=1000.0)
    w = np.array([1.0, 2.0, -10.0, 0.1, 0.2, 0.3])
    readings, _ = _run(params, [w] * 5, [k / 1000 for k in range(5)])
    for r in readings:
        assert np.allclose(r.wrench, w + bias, rtol=0, atol=1e-15)
        assert not r.saturated.any() and not r.rejected


def test_noise_statistics():
    n = 20000
    std = np.array([0.5, 1.0, 2.0, 0.01, 0.02, 0.03])
    params = SensorSpec(noise_std=std, sample_rate_hz=1000.0, seed=7)
    w = np.array([1.0, -2.0, 3.0, 0.0, 0.1, -0.1])
    readings, _ = _run(params, [w] * n, [k / 1000 for k in range(n)])
    e = np.array([r.wrench for r in readings]) - w
    # Bounds at 5 standard errors (two-sided probability of a false failure ~ 6e-7 per axis).
    assert np.all(np.abs(e.mean(axis=0)) < 5 * std / math.sqrt(n))
    assert np.all(np.abs(e.std(axis=0, ddof=1) / std - 1.0) < 5 / math.sqrt(2 * (n - 1)))
    z = e / std
    corr = np.corrcoef(z.T)
    assert np.all(np.abs(corr - np.eye(6)) < 5 / math.sqrt(n))  # axes independent
    lag1 = np.mean(z[1:] * z[:-1], axis=0)
    assert np.all(np.abs(lag1) < 5 / math.sqrt(n))  # white in time


@pytest.mark.parametrize("dt_call", [1 / 8000, 0.001, 0.007])
def test_filtered_noise_level_does_not_depend_on_the_call_rate(dt_call):
    """Stationary std of y = a y + (1 - a)(u + n) is std sqrt((1 - a)/(1 + a)), however read."""
    rate, T, n = 8000.0, 0.001, 6000
    std = np.array([1.0, 2.0, 0.5, 0.01, 0.02, 0.03])
    params = SensorSpec(noise_std=std, time_constant_s=T, sample_rate_hz=rate, seed=11)
    a = math.exp(-1 / (rate * T))
    expected = std * math.sqrt((1 - a) / (1 + a))  # 0.25 std at 8 kHz, T = 1 ms
    times = [0.01 + k * dt_call for k in range(n)]  # from t = 10 T: the start has died out
    readings, _ = _run(params, [np.zeros(6)] * n, times)
    ratio = np.array([r.wrench for r in readings]).std(axis=0) / expected
    # Readings 1/8000 s apart are correlated (a = 0.88): ~740 independent ones per axis, six
    # independent axes, so the pooled ratio has a standard error of about 1.1 %. One draw per
    # call instead of per sample would read 0.68 std at 1 kHz, a ratio of 2.7.
    assert abs(ratio.mean() - 1.0) < 0.05


def test_same_seed_same_sequence_other_seed_another():
    def seq(seed):
        p = SensorSpec(noise_std=np.ones(6), sample_rate_hz=100.0, seed=seed)
        readings, _ = _run(p, [np.zeros(6)] * 50, [k / 100 for k in range(50)])
        return np.array([r.wrench for r in readings])

    assert np.array_equal(seq(3), seq(3))
    assert not np.allclose(seq(3), seq(4))


def test_step_is_pure():
    params = SensorSpec(noise_std=np.ones(6), time_constant_s=0.02, seed=1)
    state = sensor_init(params)
    y_before = state.y.copy()
    r1, s1 = sensor_step(params, state, np.ones(6), 0.001)
    r2, s2 = sensor_step(params, state, np.ones(6), 0.001)
    assert np.array_equal(r1.wrench, r2.wrench)
    assert np.array_equal(state.y, y_before) and state.k_last is None
    r3, _ = sensor_step(params, s1, np.ones(6), 0.002)
    assert not np.array_equal(r3.wrench, r1.wrench)


@pytest.mark.parametrize(("rate", "dt_call"), [(1000.0, 0.001), (8000.0, 0.007), (300.0, 0.007)])
def test_filter_step_response(rate, dt_call):
    T = 0.05
    amp = np.array([10.0, -5.0, 1.0, 0.2, -0.1, 0.05])
    params = SensorSpec(time_constant_s=T, sample_rate_hz=rate)
    times = [k * dt_call for k in range(60)]
    readings, _ = _run(params, [amp] * len(times), times)
    for t, r in zip(times, readings, strict=True):
        t_sample = math.floor(t * rate + 1e-6) / rate  # last sample instant, held since
        assert np.allclose(r.wrench, amp * (1 - math.exp(-t_sample / T)), rtol=1e-12, atol=1e-14)


def test_filter_off_passes_input_through_and_init_can_start_in_steady_state():
    w0 = np.array([0.0, 0.0, -10.0, 0.0, 0.1, 0.0])
    params = SensorSpec(time_constant_s=0.1, bias=np.full(6, 0.5))
    state = sensor_init(params, t0=0.0, wrench_p0=w0)
    assert np.allclose(state.output, w0 + 0.5)
    readings, _ = _run(params, [w0] * 20, [k * 0.007 for k in range(20)], state)
    assert all(np.allclose(r.wrench, w0 + 0.5, atol=1e-13) for r in readings)
    off = SensorSpec(time_constant_s=0.0)
    r, _ = sensor_step(off, sensor_init(off), w0, 0.0)
    assert np.array_equal(r.wrench, w0)


def test_saturation_clips_and_flags_after_the_filter():
    sat = np.array([5.0, np.inf, 20.0, 1.0, 1.0, 1.0])  # 0 in the spec: no limit on f_y
    params = SensorSpec(saturation=np.where(np.isinf(sat), 0.0, sat), time_constant_s=0.01,
                        sample_rate_hz=1000.0)  # fmt: skip
    w = np.array([-8.0, 1e6, 10.0, 0.5, -3.0, 1.0])
    times = [k / 1000 for k in range(100)]
    readings, state = _run(params, [w] * len(times), times)
    for t, r in zip(times, readings, strict=True):
        y = w * (1 - math.exp(-t / 0.01))
        assert np.allclose(r.wrench, np.clip(y, -sat, sat), rtol=1e-12, atol=1e-12)
        assert np.array_equal(r.saturated, np.abs(y) > sat)
    last = readings[-1]
    assert np.array_equal(last.saturated, [True, False, False, False, True, False])
    assert last.wrench[0] == -5.0 and last.wrench[4] == -1.0
    assert state.y[0] < -7.9  # the filter itself is not clipped: no wind-up at the limit


def test_sample_and_hold_at_the_sample_rate():
    params = SensorSpec(noise_std=np.full(6, 0.1), sample_rate_hz=100.0, seed=2)
    times = [k / 1000 for k in range(100)]  # calls at 1 kHz, samples at 100 Hz
    inputs = [np.zeros(6) if k < 55 else np.full(6, 3.0) for k in range(100)]
    readings, _ = _run(params, inputs, times)
    for k, r in enumerate(readings):
        assert r.new_sample == (k % 10 == 0)
        held = readings[10 * (k // 10)]
        assert np.array_equal(r.wrench, held.wrench)
    assert np.all(np.abs(readings[59].wrench) < 1.0)  # the step at 55 ms is not yet sampled
    assert np.all(np.abs(readings[60].wrench - 3.0) < 1.0)  # sampled at 60 ms


def test_non_finite_input_is_rejected_and_held():
    params = SensorSpec(time_constant_s=0.05, sample_rate_hz=1000.0)
    state = sensor_init(params)
    good, state = sensor_step(params, state, np.ones(6), 0.001)
    bad_in = np.array([np.nan, 1.0, 1.0, 1.0, np.inf, 1.0])
    bad, state2 = sensor_step(params, state, bad_in, 0.002)
    assert bad.rejected and not bad.new_sample
    assert np.array_equal(bad.wrench, good.wrench)
    assert state2 is state
    after, state3 = sensor_step(params, state2, np.ones(6), 0.002)
    assert after.new_sample and not after.rejected
    assert np.all(np.isfinite(state3.y))


def test_time_checks():
    params = SensorSpec(sample_rate_hz=1000.0)
    _, state = sensor_step(params, sensor_init(params), np.zeros(6), 0.010)
    with pytest.raises(ValueError, match="^t"):
        sensor_step(params, state, np.zeros(6), 0.005)
    with pytest.raises(ValueError, match="^t"):
        sensor_step(params, state, np.zeros(6), np.nan)
    with pytest.raises(ValueError, match="^wrench_true_p"):
        sensor_step(params, state, np.zeros(3), 0.02)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"bias": np.zeros(5)}, "bias"),
        ({"bias": [0, 0, np.nan, 0, 0, 0]}, "bias"),
        ({"noise_std": [0, 0, -1.0, 0, 0, 0]}, "noise_std"),
        ({"noise_std": np.full(6, np.inf)}, "noise_std"),
        ({"time_constant_s": -0.1}, "time_constant_s"),
        ({"time_constant_s": np.nan}, "time_constant_s"),
        ({"saturation": [1, 1, -1, 1, 1, 1]}, "saturation"),
        ({"saturation": [1, 1, np.inf, 1, 1, 1]}, "saturation"),  # none is 0, not inf
        ({"saturation": [1, 1, -np.inf, 1, 1, 1]}, "saturation"),
        ({"saturation": [1, 1, np.nan, 1, 1, 1]}, "saturation"),
        ({"saturation": np.ones(5)}, "saturation"),
        ({"saturation": "abcdef"}, "saturation"),
        ({"saturation": [None] * 6}, "saturation"),
        ({"sample_rate_hz": 0.0}, "sample_rate_hz"),
        ({"sample_rate_hz": np.inf}, "sample_rate_hz"),
        ({"seed": -1}, "seed"),
        ({"seed": 1.5}, "seed"),
        ({"seed": True}, "seed"),
    ],
)
def test_params_validation(kwargs, field):
    with pytest.raises(ValueError, match=f"^{field}"):
        SensorSpec(**kwargs)


def test_params_defaults_are_an_ideal_sensor():
    p = SensorSpec()
    assert np.array_equal(p.bias, np.zeros(6)) and np.array_equal(p.noise_std, np.zeros(6))
    assert p.saturation == (0.0,) * 6 and np.all(np.isposinf(p.limit))  # 0: no limit
    assert p.time_constant_s == 0.0 and filter_factor(p) == 0.0
    assert p.sample_rate_hz == 8000.0


def test_limit_is_inf_exactly_where_the_saturation_is_zero():
    p = SensorSpec(saturation=(5.0, 0.0, 20.0, 0.0, 1.5, 0.0))
    assert p.limit == (5.0, math.inf, 20.0, math.inf, 1.5, math.inf)


def test_filter_factor_is_the_exact_discretisation():
    p = SensorSpec(time_constant_s=0.002, sample_rate_hz=1000.0)
    assert filter_factor(p) == math.exp(-0.5)  # exp(-1 / (rate T))


def test_the_old_parameter_class_is_refused_by_type():
    with pytest.raises(TypeError, match="^params: expected a SensorSpec"):
        sensor_init({"time_constant": 0.1})  # type: ignore[arg-type]


def test_init_validation():
    params = SensorSpec()
    with pytest.raises(ValueError, match="^wrench_p0"):
        sensor_init(params, wrench_p0=np.zeros(3))
    with pytest.raises(ValueError, match="^t0"):
        sensor_init(params, t0=np.inf)
