"""Full 6-DOF ROV model, Eq. (3.1)-(3.8), restoring forces, kinematics, planar embedding."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.linalg import expm
from scipy.optimize import root

from oracles import coriolis_from_mass, damping_matrix, rk4_step
from uvms.kernels import rov6 as rov6_kernels
from uvms.kernels.records import floats
from uvms.spatial import quat_to_rot, rot_to_quat, rot_x, rot_y, rpy_to_rot, skew
from uvms.vehicles import rov3, rov6
from uvms.vehicles.rov3 import Rov3Params
from uvms.vehicles.rov6 import Rov6Params

RNG_SEED = 1994


def _random_spd(rng: np.random.Generator, n: int = 6, floor: float = 0.5) -> np.ndarray:
    A = rng.normal(size=(n, n))
    return A @ A.T + floor * np.eye(n)


def _random_params(rng: np.random.Generator) -> Rov6Params:
    """A vehicle with a dense SPD M, dense PSD D_lin and g = 0 (W = B, r_g = r_b)."""
    L = rng.normal(size=(6, 3))
    r = rng.normal(scale=0.1, size=3)
    return Rov6Params(
        M=_random_spd(rng),
        D_lin=L @ L.T,
        d_quad=rng.uniform(0.0, 5.0, size=6),
        W=100.0,
        B=100.0,
        r_g=r,
        r_b=r,
    )


def _D1(phi: float) -> np.ndarray:
    """R_wv of (D.1), typed from the thesis."""
    s, c = np.sin(phi), np.cos(phi)
    return np.array([[s, c, 0.0], [-c, s, 0.0], [0.0, 0.0, 1.0]])


# --- Coriolis (3.4) -------------------------------------------------------------------------


def test_coriolis_skew_symmetric_and_workless_for_random_spd_mass():
    rng = np.random.default_rng(RNG_SEED)
    for _ in range(50):
        M = _random_spd(rng)
        nu = rng.normal(size=6)
        C = coriolis_from_mass(M, nu)
        np.testing.assert_allclose(C, -C.T, atol=0.0)
        assert abs(nu @ C @ nu) <= 1e-12 * np.max(np.abs(M)) * (nu @ nu)


def test_coriolis_matches_kirchhoff_equations():
    """C(nu) nu = [omega x p; v x p + omega x h], p, h the momenta of T = nu^T M nu / 2."""
    rng = np.random.default_rng(RNG_SEED + 1)
    for _ in range(20):
        M = _random_spd(rng)
        nu = rng.normal(size=6)
        momentum = M @ nu
        p, h = momentum[:3], momentum[3:]
        v, w = nu[:3], nu[3:]
        expected = np.concatenate((np.cross(w, p), np.cross(v, p) + np.cross(w, h)))
        np.testing.assert_allclose(coriolis_from_mass(M, nu) @ nu, expected, atol=1e-12)


def test_the_kernel_s_coriolis_is_3_4a_of_the_total_mass():
    """The law is the kernel's product C(nu) nu (uvms.kernels.rov6.coriolis_times), with the
    vehicle's total inertia M = M_RB + M_A, against the oracle's matrix of (3.4a)."""
    p = Rov6Params.bluerov2_heavy()
    rng = np.random.default_rng(RNG_SEED + 5)
    for _ in range(10):
        nu = rng.normal(size=6)
        got = rov6_kernels.coriolis_times(p.record, floats(nu))
        np.testing.assert_allclose(got, coriolis_from_mass(p.M, nu) @ nu, rtol=1e-13, atol=1e-13)


def test_damping_is_3_5_with_the_published_figures():
    p = Rov6Params.bluerov2_heavy(frame="ned")
    nu = np.array([0.5, -0.2, 0.1, 0.0, -1.0, 2.0])
    expected = np.diag(
        [13.7 + 141 * 0.5, 217 * 0.2, 33 + 190 * 0.1, 0.0, 0.8 + 0.47 * 1.0, 1.5 * 2.0]
    )
    np.testing.assert_allclose(damping_matrix(p, nu), expected)  # the oracle, by hand
    got = rov6_kernels.damping_times(p.record, floats(nu))  # the law
    np.testing.assert_allclose(got, expected @ nu, rtol=1e-13, atol=1e-13)


# --- dynamics (3.1) --------------------------------------------------------------------------


def test_nu_dot_satisfies_3_1():
    rng = np.random.default_rng(RNG_SEED + 2)
    p = Rov6Params.bluerov2_heavy()
    for _ in range(10):
        nu = rng.normal(size=6)
        tau = rng.normal(scale=20.0, size=6)
        R = rpy_to_rot(rng.uniform(-1.0, 1.0, size=3))
        a = rov6.nu_dot(p, nu, tau, R)
        residual = (
            p.M @ a
            + coriolis_from_mass(p.M, nu) @ nu
            + damping_matrix(p, nu) @ nu
            + rov6.restoring_forces(p, R)
            - tau
        )
        np.testing.assert_allclose(residual, 0.0, atol=1e-9)


def _f6(nu, p, tau, R):
    return rov6.nu_dot(p, nu, tau, R)


def test_kinetic_energy_never_increases_without_force():
    rng = np.random.default_rng(RNG_SEED + 3)
    zero = np.zeros(6)
    for _ in range(5):
        p = _random_params(rng)
        np.testing.assert_allclose(rov6.restoring_forces(p, rpy_to_rot([0.3, -0.4, 1.0])), 0.0)
        nu = rng.normal(size=6)
        energies = [rov6.kinetic_energy(p, nu)]
        for _ in range(300):
            nu = rk4_step(_f6, nu, 0.01, p, zero, np.eye(3))
            energies.append(rov6.kinetic_energy(p, nu))
        energies = np.array(energies)
        assert np.all(np.diff(energies) <= 1e-13 * energies[:-1])


def _pose_and_velocity_dot(x, p, tau):
    eta, nu = x[:6], x[6:]
    return np.concatenate((rov6.eta_dot(eta, nu), rov6.nu_dot(p, nu, tau, rpy_to_rot(eta[3:]))))


def _potential_energy(p: Rov6Params, eta: np.ndarray) -> float:
    """-W down.(x + R r_g) + B down.(x + R r_b): weight and buoyancy as conservative forces."""
    x, R = eta[:3], rpy_to_rot(eta[3:])
    return float(-p.W * p.down_w @ (x + R @ p.r_g) + p.B * p.down_w @ (x + R @ p.r_b))


@pytest.mark.parametrize("frame", ["thesis", "ned"])
def test_total_energy_never_increases_with_restoring_forces(frame):
    """With gravity and buoyancy, kinetic + potential energy can only be dissipated."""
    p = Rov6Params.bluerov2_heavy(frame=frame)
    x = np.concatenate(([0.0, 0.0, 0.0, 0.4, -0.3, 0.2], [0.2, -0.1, 0.1, 0.5, -0.3, 0.4]))
    zero = np.zeros(6)

    def energy(x):
        return rov6.kinetic_energy(p, x[6:]) + _potential_energy(p, x[:6])

    energies = [energy(x)]
    for _ in range(500):
        x = rk4_step(_pose_and_velocity_dot, x, 0.01, p, zero)
        energies.append(energy(x))
    energies = np.array(energies)
    assert np.all(np.diff(energies) <= 1e-9)
    assert energies[-1] < energies[0] - 0.1


# --- restoring forces (3.6) ------------------------------------------------------------------


def test_restoring_forces_match_fossen_closed_form_in_ned():
    """Fossen (2011) Eq. (4.6), NED world and FRD body, for random attitudes and centres."""
    rng = np.random.default_rng(RNG_SEED + 4)
    base = Rov6Params.bluerov2_heavy(frame="ned")
    for _ in range(20):
        W, B = rng.uniform(50.0, 150.0, size=2)
        r_g, r_b = rng.normal(scale=0.1, size=(2, 3))
        p = dataclasses.replace(base, W=W, B=B, r_g=r_g, r_b=r_b)
        phi, theta, psi = rng.uniform(-1.2, 1.2, size=3)
        xg, yg, zg = r_g
        xb, yb, zb = r_b
        sph, cph, sth, cth = np.sin(phi), np.cos(phi), np.sin(theta), np.cos(theta)
        expected = np.array(
            [
                (W - B) * sth,
                -(W - B) * cth * sph,
                -(W - B) * cth * cph,
                -(yg * W - yb * B) * cth * cph + (zg * W - zb * B) * cth * sph,
                (zg * W - zb * B) * sth + (xg * W - xb * B) * cth * cph,
                -(xg * W - xb * B) * cth * sph - (yg * W - yb * B) * sth,
            ]
        )
        R_nb = rpy_to_rot([phi, theta, psi])  # Fossen's R_zyx(phi, theta, psi)
        np.testing.assert_allclose(rov6.restoring_forces(p, R_nb), expected, atol=1e-12)


@pytest.mark.parametrize(("axis", "rot"), [(3, rot_x), (4, rot_y)])
@pytest.mark.parametrize("angle", [0.2, -0.35])
def test_rolled_vehicle_gets_righting_moment(axis, rot, angle):
    """r_g below r_b and W = B: a tilt about x_v or y_v gets a moment back, B BG sin(angle)."""
    bg = 0.05
    p = Rov6Params.from_planar(Rov3Params(), r_g=(0.0, 0.0, -0.02), r_b=(0.0, 0.0, bg - 0.02))
    assert p.W == p.B
    g = rov6.restoring_forces(p, rot(angle))
    righting = -g  # the moment acting on the vehicle is -g (g sits on the left of 3.1)
    np.testing.assert_allclose(righting[:3], 0.0, atol=1e-9)
    assert np.sign(righting[axis]) == -np.sign(angle)
    assert righting[axis] == pytest.approx(-p.B * bg * np.sin(angle), rel=1e-12)
    # and the vehicle accelerates back towards level
    a = rov6.nu_dot(p, np.zeros(6), np.zeros(6), rot(angle))
    assert np.sign(a[axis]) == -np.sign(angle)


def test_bluerov_in_thesis_frame_is_bottom_heavy_and_rights_itself():
    p = Rov6Params.bluerov2_heavy()
    np.testing.assert_allclose(p.r_b - p.r_g, [0.0, 0.0, 0.01])  # buoyancy above, z_v up
    for rot, axis in ((rot_x, 3), (rot_y, 4)):
        assert rov6.restoring_forces(p, rot(0.3))[axis] > 0.0
    # the vehicle is about 1 N heavy: it sinks (accelerates down the world z) when level
    assert rov6.nu_dot(p, np.zeros(6), np.zeros(6), np.eye(3))[2] < 0.0


# --- published parameters ---------------------------------------------------------------------


def test_bluerov2_heavy_published_values_ned():
    """von Benzon et al. (2022), Table A1: values in the paper's own frame."""
    p = Rov6Params.bluerov2_heavy(frame="ned")
    added = np.array([6.36, 7.12, 18.68, 0.189, 0.135, 0.222])
    rigid = np.array([13.5, 13.5, 13.5, 0.26, 0.23, 0.37])
    np.testing.assert_allclose(p.M, np.diag(rigid + added))
    np.testing.assert_allclose(np.diag(p.D_lin), [13.7, 0.0, 33.0, 0.0, 0.8, 0.0])
    np.testing.assert_allclose(p.d_quad, [141.0, 217.0, 190.0, 1.19, 0.47, 1.5])
    assert p.W == pytest.approx(13.5 * 9.82)
    assert p.B == pytest.approx(1000.0 * 9.82 * 0.0134)
    np.testing.assert_allclose(p.r_b, [0.0, 0.0, -0.01])
    np.testing.assert_allclose(p.down_w, [0.0, 0.0, 1.0])


