"""Compliant tip (appendix D.3): K delta along the outward normal, checked analytically, against
the spring's potential energy by finite differences, and for continuity at touch-down."""

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from uvms.arms import zebra_zero
from uvms.contact import CompliantTip, Cylinder, Plane, contact
from uvms.control.params import controller_params
from uvms.frames import zenom_mounting
from uvms.scenarios.schema import TIP_STIFFNESS, Scenario
from uvms.sim.params import Derived

X_E0 = np.array([0.6855, 0.008, 0.03592])  # tool tip at t = 0, Eq. (7.1b)


def _energy(tip, surface, x):
    """Spring potential 0.5 K delta^2 (J), an independent route to the force."""
    delta = max(0.0, -surface.signed_distance(x))
    return 0.5 * tip.stiffness * delta**2


def test_default_stiffness_is_the_thesis_value():
    assert CompliantTip().stiffness == 800.0  # D.3


def test_every_default_tip_stiffness_is_the_scenario_s():
    """K's default is declared once (the schema); the tip, the controllers' record and the
    derived numbers read it there."""
    K = Scenario().tip_stiffness
    assert K == TIP_STIFFNESS == 800.0
    assert CompliantTip().stiffness == K and Derived().tip_stiffness == K
    assert controller_params(zebra_zero(), zenom_mounting()).d.tip_stiffness == K


@pytest.mark.parametrize("R", Rotation.random(10, rng=11).as_matrix())
def test_12_5_mm_into_a_plane_gives_10_N_along_its_normal(R):
    n = R[:, 2]
    p = np.random.default_rng(12).normal(size=3)
    plane = Plane(p, n)
    foot = p + 0.3 * R[:, 0] - 0.1 * R[:, 1]
    c = contact(CompliantTip(), plane, foot - 0.0125 * n)
    assert c.in_contact
    assert c.delta == pytest.approx(0.0125, abs=1e-14)
    assert np.linalg.norm(c.force_w) == pytest.approx(10.0, abs=1e-11)
    assert np.allclose(c.force_w, 10.0 * n, atol=1e-11)
    assert np.allclose(c.x_tip_w, foot, atol=1e-14)
    assert np.allclose(c.normal_w, n)


def test_case_7_1_1_start_presses_8_N_with_tip_on_the_plane():
    plane = Plane((0.6755, 0.0, 0.0), (-1.0, 0.0, 0.0))
    c = contact(CompliantTip(), plane, X_E0)
    assert c.delta == pytest.approx(0.010, abs=1e-12)
    assert np.allclose(c.force_w, (-8.0, 0.0, 0.0), atol=1e-9)  # 800 N/m * 10 mm, toward -x
    assert np.allclose(c.x_tip_w, (0.6755, 0.008, 0.03592))


@pytest.mark.parametrize("delta", [1e-4, 0.005, 0.0125, 0.05])
def test_cylinder_radial_penetration(delta):
    R = Rotation.from_rotvec([0.3, -0.2, 0.5]).as_matrix()
    p, a, radius = np.array([0.9, 0.0, 0.1]), R[:, 2], 0.3
    u = (R[:, 0] + R[:, 1]) / np.sqrt(2.0)
    cyl = Cylinder(p, a, radius)
    tip = CompliantTip(stiffness=1234.0)
    c = contact(tip, cyl, p + 0.4 * a + (radius - delta) * u)
    assert c.in_contact
    assert c.delta == pytest.approx(delta, abs=1e-14)
    assert np.allclose(c.force_w, 1234.0 * delta * u, atol=1e-11)
    assert np.allclose(c.x_tip_w, p + 0.4 * a + radius * u, atol=1e-14)


@pytest.mark.parametrize(
    "surface",
    [Plane((0.2, 0.1, 0.0), (1.0, -0.5, 0.3)), Cylinder((0.0, 0.0, 0.0), (0.2, 0.1, 1.0), 0.3)],
)
def test_force_is_minus_gradient_of_spring_energy(surface):
    tip = CompliantTip()
    rng = np.random.default_rng(13)
    h = 1e-7
    for _ in range(10):
        on = surface.closest_point(rng.normal(size=3))
        x = on - rng.uniform(0.001, 0.02) * surface.normal(on)  # 1 to 20 mm inside
        grad = np.array(
            [
                (_energy(tip, surface, x + h * e) - _energy(tip, surface, x - h * e)) / (2 * h)
                for e in np.eye(3)
            ]
        )
        assert np.allclose(contact(tip, surface, x).force_w, -grad, atol=1e-6)


@pytest.mark.parametrize(
    "surface",
    [Plane((0.0, 0.0, 0.0), (0.0, 0.0, 1.0)), Cylinder((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.3)],
)
def test_no_force_outside(surface):
    rng = np.random.default_rng(14)
    for _ in range(20):
        x = surface.closest_point(rng.normal(size=3))
        x = x + rng.uniform(0.0, 0.5) * surface.normal(x)
        c = contact(CompliantTip(), surface, x)
        assert not c.in_contact
        assert c.delta == 0.0
        assert np.array_equal(c.force_w, np.zeros(3))
        assert np.array_equal(c.x_tip_w, x)


def test_continuity_at_touch_down():
    tip, plane = CompliantTip(), Plane((0.5, 0.0, 0.0), (-1.0, 0.0, 0.0))
    on = np.array([0.5, 0.2, -0.1])
    at = contact(tip, plane, on)
    assert not at.in_contact and np.array_equal(at.force_w, np.zeros(3))
    for eps in (1e-3, 1e-6, 1e-9, 1e-12):
        inside = contact(tip, plane, on + (eps, 0.0, 0.0))
        outside = contact(tip, plane, on - (eps, 0.0, 0.0))
        assert inside.in_contact and not outside.in_contact
        assert np.linalg.norm(inside.force_w - outside.force_w) == pytest.approx(800.0 * eps)
        assert np.linalg.norm(inside.x_tip_w - outside.x_tip_w) <= 2 * eps


def test_force_is_lipschitz_with_constant_K_across_a_plane():
    tip = CompliantTip()
    plane = Plane((0.0, 0.0, 0.0), (0.3, 0.4, 1.2))
    rng = np.random.default_rng(15)
    for _ in range(200):
        x1 = 0.01 * rng.normal(size=3)
        x2 = x1 + 0.005 * rng.normal(size=3)
        df = np.linalg.norm(contact(tip, plane, x1).force_w - contact(tip, plane, x2).force_w)
        assert df <= tip.stiffness * np.linalg.norm(x1 - x2) * (1 + 1e-12)


def test_contact_does_not_mutate_and_returns_read_only_arrays():
    x = np.array([0.0, 0.0, -0.01])
    c = contact(CompliantTip(), Plane((0, 0, 0), (0, 0, 1)), x)
    assert np.array_equal(x, [0.0, 0.0, -0.01])
    with pytest.raises(ValueError):
        c.force_w[0] = 1.0


@pytest.mark.parametrize("bad", [0.0, -800.0, np.nan, np.inf, True, "stiff"])
def test_stiffness_validation(bad):
    with pytest.raises(ValueError, match="^stiffness"):
        CompliantTip(stiffness=bad)


@pytest.mark.parametrize("bad", [(0.0, 0.0), (0.0, np.nan, 0.0), None])
def test_rigid_point_validation(bad):
    with pytest.raises(ValueError, match="^x_rigid_w"):
        contact(CompliantTip(), Plane((0, 0, 0), (0, 0, 1)), bad)
