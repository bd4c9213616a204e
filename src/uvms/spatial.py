"""Spatial math: skew matrices, rotations, RPY, unit quaternions, Jacobians, wrench transport.

Conventions (thesis chapter 2 and appendices A-C):

- ``R_ij`` rotates vectors written in frame ``j`` into frame ``i``: ``x_i = R_ij @ x_j``.
- ``T_ij`` is the 4x4 homogeneous transform with ``R_ij`` and the origin of ``j`` written in ``i``.
- RPY angles are ``rpy = (psi, theta, phi)``: roll about x, pitch about y, yaw about z, composed
  as ``R = Rz(phi) @ Ry(theta) @ Rx(psi)`` (Eq. B.1).
- Unit quaternions are scalar first, ``Q = (delta, eps_x, eps_y, eps_z)`` (Eq. C.1).
- Twists and wrenches stack ``[linear; angular]`` (Eq. 2.15): velocity ``[x_dot; omega]`` and
  wrench ``[f; m]``.

Every function is pure: it returns new arrays and never modifies its arguments. The
rotation and quaternion formulas are the kernels of :mod:`uvms.kernels.rotation` (the ground
floor every kernel uses); the functions here turn arrays into their tuples and back.
"""

from __future__ import annotations

import numpy as np

from uvms.kernels import orientation, reaction, rotation
from uvms.kernels.records import floats

__all__ = [
    "skew",
    "unskew",
    "rot_x",
    "rot_y",
    "rot_z",
    "rpy_to_rot",
    "rot_to_rpy",
    "rpy_rate_jacobian",
    "quat_to_rot",
    "rot_to_quat",
    "quat_multiply",
    "quat_inverse",
    "quat_rate_jacobian",
    "make_transform",
    "invert_transform",
    "wrench_transport_matrix",
    "transport_wrench",
    "shift_jacobian",
]


def skew(a: np.ndarray) -> np.ndarray:
    """Skew-symmetric matrix ``S(a)`` with ``S(a) @ b == cross(a, b)`` (Eq. A.2, A.3).

    a: (3,) any vector. Returns (3, 3).
    """
    a1, a2, a3 = np.asarray(a, dtype=float)
    return np.array([[0.0, -a3, a2], [a3, 0.0, -a1], [-a2, a1, 0.0]])


def unskew(S: np.ndarray) -> np.ndarray:
    """Inverse of :func:`skew`: the vector ``a`` of ``S(a)``, from the antisymmetric part of S.

    S: (3, 3). Returns (3,).
    """
    S = np.asarray(S, dtype=float)
    return 0.5 * np.array([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]])


