"""Full 6-DOF ROV model (thesis section 3.1, Eq. 3.1-3.8; Fossen 1994/2011).

    M nu_dot + C(nu) nu + D(nu) nu + g(R_wv) = tau + tau_E        (3.1), (3.8)

The law is the kernel :mod:`uvms.kernels.rov6` (:func:`nu_dot` and :func:`restoring_forces`
call it; with an ocean current it acts on the relative velocity). C(nu) and D(nu) are not
restated here: the law is the kernel's products C(nu) nu and D(nu) nu
(:func:`uvms.kernels.rov6.coriolis_times`, :func:`uvms.kernels.rov6.damping_times`); the
tests hold them against NumPy oracles of (3.4a) and (3.5) (``tests/oracles.py``).

Frames and vectors:

- ``nu = (x_dot_v; omega_v)`` (6,): linear (m/s) and angular (rad/s) velocity of the vehicle,
  written in the vehicle frame v (Eq. 3.2). ``tau`` (6,): force (N) and torque (N m) in frame v,
  taken about the origin of v; the caller adds the contact term ``tau_E`` of (3.8) into it.
- World frame w: the thesis's, with ``z_w`` up (the Nomad's plane is ``z_w = 0``). Gravity acts
  along ``down_w``, a parameter: ``(0, 0, -1)`` for this world frame, ``(0, 0, 1)`` for NED.
- The vehicle frame of the ZENOM (appendix D.1) has its front along ``+y_v`` and ``z_v`` up, so
  ``x_v`` points to starboard. Attitude is the rotation ``R_wv`` (v into w).
- Pose ``eta = (x, y, z, psi, theta, phi)`` (m, rad): origin of v in w and the RPY angles of
  ``R_wv = Rz(phi) Ry(theta) Rx(psi)`` (Eq. B.1), i.e. rotations about ``x_v``, ``y_v``, ``z_v``.
  The planar heading of (D.1) is ``R_wv = Rz(phi_D1 - pi/2)``, so ``phi = phi_D1 - pi/2`` (see
  :func:`eta_from_planar`). A quaternion-attitude pose is offered too (:func:`eta_dot_quat`).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field

import numpy as np

from uvms import _validate
from uvms.kernels import records
from uvms.kernels import rov6 as rov6_kernels
from uvms.kernels.records import floats
from uvms.scenarios.schema import RovSpec
from uvms.spatial import (
    quat_rate_jacobian,
    quat_to_rot,
    rpy_rate_jacobian,
    rpy_to_rot,
    skew,
)

__all__ = [
    "Rov6Params",
    "rigid_body_mass_matrix",
    "mass_matrix",
    "restoring_forces",
    "nu_dot",
    "steady_velocity",
    "kinetic_energy",
    "kinematic_jacobian",
    "eta_dot",
    "eta_dot_quat",
    "eta_from_planar",
    "planar_from_eta",
    "BLUEROV2_SOURCES",
]

#: The published BlueROV2 Heavy parameter sets :meth:`Rov6Params.bluerov2_heavy` offers.
BLUEROV2_SOURCES = ("von_benzon2022", "wu2018")

# Vehicle frame of the thesis (x starboard, y forward, z up) from the FRD body frame of the
# marine literature (x forward, y starboard, z down): v = _P_VF @ f, a proper rotation.
_P_VF = np.array([[0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
_P_VF.setflags(write=False)


def rigid_body_mass_matrix(m: float, r_g: np.ndarray, I_o: np.ndarray) -> np.ndarray:
    """Rigid-body inertia ``M_RB = [[m I, -m S(r_g)], [m S(r_g), I_o]]`` (Fossen 2011, Eq. 3.44).

    m: mass (kg). r_g: (3,) centre of gravity in frame v (m). I_o: (3, 3) inertia tensor about
    the origin of v, in frame v (kg m^2). Returns (6, 6), symmetric.
    """
    m = _validate.positive("m", m)
    r_g = _validate.vector("r_g", r_g, 3)
    I_o = _validate.matrix("I_o", I_o, (3, 3))
    M = np.zeros((6, 6))
    M[:3, :3] = m * np.eye(3)
    M[:3, 3:] = -m * skew(r_g)
    M[3:, :3] = m * skew(r_g)
    M[3:, 3:] = I_o
    return M


def _check_symmetric(name: str, A: np.ndarray) -> None:
    if not np.allclose(A, A.T, rtol=1e-9, atol=1e-12 * max(1.0, float(np.max(np.abs(A))))):
        raise ValueError(f"{name}: must be symmetric")


@dataclass(frozen=True, eq=False)
class Rov6Params:
    """Parameters of the 6-DOF model (3.1). Build the default vehicle with :meth:`bluerov2_heavy`.

    M: (6, 6) inertia ``M_RB + M_A`` (rigid body plus added mass), symmetric positive definite
        (Eq. 3.3), in frame v about its origin (kg, kg m, kg m^2).
    D_lin: (6, 6) linear damping; its symmetric part must be positive semidefinite (3.5b).
    d_quad: (6,) quadratic damping, ``D(nu) = D_lin + diag(d_quad |nu|)``, each >= 0.
    W: weight (N), >= 0. B: buoyancy (N), >= 0.
    r_g, r_b: (3,) centres of gravity and of buoyancy in frame v (m).
    down_w: (3,) direction of gravity in the world frame, normalised here; default
        ``(0, 0, -1)`` (the thesis's world, z up).
    Derived: M_inv (6, 6); M_diagonal, D_diagonal 1.0 when M (and so M_inv), D_lin are
    diagonal (the kernels then skip the zero terms of their products), else 0.0.
    """

    M: np.ndarray
    D_lin: np.ndarray
    d_quad: np.ndarray
    W: float
    B: float
    r_g: np.ndarray = (0.0, 0.0, 0.0)  # type: ignore[assignment]
    r_b: np.ndarray = (0.0, 0.0, 0.0)  # type: ignore[assignment]
    down_w: np.ndarray = (0.0, 0.0, -1.0)  # type: ignore[assignment]
    M_inv: np.ndarray = field(init=False, repr=False)
    M_diagonal: float = field(init=False, repr=False)
    D_diagonal: float = field(init=False, repr=False)

    def __post_init__(self) -> None:
        M = _validate.matrix("M", self.M, (6, 6))
        _check_symmetric("M", M)
        if np.min(np.linalg.eigvalsh(0.5 * (M + M.T))) <= 0.0:
            raise ValueError("M: must be positive definite")
        D_lin = _validate.matrix("D_lin", self.D_lin, (6, 6))
        D_sym = 0.5 * (D_lin + D_lin.T)
        scale = max(1.0, float(np.max(np.abs(D_lin))))
        if np.min(np.linalg.eigvalsh(D_sym)) < -1e-12 * scale:
            raise ValueError("D_lin: its symmetric part must be positive semidefinite")
        d_quad = _validate.vector("d_quad", self.d_quad, 6)
        for i in range(6):
            _validate.non_negative(f"d_quad[{i}]", d_quad[i])
        object.__setattr__(self, "M", M)
        object.__setattr__(self, "D_lin", D_lin)
        object.__setattr__(self, "d_quad", d_quad)
        object.__setattr__(self, "W", _validate.non_negative("W", self.W))
        object.__setattr__(self, "B", _validate.non_negative("B", self.B))
        object.__setattr__(self, "r_g", _validate.vector("r_g", self.r_g, 3))
        object.__setattr__(self, "r_b", _validate.vector("r_b", self.r_b, 3))
        object.__setattr__(self, "down_w", _validate.unit_vector("down_w", self.down_w, 3))
        M_inv = np.linalg.inv(M)
        M_inv.setflags(write=False)
        object.__setattr__(self, "M_inv", M_inv)
        # 1.0 when the matrix is diagonal (then M_inv is too): the kernels' products skip the
        # zeros (the same numbers: a zero term adds nothing), a planar model's common case
        object.__setattr__(
            self, "M_diagonal", float(np.count_nonzero(M - np.diag(np.diag(M))) == 0)
        )
        object.__setattr__(
            self, "D_diagonal", float(np.count_nonzero(D_lin - np.diag(np.diag(D_lin))) == 0)
        )

    @functools.cached_property
    def record(self) -> np.record:
        """These parameters as the record the kernels of :mod:`uvms.kernels.rov6` take."""
        return records.record(self)

    @classmethod
    def from_planar(
        cls,
        planar: RovSpec,
        *,
        heave: tuple[float, float, float] = (265.0, 100.0, 200.0),
        roll: tuple[float, float, float] = (80.0, 50.0, 100.0),
        pitch: tuple[float, float, float] = (80.0, 50.0, 100.0),
        weight: float = 185.0 * 9.81,
        r_g: np.ndarray = (0.0, 0.0, 0.0),  # type: ignore[assignment]
        r_b: np.ndarray = (0.0, 0.0, 0.05),  # type: ignore[assignment]
    ) -> Rov6Params:
        """Embed the 3-DOF model (3.11)-(3.14) in the 6-DOF one, neutrally buoyant (W = B).

        Axes x_v, y_v and the rotation about z_v take ``planar``'s ``m``,
        ``d_lin``, ``d_quad``; the other axes take ``(inertia, d_lin, d_quad)`` triples:
        heave along z_v (kg, N s/m, N s^2/m^2), roll about x_v and pitch about y_v (kg m^2,
        N m s/rad, N m s^2/rad^2). These defaults are assumptions (the thesis models the plane
        only): heave like sway, roll and pitch like yaw. ``weight`` (N) is the 185 kg vehicle of
        table 6.1 in air; ``r_b`` 5 cm above ``r_g`` (assumed) makes the attitude stable. Since
        M is diagonal and r_g, r_b lie on z_v, a planar motion stays planar and follows the
        3-DOF model exactly (Eq. 3.11 reduces to 3.12).

        Axis convention: like the thesis's (3.13), table 6.1's m1 goes on x_v, although the
        ZENOM's front is +y_v (D.1). :meth:`bluerov2_heavy` instead puts the published surge
        (forward) axis on +y_v; so "surge" means x_v here and y_v there.
        """
        heave = _validate.vector("heave", heave, 3)
        roll = _validate.vector("roll", roll, 3)
        pitch = _validate.vector("pitch", pitch, 3)
        m = np.array([planar.m[0], planar.m[1], heave[0], roll[0], pitch[0], planar.m[2]])
        d_l = np.array(
            [planar.d_lin[0], planar.d_lin[1], heave[1], roll[1], pitch[1], planar.d_lin[2]]
        )
        d_q = np.array(
            [planar.d_quad[0], planar.d_quad[1], heave[2], roll[2], pitch[2], planar.d_quad[2]]
        )
        weight = _validate.positive("weight", weight)
        return cls(
            M=np.diag(m), D_lin=np.diag(d_l), d_quad=d_q, W=weight, B=weight, r_g=r_g, r_b=r_b
        )

    @classmethod
    def bluerov2_heavy(cls, frame: str = "thesis", source: str = "von_benzon2022") -> Rov6Params:
        """The BlueROV2 Heavy, from one of two published parameter sets (``source``).

        ``"von_benzon2022"`` (default): M. von Benzon, F. F. Sorensen, E. Uth, J. Jouffroy,
        J. Liniger, S. Pedersen, "An Open-Source Benchmark Simulator: Control of a BlueROV2
        Underwater Robot", J. Mar. Sci. Eng. 10(12), 1898 (2022), doi:10.3390/jmse10121898,
        table of model parameters. Body frame FRD about the centre of gravity: m = 13.5 kg;
        displaced volume 0.0134 m^3, water 1000 kg/m^3, g = 9.82 m/s^2, so W = 132.57 N and
        B = 131.59 N (about 1 N heavy); I = diag(0.26, 0.23, 0.37) kg m^2; r_g = 0,
        r_b = (0, 0, -0.01) m (buoyancy 1 cm above gravity); added mass
        (X_u̇, Y_v̇, Z_ẇ, K_ṗ, M_q̇, N_ṙ) = (6.36, 7.12, 18.68, 0.189, 0.135, 0.222) (as positive
        magnitudes); linear damping (13.7, 0, 33.0, 0, 0.8, 0); quadratic damping
        (141, 217, 190, 1.19, 0.47, 1.5).

        ``"wu2018"``: C. J. Wu, "6-DoF Modelling and Control of a Remotely Operated Vehicle",
        Master's thesis, Flinders University (2018), as used for the BlueROV2 Heavy by
        OsloMet's Simulink model (github.com/OsloMet-OceanLab/BlueROV2). FRD about the centre
        of buoyancy: m = 11.5 kg, W = 112.8 N, B = 114.8 N (2 N light); r_b = 0,
        r_g = (0, 0, 0.02) m (gravity 2 cm below buoyancy); I = diag(0.16, 0.16, 0.16) kg m^2;
        added mass (5.5, 12.7, 14.57, 0.12, 0.12, 0.12); linear damping
        (4.03, 6.22, 5.18, 0.07, 0.07, 0.07); quadratic damping
        (18.18, 21.66, 36.99, 1.55, 1.55, 1.55).

        Neither document could be opened here: the numbers were cross-checked against public
        implementations that cite them (for Wu's, the OsloMet model named above).

        The two disagree most in the quadratic damping of translation: von Benzon's is 7.8x
        (surge), 10.0x (sway) and 5.1x (heave) Wu's, so at the same thrust the steady speed
        differs by sqrt of that, 2.2-3.2x; linear damping, mass and the righting moment
        (W times the 1 or 2 cm between the centres) differ too. No third set is blended in.

        frame: ``"thesis"`` (default) rotates the model into the ZENOM's vehicle frame (x_v
            starboard, y_v forward, z_v up; world z up, ``down_w = (0, 0, -1)``), so the
            vehicle's front is +y_v as in (D.1); ``"ned"`` keeps the papers' own frames (body
            x forward, y starboard, z down; world NED, ``down_w = (0, 0, 1)``).
        """
        if frame not in ("thesis", "ned"):
            raise ValueError(f"frame: must be 'thesis' or 'ned', got {frame!r}")
        if source == "von_benzon2022":
            m, g, rho, volume = 13.5, 9.82, 1000.0, 0.0134
            M_rb = rigid_body_mass_matrix(m, np.zeros(3), np.diag([0.26, 0.23, 0.37]))
            M_a = np.diag([6.36, 7.12, 18.68, 0.189, 0.135, 0.222])
            D_lin = np.diag([13.7, 0.0, 33.0, 0.0, 0.8, 0.0])
            d_quad = np.array([141.0, 217.0, 190.0, 1.19, 0.47, 1.5])
            r_g, r_b = np.zeros(3), np.array([0.0, 0.0, -0.01])
            W, B = m * g, rho * g * volume
        elif source == "wu2018":
            m, W, B = 11.5, 112.8, 114.8
            r_g, r_b = np.array([0.0, 0.0, 0.02]), np.zeros(3)
            M_rb = rigid_body_mass_matrix(m, r_g, np.diag([0.16, 0.16, 0.16]))
            M_a = np.diag([5.5, 12.7, 14.57, 0.12, 0.12, 0.12])
            D_lin = np.diag([4.03, 6.22, 5.18, 0.07, 0.07, 0.07])
            d_quad = np.array([18.18, 21.66, 36.99, 1.55, 1.55, 1.55])
        else:
            raise ValueError(f"source: must be one of {BLUEROV2_SOURCES}, got {source!r}")
        if frame == "ned":
            return cls(
                M=M_rb + M_a,
                D_lin=D_lin,
                d_quad=d_quad,
                W=W,
                B=B,
                r_g=r_g,
                r_b=r_b,
                down_w=(0, 0, 1),
            )
        T = np.zeros((6, 6))
        T[:3, :3] = _P_VF
        T[3:, 3:] = _P_VF
        return cls(
            M=T @ (M_rb + M_a) @ T.T,
            D_lin=T @ D_lin @ T.T,
            d_quad=np.diag(T @ np.diag(d_quad) @ T.T),
            W=W,
            B=B,
            r_g=_P_VF @ r_g,
            r_b=_P_VF @ r_b,
            down_w=(0.0, 0.0, -1.0),
        )


def mass_matrix(p: Rov6Params) -> np.ndarray:
    """Inertia ``M = M_RB + M_A`` (6, 6), symmetric positive definite (Eq. 3.3). A copy."""
    return np.array(p.M)


def restoring_forces(p: Rov6Params, R_wv: np.ndarray) -> np.ndarray:
    """Gravity and buoyancy term ``g`` of (3.1), (3.6), on the left-hand side as in Fossen.

    The weight ``W down_v`` acts at r_g and the buoyancy ``-B down_v`` at r_b, with
    ``down_v = R_wv^T down_w``; ``g = -[f_g + f_b; r_g x f_g + r_b x f_b]`` (Fossen 2011,
    Eq. 4.5-4.6, written with the rotation matrix instead of roll and pitch): the kernel
    :func:`uvms.kernels.rov6.restoring`. R_wv: (3, 3) attitude, rotation of v into w.
    Returns (6,) (N, N m) in frame v.
    """
    R = _validate.matrix("R_wv", R_wv, (3, 3))
    return np.array(rov6_kernels.restoring(p.record, floats(R, 9)))


def nu_dot(
    p: Rov6Params,
    nu: np.ndarray,
    tau: np.ndarray,
    R_wv: np.ndarray,
    v_c_w: np.ndarray = (0.0, 0.0, 0.0),  # type: ignore[assignment]
) -> np.ndarray:
    """Body acceleration of ``M nu_r_dot + C(nu_r) nu_r + D(nu_r) nu_r + g(R_wv) = tau``, (3.1).

    nu: (6,) body velocity in frame v (m/s, rad/s). tau: (6,) force and torque in frame v about
    its origin (N, N m), control plus the contact term tau_E. R_wv: (3, 3) attitude.
    v_c_w: (3,) ocean current in the world frame (m/s), irrotational, held; damping and
    Coriolis act on the relative velocity ``nu_r = nu - (R_wv^T v_c_w; 0)`` (see
    :mod:`uvms.kernels.rov6`); 0 gives (3.1) as printed. Returns (6,) nu_dot (m/s^2, rad/s^2):
    the kernel :func:`uvms.kernels.rov6.nu_dot6`.
    """
    nu = _validate.vector("nu", nu, 6)
    tau = _validate.vector("tau", tau, 6)
    R = _validate.matrix("R_wv", R_wv, (3, 3))
    v_c = _validate.vector("v_c_w", v_c_w, 3)
    return np.array(
        rov6_kernels.nu_dot6(p.record, floats(nu), floats(tau), floats(R, 9), floats(v_c))
    )


def steady_velocity(p: Rov6Params, tau: np.ndarray) -> np.ndarray:
    """Velocity that solves ``D(nu) nu = tau`` axis by axis (needs a diagonal ``D_lin``).

    Per axis ``d_i |x| x + dl_i x = t``: ``x = 2 t / (dl_i + sqrt(dl_i^2 + 4 d_i |t|))``. This is
    the steady state of (3.1) when ``C(nu) nu`` and ``g`` vanish there (one axis alone, neutral
    buoyancy with r_g = r_b or r_g, r_b on the axis of a pure heave or yaw). An axis with no
    damping at all and a non-zero force has no steady state: ``+-inf``.
    tau: (6,) constant force and torque in frame v (N, N m). Returns (6,) (m/s, rad/s).
    """
    if np.any(p.D_lin != np.diag(np.diag(p.D_lin))):
        raise ValueError("D_lin: steady_velocity needs a diagonal D_lin")
    tau = np.asarray(tau, dtype=float)
    d_l = np.diag(p.D_lin)
    denom = d_l + np.sqrt(d_l**2 + 4.0 * p.d_quad * np.abs(tau))
    out = np.zeros(6)
    ok = denom > 0.0
    out[ok] = 2.0 * tau[ok] / denom[ok]
    out[~ok & (tau != 0.0)] = np.sign(tau[~ok & (tau != 0.0)]) * np.inf
    return out


def kinetic_energy(p: Rov6Params, nu: np.ndarray) -> float:
    """Kinetic energy ``nu^T M nu / 2`` (J) of the body velocity nu (6,), frame v."""
    nu = np.asarray(nu, dtype=float)
    return 0.5 * float(nu @ p.M @ nu)


def kinematic_jacobian(eta: np.ndarray) -> np.ndarray:
    """``J(eta)`` with ``eta_dot = J(eta) nu`` (Fossen's J; thesis Eq. 2.20, 2.21).

    ``J = [[R_wv, 0], [0, J_R(rpy) R_wv]]``: positions integrate ``R_wv x_dot_v`` and the RPY
    angles integrate ``J_R(rpy) omega_w`` (2.20) with ``omega_w = R_wv omega_v``.
    eta: (6,) pose (m, rad), RPY ``(psi, theta, phi)``. Returns (6, 6). Raises ``ValueError`` at
    the representation singularity cos(theta) = 0 (use the quaternion pose there).
    """
    eta = np.asarray(eta, dtype=float)
    R = rpy_to_rot(eta[3:])
    J = np.zeros((6, 6))
    J[:3, :3] = R
    J[3:, 3:] = rpy_rate_jacobian(eta[3:]) @ R
    return J


def eta_dot(eta: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """Pose rate ``eta_dot = J(eta) nu`` (m/s, rad/s) of pose eta (6,) and body velocity nu (6,).

    See :func:`kinematic_jacobian`. Returns (6,).
    """
    return kinematic_jacobian(eta) @ np.asarray(nu, dtype=float)


def eta_dot_quat(eta_q: np.ndarray, nu: np.ndarray) -> np.ndarray:
    """Rate of a quaternion pose ``eta_q = (x, y, z, delta, eps_x, eps_y, eps_z)`` (7,).

    Position rate ``R_wv x_dot_v``; quaternion rate ``J_R(Q) R_wv omega_v`` (Eq. 2.20 with the
    quaternion Jacobian, i.e. ``Q_dot = Q * {0, omega_v} / 2``). Free of singularities; an
    integrator lets |Q| drift slowly, so renormalise Q after each step. nu: (6,) frame v.
    Returns (7,).
    """
    eta_q = np.asarray(eta_q, dtype=float)
    nu = np.asarray(nu, dtype=float)
    Q = eta_q[3:7]
    R = quat_to_rot(Q)
    return np.concatenate((R @ nu[:3], quat_rate_jacobian(Q) @ (R @ nu[3:])))


def eta_from_planar(eta_planar: np.ndarray) -> np.ndarray:
    """6-DOF pose of a planar pose ``(x, y, phi)`` (D.1), (3.15): ``(x, y, 0, 0, 0, phi - pi/2)``.

    (D.1) is ``R_wv = Rz(phi - pi/2)`` (the front +y_v points along +x_w at phi = 0).
    Returns (6,) (m, rad).
    """
    x, y, phi = np.asarray(eta_planar, dtype=float)
    return np.array([x, y, 0.0, 0.0, 0.0, phi - 0.5 * np.pi])


def planar_from_eta(eta: np.ndarray) -> np.ndarray:
    """Planar pose ``(x, y, phi)`` of (D.1) from a 6-DOF pose, ``phi = yaw + pi/2``.

    Meaningful when roll and pitch are zero. eta: (6,). Returns (3,) (m, m, rad).
    """
    eta = np.asarray(eta, dtype=float)
    return np.array([eta[0], eta[1], eta[5] + 0.5 * np.pi])
