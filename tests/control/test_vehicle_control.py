"""The vehicle controller: reference (4.48)-(4.50), hysteresis (6.5), alignment, PID (6.7).

The controller's state is explicit (``state, out = ctl.step(state, inputs)``); :class:`_Run`
carries it from step to step for these tests."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uvms.arms import zebra_zero
from uvms.control import VehicleController, VehicleInputs
from uvms.control.vehicle import heading_of
from uvms.frames import R_wv, pose_in_world, zenom_mounting
from uvms.scenarios.schema import Gains, VehicleSpec
from uvms.tasks import Reference, axis_rotation

Q_STAR = np.radians([0.0, 45.0, -180.0, 180.0, -45.0, 90.0])


class _Run:
    """A vehicle controller and its state carried between steps (the tests' convenience)."""

    def __init__(self, ctl: VehicleController) -> None:
        self.ctl, self.state = ctl, ctl.init_state()
        self.w_star, self.manipulability = ctl.w_star, ctl.manipulability

    def step(self, inp: VehicleInputs):
        self.state, out = self.ctl.step(self.state, inp)
        return out

    def reset(self) -> None:
        self.state = self.ctl.init_state()

    def reference(self, ref: Reference, eta=(0.0, 0.0, 0.0)):
        """(x_v^d (2,), phi*) of a step at eta, without hysteresis or alignment (eta_ref)."""
        out = self.step(VehicleInputs(np.asarray(eta, dtype=float), Q_STAR, np.zeros(6), ref))
        return out.eta_ref[:2], out.eta_ref[2]


def _ctl(**kw) -> _Run:
    return _Run(VehicleController(zebra_zero(), zenom_mounting(), VehicleSpec(**kw), Q_STAR))


def _tool_ref(eta, q=Q_STAR) -> Reference:
    T = pose_in_world(zebra_zero().fk(q), np.asarray(eta, dtype=float), zenom_mounting())
    return Reference(T[:3, 3], np.zeros(3), T[:3, :3], np.zeros(3))


@pytest.mark.parametrize("eta", [(0.0, 0.0, 0.0), (0.3, -1.2, 0.7), (-2.0, 0.5, -2.5)])
def test_reference_inverts_the_forward_kinematics_at_q_star(eta):
    """(4.48): for the tool pose the arm has at q* from a vehicle at eta, the reference is eta."""
    c = _ctl()
    x_ref, phi = c.reference(_tool_ref(eta), eta)
    assert x_ref == pytest.approx(np.asarray(eta)[:2], abs=1e-12)
    assert phi == pytest.approx(eta[2], abs=1e-12)


def test_heading_of_inverts_R_wv():
    for phi in np.linspace(-3.0, 3.0, 13):
        assert heading_of(R_wv(phi)) == pytest.approx(phi, abs=1e-12)


def test_heading_reference_is_continuous_over_a_full_turn():
    """A tool turning 2 pi about z gives a heading reference that grows to 2 pi, unwrapped."""
    c = _ctl()
    ref0 = _tool_ref((0.0, 0.0, 0.0))
    c_point = np.array([0.9855, 0.008, 0.0])
    phis = []
    for a in np.linspace(0.0, 2 * math.pi, 200):
        R = axis_rotation(np.array([0.0, 0.0, 1.0]), a)
        ref = Reference(c_point + R @ (ref0.x_w - c_point), np.zeros(3), R @ ref0.R_we, np.zeros(3))
        phis.append(c.reference(ref)[1])
    assert np.all(np.diff(phis) > 0)
    assert phis[-1] == pytest.approx(2 * math.pi, abs=1e-9)


def test_pid_acts_on_the_error_in_the_vehicle_frame():
    """(4.59)/(6.7): a world error along +x, vehicle at heading 0 (front = world +x = +y_v),
    gives a thrust along +y_v only: tau = Kp R_vw e_w."""
    c = _ctl(gains=Gains((100.0, 100.0, 50.0)))
    eta = np.array([-0.1, 0.0, 0.0])  # vehicle 0.1 m behind its reference
    out = c.step(VehicleInputs(eta, Q_STAR, np.zeros(6), _tool_ref((0.0, 0.0, 0.0))))
    assert out.tau == pytest.approx([0.0, 10.0, 0.0], abs=1e-9)


def test_alignment_turns_the_reference_towards_the_force_source():
    """(4.52)-(4.57): a force from the vehicle's left-front adds the source's angle to the
    heading reference, through H(s) = 1/(1 + s) sampled every 140 ms; below F nothing."""
    c = _ctl(alignment=True, alignment_threshold_n=2.0, alignment_filter_s=1.0)
    ref = _tool_ref((0.0, 0.0, 0.0))
    # force on the tool in w pointing back-right: source at 45 deg to the left of the front
    f_w = np.array([-5.0, -5.0, 0.0])
    T_wp = pose_in_world(zebra_zero().fk_wrist(Q_STAR), np.zeros(3), zenom_mounting())
    wrench = np.concatenate((T_wp[:3, :3].T @ f_w, np.zeros(3)))
    mus = [c.step(VehicleInputs(np.zeros(3), Q_STAR, wrench, ref)).mu for _ in range(200)]
    a = math.exp(-0.14)
    assert mus[0] == pytest.approx((1 - a) * math.radians(45.0), rel=1e-9)
    assert mus[-1] == pytest.approx(math.radians(45.0), rel=1e-6)
    c.reset()
    weak = wrench * 0.1  # 0.71 N < F = 2 N
    assert c.step(VehicleInputs(np.zeros(3), Q_STAR, weak, ref)).mu == 0.0


def test_alignment_settles_facing_the_force_not_half_way():
    """With the vehicle already turned by the source's angle, the offset stays there (the
    literal 4.52 would return it towards 0 and settle half-way)."""
    c = _ctl(alignment=True)
    ref = _tool_ref((0.0, 0.0, 0.0))
    f_w = np.array([-5.0, -5.0, 0.0])
    eta = np.array([0.0, 0.0, math.radians(45.0)])
    T_wp = pose_in_world(zebra_zero().fk_wrist(Q_STAR), eta, zenom_mounting())
    wrench = np.concatenate((T_wp[:3, :3].T @ f_w, np.zeros(3)))
    for _ in range(200):
        out = c.step(VehicleInputs(eta, Q_STAR, wrench, ref))
    assert out.mu == pytest.approx(math.radians(45.0), rel=1e-6)
    assert out.eta_ref[:2] == pytest.approx([0.0, 0.0], abs=1e-12)  # (4.55): position kept


def test_hysteresis_holds_the_vehicle_until_manipulability_drops():
    """(6.5): Gamma = 0 keeps x_v^d = x_v while w(q) >= w_low; below it the reference of
    (4.48) comes back, and it goes off again only above w_high."""
    c = _ctl(hysteresis=True, w_low_ratio=0.8, w_high_ratio=0.95)
    ref = _tool_ref((0.0, 0.0, 0.0))
    eta = np.array([0.05, -0.02, 0.0])
    out = c.step(VehicleInputs(eta, Q_STAR, np.zeros(6), ref))
    assert not out.moving and out.eta_ref[:2] == pytest.approx(eta[:2])
    q_bad = Q_STAR.copy()
    q_bad[2] = math.radians(-120.0)  # elbow opened: w well below 0.8 w*
    assert c.manipulability(q_bad) < 0.8 * c.w_star
    out = c.step(VehicleInputs(eta, q_bad, np.zeros(6), ref))
    assert out.moving and out.eta_ref[:2] == pytest.approx([0.0, 0.0], abs=1e-12)
    q_mid = Q_STAR.copy()
    q_mid[2] = math.radians(-140.0)
    w_mid = c.manipulability(q_mid) / c.w_star
    assert 0.8 < w_mid < 0.95
    assert c.step(VehicleInputs(eta, q_mid, np.zeros(6), ref)).moving  # inside the band
    assert not c.step(VehicleInputs(eta, Q_STAR, np.zeros(6), ref)).moving