def rot_x(angle: float) -> np.ndarray:
    """Elementary rotation about x by ``angle`` (rad). Returns (3, 3)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(angle: float) -> np.ndarray:
    """Elementary rotation about y by ``angle`` (rad). Returns (3, 3)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(angle: float) -> np.ndarray:
    """Elementary rotation about z by ``angle`` (rad). Returns (3, 3)."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def rpy_to_rot(rpy: np.ndarray) -> np.ndarray:
    """Rotation matrix of RPY angles ``(psi, theta, phi)`` (rad): Rz(phi) Ry(theta) Rx(psi).

    Eq. (B.1a)/(B.1b), the kernel :func:`uvms.kernels.rotation.rpy_to_rot`. Returns (3, 3).
    """
    return np.array(rotation.rpy_to_rot(floats(rpy, 3))).reshape(3, 3)


def _mat9(R: np.ndarray) -> tuple[float, ...]:
    """A (3, 3) matrix as the row-major 9-tuple of the kernels (ValueError if not (3, 3))."""
    R = np.asarray(R, dtype=float)
    if R.shape != (3, 3):
        raise ValueError(f"R: expected a (3, 3) matrix, got shape {R.shape}")
    return floats(R)


def rot_to_rpy(R: np.ndarray, branch: int = 0) -> np.ndarray:
    """RPY angles ``(psi, theta, phi)`` (rad) of a rotation matrix (Eq. B.3, B.4).

    R: (3, 3) rotation. ``branch=0`` gives theta in [-pi/2, pi/2] (Eq. B.3); ``branch=1`` gives the
    other solution, theta in [pi/2, 3pi/2] wrapped to (-pi, pi] (Eq. B.4). Both rebuild R exactly
    through :func:`rpy_to_rot`. At the representation singularity cos(theta) = 0 only
    ``phi - psi`` (theta = pi/2) or ``phi + psi`` (theta = -pi/2) is defined; this function then
    sets psi = 0 and puts the whole rotation in phi, so the round trip still holds.
    Returns (3,). The law is the kernel :func:`uvms.kernels.rotation.rot_to_rpy`.
    """
    if branch not in (0, 1):
        raise ValueError(f"branch: must be 0 or 1, got {branch!r}")
    return np.array(rotation.rot_to_rpy(_mat9(R), branch))


def rpy_rate_jacobian(rpy: np.ndarray) -> np.ndarray:
    """Representation Jacobian ``J_R`` of RPY: ``rpy_dot = J_R(rpy) @ omega`` (Eq. 2.20).

    rpy: (3,) angles (psi, theta, phi) of ``R_ij`` (rad); omega: angular velocity of frame j
    relative to i, written in frame i (rad/s). Returns (3, 3). Singular at cos(theta) = 0, where
    it raises ``ValueError``. The law is the kernel
    :func:`uvms.kernels.orientation.rpy_rate_jacobian`.
    """
    psi, theta, phi = (float(v) for v in np.asarray(rpy, dtype=float))
    J_R, ok = orientation.rpy_rate_jacobian((psi, theta, phi))
    if not ok:
        raise ValueError("rpy: pitch theta is at +-pi/2, where the RPY rate Jacobian is singular")
    return np.array(J_R).reshape(3, 3)


def quat_to_rot(Q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a unit quaternion ``Q = (delta, eps_x, eps_y, eps_z)`` (Eq. C.3).

    Q: (4,), normalised first so that small drift does not skew the result (the kernel
    :func:`uvms.kernels.rotation.quat_to_rot`). Returns (3, 3).
    """
    q = floats(Q, 4)
    if not np.linalg.norm(q) > 0.0:
        raise ValueError("Q: quaternion must be non-zero")
    return np.array(rotation.quat_to_rot(q)).reshape(3, 3)


def rot_to_quat(R: np.ndarray) -> np.ndarray:
    """Unit quaternion ``(delta, eps)`` with delta >= 0 of a rotation matrix (Eq. C.5).

    R: (3, 3). Returns (4,). Eq. (C.5) as printed takes each |eps_k| from a diagonal combination
    and its sign from ``sign(r_kj - r_jk)``; that sign is zero at rotations by pi, where the
    printed formula loses the relative signs of eps (docs/errata.md item 1). The kernel
    :func:`uvms.kernels.rotation.rot_to_quat` computes the largest of the four squared
    components from the diagonal (as C.5 does) and the others from the off-diagonal sums and
    differences (Shepperd's method), which agrees with (C.5) wherever (C.5) is defined and
    stays exact at pi.
    """
    return np.array(rotation.rot_to_quat(_mat9(R)))


def quat_multiply(Q1: np.ndarray, Q2: np.ndarray) -> np.ndarray:
    """Quaternion product ``Q1 * Q2``, the quaternion of ``R1 @ R2`` (Eq. C.7).

    Q1, Q2: (4,) scalar first. Returns (4,). The kernel
    :func:`uvms.kernels.rotation.quat_multiply`.
    """
    return np.array(rotation.quat_multiply(floats(Q1, 4), floats(Q2, 4)))


def quat_inverse(Q: np.ndarray) -> np.ndarray:
    """Inverse of a unit quaternion, ``{delta, -eps}``, the quaternion of ``R^T`` (Eq. C.6)."""
    Q = np.asarray(Q, dtype=float)
    return np.concatenate((Q[:1], -Q[1:]))


