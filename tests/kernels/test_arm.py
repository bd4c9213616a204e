"""uvms.kernels.arm: the protections and the joint-rate limits, each against its definition."""

import math

import numpy as np
import pytest

from uvms.faults import Fault
from uvms.kernels.arm import condition_scale, frame_gate, init_arm_state, limit_rates


def test_condition_scale_is_linear_between_slow_and_stop():
    assert condition_scale(50.0, 100.0, 1000.0, 0.1) == 1.0
    assert condition_scale(550.0, 100.0, 1000.0, 0.1) == pytest.approx(0.55)
    assert condition_scale(1000.0, 100.0, 1000.0, 0.1) == 0.0
    assert condition_scale(math.nan, 100.0, 1000.0, 0.1) == 0.0


def test_speed_limit_keeps_the_direction_and_position_limits_cut():
    q = np.zeros(6)
    out = np.zeros(6)
    qd_max = np.full(6, 1.0)
    q_min, q_max = np.full(6, -1.0), np.full(6, 1.0)
    u = (4.0, 2.0, -1.0, 0.0, 0.5, 0.0)
    assert limit_rates(out, q, u, 1.0, qd_max, q_min, q_max, 0.01)
    np.testing.assert_allclose(out, np.array(u) / 4.0)  # scaled as a whole
    # near the upper limit: the command that would cross it is cut to reach it exactly
    q2 = np.full(6, 0.995)
    assert limit_rates(out, q2, (1.0,) * 6, 1.0, qd_max, q_min, q_max, 0.01)
    np.testing.assert_allclose(out, (1.0 - 0.995) / 0.01)
    assert not limit_rates(out, q, (0.1,) * 6, 1.0, qd_max, q_min, q_max, 0.01)


def test_frame_gate_holds_the_last_good_frame_then_faults():
    st = init_arm_state()
    good = (1.0, 2.0, 3.0, 0.0, 0.0, 0.0)
    bad = (math.nan, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert not frame_gate(st, good, 2)
    for _ in range(2):
        assert frame_gate(st, bad, 2)
        assert st.fault == 0 and st.w_good[0] == 1.0 and st.held == 1.0
    frame_gate(st, bad, 2)  # the third in a row: more than 2
    assert st.fault == Fault.SENSOR and st.fault_value == 3