def test_bluerov2_heavy_thesis_frame_is_the_same_vehicle():
    """Front along +y_v: rotating velocities FRD -> v keeps energy, damping power and C."""
    ned = Rov6Params.bluerov2_heavy(frame="ned")
    thesis = Rov6Params.bluerov2_heavy()
    P = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    assert np.linalg.det(P) == pytest.approx(1.0)
    T = np.block([[P, np.zeros((3, 3))], [np.zeros((3, 3)), P]])
    assert thesis.M[1, 1] == pytest.approx(13.5 + 6.36)  # surge mass on the front axis y_v
    rng = np.random.default_rng(RNG_SEED + 5)
    for _ in range(10):
        nu_f = rng.normal(size=6)
        nu_v = T @ nu_f
        assert rov6.kinetic_energy(thesis, nu_v) == pytest.approx(rov6.kinetic_energy(ned, nu_f))
        np.testing.assert_allclose(
            damping_matrix(thesis, nu_v) @ nu_v, T @ damping_matrix(ned, nu_f) @ nu_f
        )
        np.testing.assert_allclose(
            coriolis_from_mass(thesis.M, nu_v) @ nu_v,
            T @ coriolis_from_mass(ned.M, nu_f) @ nu_f,
            atol=1e-12,
        )


# --- planar embedding --------------------------------------------------------------------------