def quat_rate_jacobian(Q: np.ndarray) -> np.ndarray:
    """Representation Jacobian ``J_R`` of the quaternion: ``Q_dot = J_R(Q) @ omega`` (Eq. 2.20).

    Q: (4,) quaternion of ``R_ij``; omega: angular velocity of j relative to i, written in
    frame i (rad/s). From ``Q_dot = 1/2 {0, omega} * Q``: ``delta_dot = -eps^T omega / 2`` and
    ``eps_dot = (delta I - S(eps)) omega / 2``. Returns (4, 3); never singular.
    """
    Q = np.asarray(Q, dtype=float)
    d, eps = Q[0], Q[1:]
    return 0.5 * np.vstack((-eps[None, :], d * np.eye(3) - skew(eps)))


def make_transform(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Homogeneous transform ``T_ij`` from ``R_ij`` (3, 3) and the origin of j in i, p (3,) m."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


def invert_transform(T: np.ndarray) -> np.ndarray:
    """Inverse of a homogeneous transform: ``T_ji`` from ``T_ij`` (4, 4)."""
    T = np.asarray(T, dtype=float)
    R_t = T[:3, :3].T
    return make_transform(R_t, -R_t @ T[:3, 3])


def wrench_transport_matrix(R_ia: np.ndarray, x_a_i: np.ndarray) -> np.ndarray:
    """6x6 map of a wrench at point a, in frame a, to the origin of frame i, in frame i (Eq. 4.51).

    R_ia: (3, 3) rotation of frame a into i; x_a_i: (3,) point a written in i (m).
    ``[f_i; m_i] = [[R_ia, 0], [S(x_a_i) R_ia, R_ia]] @ [f_a; m_a]``.
    """
    R_ia = np.asarray(R_ia, dtype=float)
    X = np.zeros((6, 6))
    X[:3, :3] = R_ia
    X[3:, 3:] = R_ia
    X[3:, :3] = skew(x_a_i) @ R_ia
    return X


def transport_wrench(wrench_a: np.ndarray, R_ia: np.ndarray, x_a_i: np.ndarray) -> np.ndarray:
    """Carry a wrench ``[f; m]`` (N, N m) taken about point a in frame a to the origin of i.

    Returns (6,) ``[R_ia f; x_a_i x (R_ia f) + R_ia m]``, written in frame i (Eq. 4.51): the
    kernel :func:`uvms.kernels.reaction.tau_e`, which the plant uses for tau_E.
    """
    w = np.asarray(wrench_a, dtype=float)
    if w.shape != (6,):
        raise ValueError(f"wrench_a: expected shape (6,), got {w.shape}")
    x = np.asarray(x_a_i, dtype=float)
    if x.shape != (3,):
        raise ValueError(f"x_a_i: expected shape (3,), got {x.shape}")
    f_i, m_i = reaction.tau_e(_mat9(R_ia), floats(x), floats(w))
    return np.array([*f_i, *m_i])


def shift_jacobian(J: np.ndarray, R_ij: np.ndarray, r_i: np.ndarray) -> np.ndarray:
    """Re-express a geometric Jacobian in frame i and move its point by ``r_i`` (Eq. 2.18).

    J: (6, n) rows [linear; angular], written in frame j, for a point a of a rigid body.
    R_ij: (3, 3). r_i: (3,) from point a to point b of the same body, written in frame i (m).
    Returns the (6, n) Jacobian of point b in frame i: ``v_b = R_ij v_a + (R_ij w) x r_i``, i.e.
    ``[[R_ij, -S(r_i) R_ij], [0, R_ij]] @ J`` as in (2.18) with ``r_i = x_b - x_a``.
    """
    J = np.asarray(J, dtype=float)
    R_ij = np.asarray(R_ij, dtype=float)
    J_v = R_ij @ J[:3]
    J_w = R_ij @ J[3:]
    return np.vstack((J_v - skew(r_i) @ J_w, J_w))
