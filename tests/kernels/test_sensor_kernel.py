"""uvms.kernels.sensor (6.2): the first-order filter against its analytic step response,
sampling and hold, saturation, rejection of non-finite input, the noise's variance."""

import math

import numpy as np

from uvms.kernels import records
from uvms.kernels.sensor import init_sensor_state, sensor_init, sensor_step
from uvms.scenarios.schema import SensorSpec

INF6 = np.full(6, np.inf)


def _a(spec):
    return math.exp(-1.0 / (spec.sample_rate_hz * spec.time_constant_s))


def test_step_response_is_first_order():
    spec = SensorSpec(time_constant_s=0.01, sample_rate_hz=1000.0)
    sp, ss = records.record(spec), init_sensor_state()
    noise = np.zeros((200, 6))
    sensor_init(ss, sp, INF6, (0.0,) * 6, 0.0)
    w = (10.0, -4.0, 2.0, 0.5, 0.0, -1.0)
    for k in range(1, 60):
        sensor_step(ss, sp, INF6, _a(spec), w, k * 0.001, noise)
        expect = np.array(w) * (1.0 - math.exp(-k * 0.001 / 0.01))
        np.testing.assert_allclose(ss.out, expect, rtol=1e-12, atol=1e-14)


def test_reading_is_held_between_samples_and_a_gap_is_stepped_exactly():
    spec = SensorSpec(time_constant_s=0.02, sample_rate_hz=100.0)
    sp, ss = records.record(spec), init_sensor_state()
    noise = np.zeros((10, 6))
    sensor_init(ss, sp, INF6, (0.0,) * 6, 0.0)
    w = (1.0,) * 6
    sensor_step(ss, sp, INF6, _a(spec), w, 0.0, noise)  # the sample at t = 0
    sensor_step(ss, sp, INF6, _a(spec), w, 0.005, noise)  # between samples: held
    assert ss.out[0] == 0.0
    sensor_step(ss, sp, INF6, _a(spec), w, 0.03, noise)  # 3 periods later, in one go
    assert math.isclose(ss.out[0], 1.0 - math.exp(-0.03 / 0.02), rel_tol=1e-12)


def test_bias_saturation_and_non_finite_input():
    spec = SensorSpec(bias=(1.0, 0, 0, 0, 0, 0), saturation=(5.0,) * 6)
    sp, ss = records.record(spec), init_sensor_state()
    lim = np.full(6, 5.0)
    noise = np.zeros((10, 6))
    sensor_init(ss, sp, lim, (0.0,) * 6, 0.0)
    sensor_step(ss, sp, lim, 0.0, (10.0, -2.0, 0.0, 0.0, 0.0, 0.0), 0.001, noise)
    assert ss.out[0] == 5.0 and ss.saturated[0] == 1.0  # 10 + 1 clipped at 5
    assert ss.out[1] == -2.0 and ss.saturated[1] == 0.0
    before = np.array(ss.out)
    sensor_step(ss, sp, lim, 0.0, (math.nan, 0.0, 0.0, 0.0, 0.0, 0.0), 0.002, noise)
    np.testing.assert_array_equal(ss.out, before)  # rejected: the last reading stays
    assert ss.noise_i == 1  # and no noise row was used


def test_filtered_noise_has_the_exact_stationary_variance():
    spec = SensorSpec(noise_std=(2.0,) * 6, time_constant_s=0.005, sample_rate_hz=1000.0)
    sp, ss = records.record(spec), init_sensor_state()
    n = 40000
    noise = np.random.default_rng(1).standard_normal((n + 1, 6))
    sensor_init(ss, sp, INF6, (0.0,) * 6, 0.0)
    ys = np.empty(n)
    a = _a(spec)
    for k in range(n):
        sensor_step(ss, sp, INF6, a, (0.0,) * 6, k * 0.001, noise)
        ys[k] = ss.out[0]
    # y_k = a y_(k-1) + g n_k, g^2 = std^2 (1 - a)^2 / (1 - a^2): var = std^2 (1 - a) / (1 + a)
    var = 4.0 * (1 - a) / (1 + a)
    assert abs(ys[1000:].var() / var - 1.0) < 0.05