def test_from_planar_restricted_to_the_plane_matches_rov3():
    p3 = Rov3Params()
    p6 = Rov6Params.from_planar(p3)
    eta3 = np.array([0.2, -0.1, 0.3])  # (x, y, phi) of (D.1)
    nu3 = np.array([0.1, 0.3, -0.05])
    x6 = np.concatenate((rov6.eta_from_planar(eta3), [nu3[0], nu3[1], 0.0, 0.0, 0.0, nu3[2]]))
    dt = 0.02
    for k in range(1500):
        t = k * dt
        tau3 = np.array([40.0 * np.sin(0.5 * t), 60.0 * np.cos(0.3 * t), 10.0 * np.sin(t)])
        tau6 = np.array([tau3[0], tau3[1], 0.0, 0.0, 0.0, tau3[2]])

        def f3(x, tau=tau3):
            R = _D1(x[2])
            return np.concatenate((R @ x[3:], rov3.nu_dot(p3, x[3:], tau)))

        x3 = rk4_step(f3, np.concatenate((eta3, nu3)), dt)
        eta3, nu3 = x3[:3], x3[3:]
        x6 = rk4_step(_pose_and_velocity_dot, x6, dt, p6, tau6)
    np.testing.assert_allclose(x6[6:][[0, 1, 5]], nu3, atol=1e-10)
    np.testing.assert_array_equal(x6[6:][[2, 3, 4]], 0.0)
    np.testing.assert_array_equal(x6[2:5], 0.0)
    np.testing.assert_allclose(rov6.planar_from_eta(x6[:6]), eta3, atol=1e-10)
    assert np.linalg.norm(nu3) > 0.1  # the trajectory did move


