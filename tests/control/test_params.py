"""The public controllers' parameter record has the simulator's layout: the same dtype (so the
kernels read the same fields, and one compiled kernel serves both), the controller's own
tables in their places, and the preferred posture's numbers of (4.50), (6.3) computed
independently here from the arm's forward kinematics and Jacobian."""

from __future__ import annotations

import numpy as np
import pytest

from uvms.arms import zebra_zero
from uvms.control.params import controller_params
from uvms.frames import zenom_mounting
from uvms.kernels import records
from uvms.scenarios import load_scenario
from uvms.sim.params import build_params


@pytest.mark.parametrize("name", ["line-contact", "circle"])
def test_same_layout_and_numbers_as_the_simulators(name):
    s = load_scenario(name)
    arm, M = zebra_zero(), zenom_mounting()
    P = build_params(s, arm, M)
    p = controller_params(arm, M, arm_spec=s.arm, vehicle_spec=s.vehicle,
                          tip_stiffness=s.tip_stiffness, q_star=P.q_star)  # fmt: skip
    assert p.dtype == P.p.dtype
    assert p.arm.tobytes() == records.record(s.arm).tobytes()
    assert p.vehicle.tobytes() == records.record(s.vehicle).tobytes()
    q = P.q_star
    w_star = abs(np.linalg.det(arm.jacobian(q, point="wrist")[:3, :3]))  # (6.3)
    assert p.d.w_star == pytest.approx(w_star, rel=1e-12)
    np.testing.assert_allclose(np.reshape(p.d.R_be_star, (3, 3)), arm.fk(q)[:3, :3], atol=1e-15)
    np.testing.assert_allclose(p.d.x_e_b_star, arm.fk(q)[:3, 3], atol=1e-15)
    np.testing.assert_allclose(p.d.qd_max, np.radians(s.arm.qd_max_deg_s), rtol=1e-15)
    assert p.d.tip_stiffness == s.tip_stiffness
    assert p.d.align_a == pytest.approx(np.exp(-s.vehicle.period_s / s.vehicle.alignment_filter_s))