def test_from_planar_parameters():
    p3 = Rov3Params(m=(1.0, 2.0, 3.0), d_lin=(4.0, 5.0, 6.0), d_quad=(7.0, 8.0, 9.0))
    p6 = Rov6Params.from_planar(
        p3, heave=(10.0, 11.0, 12.0), roll=(13.0, 14.0, 15.0), pitch=(16.0, 17.0, 18.0)
    )
    np.testing.assert_array_equal(np.diag(p6.M), [1, 2, 10, 13, 16, 3])
    np.testing.assert_array_equal(np.diag(p6.D_lin), [4, 5, 11, 14, 17, 6])
    np.testing.assert_array_equal(p6.d_quad, [7, 8, 12, 15, 18, 9])
    assert p6.W == p6.B == pytest.approx(185.0 * 9.81)


# --- steady velocity -------------------------------------------------------------------------


def test_steady_velocity_solves_damping_equation_against_root():
    p = Rov6Params.bluerov2_heavy()
    rng = np.random.default_rng(RNG_SEED + 6)
    for _ in range(10):
        tau = rng.normal(scale=10.0, size=6)
        nu = rov6.steady_velocity(p, tau)
        np.testing.assert_allclose(damping_matrix(p, nu) @ nu, tau, rtol=1e-10, atol=1e-10)
        sol = root(
            lambda x, t=tau: damping_matrix(p, x) @ x - t, x0=np.sign(tau) * 0.1, tol=1e-13
        )
        assert sol.success
        np.testing.assert_allclose(nu, sol.x, rtol=1e-7, atol=1e-9)
    # an axis with quadratic damping only: |x| x d = t
    np.testing.assert_allclose(
        rov6.steady_velocity(p, [5.0, 0, 0, 0, 0, 0])[0], np.sqrt(5.0 / 217.0), rtol=1e-12
    )


def test_steady_velocity_without_any_damping_is_infinite():
    p = dataclasses.replace(Rov6Params.bluerov2_heavy(), D_lin=np.zeros((6, 6)), d_quad=np.zeros(6))
    out = rov6.steady_velocity(p, [1.0, -1.0, 0.0, 0.0, 0.0, 0.0])
    assert out[0] == np.inf and out[1] == -np.inf
    np.testing.assert_array_equal(out[2:], 0.0)


@pytest.mark.parametrize("axis", [1, 2, 5])
def test_long_integration_reaches_steady_velocity(axis):
    """Surge (y_v), heave and yaw of the neutral BlueROV2: C nu = 0 and g = 0 on these axes."""
    p = dataclasses.replace(Rov6Params.bluerov2_heavy(), B=13.5 * 9.82)
    tau = np.zeros(6)
    tau[axis] = 8.0 if axis != 5 else 0.5
    nu = np.zeros(6)
    for _ in range(2000):
        nu = rk4_step(_f6, nu, 0.05, p, tau, np.eye(3))
    np.testing.assert_allclose(nu, rov6.steady_velocity(p, tau), atol=1e-8)


# --- kinematics -------------------------------------------------------------------------------


def test_eta_dot_matches_rotation_derivative():
    """d/dt R_wv = R_wv S(omega_v) and d/dt x = R_wv x_dot_v, by central differences."""
    rng = np.random.default_rng(RNG_SEED + 7)
    h = 1e-6
    for _ in range(20):
        eta = np.concatenate((rng.normal(size=3), rng.uniform(-1.2, 1.2, size=3)))
        nu = rng.normal(size=6)
        d = rov6.eta_dot(eta, nu)
        R = rpy_to_rot(eta[3:])
        dR = (rpy_to_rot(eta[3:] + h * d[3:]) - rpy_to_rot(eta[3:] - h * d[3:])) / (2 * h)
        np.testing.assert_allclose(dR, R @ skew(nu[3:]), atol=1e-7)
        np.testing.assert_allclose(d[:3], R @ nu[:3], atol=1e-12)


def test_kinematic_jacobian_singular_at_pitch_90_deg():
    with pytest.raises(ValueError, match="^rpy"):
        rov6.kinematic_jacobian([0, 0, 0, 0.1, np.pi / 2, 0.2])


def test_quaternion_pose_agrees_with_rpy_pose_and_exact_rotation():
    rng = np.random.default_rng(RNG_SEED + 8)
    nu = rng.normal(scale=0.5, size=6)
    eta = np.array([0.0, 0.0, 0.0, 0.1, -0.2, 0.3])
    eta_q = np.concatenate((eta[:3], rot_to_quat(rpy_to_rot(eta[3:]))))
    R0 = rpy_to_rot(eta[3:])
    dt, n = 0.01, 100
    for _ in range(n):
        eta = rk4_step(rov6.eta_dot, eta, dt, nu)
        eta_q = rk4_step(rov6.eta_dot_quat, eta_q, dt, nu)
    R_exact = R0 @ expm(skew(nu[3:]) * dt * n)  # constant body rate
    np.testing.assert_allclose(rpy_to_rot(eta[3:]), R_exact, atol=1e-8)
    np.testing.assert_allclose(quat_to_rot(eta_q[3:]), R_exact, atol=1e-8)
    np.testing.assert_allclose(eta_q[:3], eta[:3], atol=1e-8)


def test_planar_pose_conversion_is_d1():
    rng = np.random.default_rng(RNG_SEED + 9)
    for phi in rng.uniform(-np.pi, np.pi, size=10):
        eta6 = rov6.eta_from_planar([1.0, 2.0, phi])
        np.testing.assert_allclose(rpy_to_rot(eta6[3:]), _D1(phi), atol=1e-14)
        np.testing.assert_allclose(rov6.planar_from_eta(eta6), [1.0, 2.0, phi], atol=1e-14)


# --- validation --------------------------------------------------------------------------------


def _good_kwargs() -> dict:
    return {"M": np.eye(6), "D_lin": np.eye(6), "d_quad": np.ones(6), "W": 10.0, "B": 10.0}


@pytest.mark.parametrize(
    ("change", "field"),
    [
        ({"M": np.eye(5)}, "M"),
        ({"M": np.eye(6) + np.triu(np.ones((6, 6)), 1)}, "M: must be symmetric"),
        ({"M": -np.eye(6)}, "M: must be positive definite"),
        ({"M": np.full((6, 6), np.nan)}, "M"),
        ({"D_lin": -np.eye(6)}, "D_lin"),
        ({"D_lin": np.ones((6, 5))}, "D_lin"),
        ({"d_quad": -np.ones(6)}, r"d_quad\[0\]"),
        ({"d_quad": np.ones(3)}, "d_quad"),
        ({"W": -1.0}, "W"),
        ({"B": np.nan}, "B"),
        ({"r_g": (0.0, 0.0)}, "r_g"),
        ({"r_b": "up"}, "r_b"),
        ({"down_w": (0.0, 0.0, 0.0)}, "down_w"),
    ],
)
def test_params_validation(change, field):
    kwargs = _good_kwargs() | change
    with pytest.raises(ValueError, match=f"^{field}"):
        Rov6Params(**kwargs)


def test_down_w_is_normalised_and_params_read_only():
    p = Rov6Params(**(_good_kwargs() | {"down_w": (0.0, 0.0, -9.81)}))
    np.testing.assert_allclose(p.down_w, [0.0, 0.0, -1.0])
    with pytest.raises(ValueError):
        p.M[0, 0] = 2.0
    with pytest.raises(ValueError):
        p.M_inv[0, 0] = 2.0


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"heave": (1.0, 2.0)}, "heave"),
        ({"roll": (0.0, 1.0, 1.0)}, "M"),
        ({"pitch": (1.0, np.nan, 1.0)}, "pitch"),
        ({"weight": 0.0}, "weight"),
        ({"r_b": (0.0, 0.0)}, "r_b"),
    ],
)
def test_from_planar_validation(kwargs, field):
    with pytest.raises(ValueError, match=f"^{field}"):
        Rov6Params.from_planar(Rov3Params(), **kwargs)


def test_other_validation():
    with pytest.raises(ValueError, match="^frame"):
        Rov6Params.bluerov2_heavy(frame="enu")
    with pytest.raises(ValueError, match="^m"):
        rov6.rigid_body_mass_matrix(0.0, np.zeros(3), np.eye(3))
    with pytest.raises(ValueError, match="^I_o"):
        rov6.rigid_body_mass_matrix(1.0, np.zeros(3), np.eye(2))
    dense = dataclasses.replace(Rov6Params.bluerov2_heavy(), D_lin=np.ones((6, 6)))
    with pytest.raises(ValueError, match="^D_lin"):
        rov6.steady_velocity(dense, np.ones(6))


def test_rigid_body_mass_matrix_parallel_axis():
    """M_RB of a point mass offset by r_g: its kinetic energy is m |v + omega x r_g|^2 / 2."""
    rng = np.random.default_rng(RNG_SEED + 10)
    m, r_g = 3.0, np.array([0.1, -0.2, 0.3])
    I_o = -m * skew(r_g) @ skew(r_g)  # inertia of the point mass about the origin
    M = rov6.rigid_body_mass_matrix(m, r_g, I_o)
    np.testing.assert_allclose(M, M.T)
    for _ in range(5):
        v, w = rng.normal(size=(2, 3))
        nu = np.concatenate((v, w))
        vel = v + np.cross(w, r_g)
        assert 0.5 * nu @ M @ nu == pytest.approx(0.5 * m * vel @ vel)
