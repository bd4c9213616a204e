"""The kinematics of one tick, computed once and shared by the plant, both controllers, the log.

Frames (appendix D): w world, v vehicle, b arm base, p wrist (centre of the spherical wrist,
axes of the last link), e tool tip. The arm is the Zebra-Zero in closed form (e is p moved by
L3 along p's z, R_be = R_bp) or a serial chain from URDF (:mod:`uvms.kernels.chain`, any
fixed tool frame e on the last link): :func:`arm_pose` and :func:`arm_jacobians` pick one by
``p.d.arm_kind`` (:data:`ARM_CLOSED_FORM`, :data:`ARM_CHAIN`); :func:`kin_pose` and
:func:`kin_jacobians` are the closed form alone.

:class:`Kinematics` declares the record (:func:`init_kinematics`); every rotation a row-major
(9,) array, every point (3,) in m:

- pose (``arm_pose``, every plant step): ``R_wv`` (D.1 for a planar vehicle) and the
  vehicle origin ``x_v_w``;
  ``R_bp``, ``x_bp``, ``R_be``, ``x_be`` (in b); ``R_vp``, ``x_p_v`` (in v); ``R_wb``,
  ``x_b_w``, ``R_wp``, ``R_we``, ``x_p_w``, ``x_e_w`` (in w, the rigid tool point, shared by
  the plant, the arm controller and the log).
- Jacobians (``arm_jacobians``, once per controller tick, at the same q): all in b, of the
  decoupled structure of a spherical wrist (4.29)-(4.31): ``Jp_b`` (J11, wrist-centre velocity
  from the arm joints q1..q3), ``Jo_b`` (J21, angular velocity from q1..q3), ``Jw_b`` (J22,
  angular velocity from the wrist joints q4..q6), ``Je_b`` (= J11 - S(r) J21, tool-point
  velocity from q1..q3, r = x_be - x_bp), ``SJw_b`` (= S(r) J22); the singular values
  ``sigma_min``, ``sigma_max`` of Je_b, ``cond`` = max(cond(Je_b), cond(Jw_b)) (inf when
  singular; an arm of fewer than six joints, which controls the tool point only: cond(Je_b))
  and ``w`` = |det Jp_b| (6.3, m^3). A chain also fills ``J_p``, ``J_e`` (6, 6):
  the full geometric Jacobians of p and e in b, rows [linear; angular] (Eq. 2.15, 2.16).

Helpers ``vec3``, ``mat9``, ``mat33``, ``put3``, ``put9`` move tuples in and out of arrays.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from uvms.kernels import records
from uvms.kernels.chain import chain_fk, chain_jacobian, wrist_blocks
from uvms.kernels.jit import kernel
from uvms.kernels.linalg import add, cond3, det3, mm, mv, singular_extremes, skew, sub
from uvms.kernels.zebra import fk_wrist, jacobian_wrist

__all__ = [
    "Kinematics",
    "init_kinematics",
    "ARM_CLOSED_FORM",
    "ARM_CHAIN",
    "kin_pose",
    "kin_jacobians",
    "arm_pose",
    "arm_jacobians",
    "vec3",
    "mat9",
    "mat33",
    "put3",
    "put9",
]

_Z3 = (0.0,) * 3
_Z9 = (0.0,) * 9
_Z66 = ((0.0,) * 6,) * 6

ARM_CLOSED_FORM = 0  # p.d.arm_kind: the Zebra-Zero in closed form (appendix D)
ARM_CHAIN = 1  # p.d.arm_kind: a serial chain (uvms.kernels.chain, arrays in p.chain)


@dataclass(frozen=True)
class Kinematics:
    """Declaration of the kinematics record (fields in the module docstring)."""

    R_wv: tuple[float, ...] = _Z9
    x_v_w: tuple[float, float, float] = _Z3
    R_bp: tuple[float, ...] = _Z9
    x_bp: tuple[float, float, float] = _Z3
    R_be: tuple[float, ...] = _Z9
    x_be: tuple[float, float, float] = _Z3
    R_vp: tuple[float, ...] = _Z9
    x_p_v: tuple[float, float, float] = _Z3
    R_wb: tuple[float, ...] = _Z9
    x_b_w: tuple[float, float, float] = _Z3
    R_wp: tuple[float, ...] = _Z9
    R_we: tuple[float, ...] = _Z9
    x_p_w: tuple[float, float, float] = _Z3
    x_e_w: tuple[float, float, float] = _Z3
    Jp_b: tuple[float, ...] = _Z9
    Jo_b: tuple[float, ...] = _Z9
    Jw_b: tuple[float, ...] = _Z9
    Je_b: tuple[float, ...] = _Z9
    SJw_b: tuple[float, ...] = _Z9
    sigma_min: float = 0.0
    sigma_max: float = 0.0
    cond: float = 0.0
    w: float = 0.0
    J_p: tuple[tuple[float, ...], ...] = _Z66
    J_e: tuple[tuple[float, ...], ...] = _Z66


def init_kinematics():
    """A zero :class:`Kinematics` record."""
    return records.record(Kinematics())


@kernel
def vec3(a):
    """(a[0], a[1], a[2]) of a (3,) array."""
    return (a[0], a[1], a[2])


@kernel
def mat9(a):
    """The 9-tuple of a row-major (9,) array."""
    return (a[0], a[1], a[2], a[3], a[4], a[5], a[6], a[7], a[8])


@kernel
def mat33(a):
    """The row-major 9-tuple of a (3, 3) array."""
    return (
        a[0, 0], a[0, 1], a[0, 2], a[1, 0], a[1, 1], a[1, 2], a[2, 0], a[2, 1], a[2, 2],
    )  # fmt: skip


@kernel
def put3(a, v):
    """a[:3] = v."""
    a[0], a[1], a[2] = v[0], v[1], v[2]


@kernel
def put9(a, m):
    """a[:9] = m (row-major)."""
    for i in range(9):
        a[i] = m[i]


@kernel(inline=True)
def _put_pose(kin, x_w, R_wv, R_bp, x_bp, R_be, x_be, R_vb, x_b_v, tool_is_wrist):
    """Write the poses of ``kin`` from the arm's (in b) and the vehicle's pose: its origin
    x_w (3-tuple, m, w) and R_wv (9-tuple; (D.1) of the heading for a planar vehicle), (2.14).

    tool_is_wrist: R_be is R_bp (the Zebra-Zero), so R_we is R_wp (one product fewer)."""
    Rw = R_wv
    x_v = x_w
    R_wb = mm(Rw, R_vb)
    x_b_w = add(x_v, mv(Rw, x_b_v))
    put9(kin.R_wv, Rw)
    put3(kin.x_v_w, x_v)
    put9(kin.R_bp, R_bp)
    put3(kin.x_bp, x_bp)
    put9(kin.R_be, R_be)
    put3(kin.x_be, x_be)
    put9(kin.R_vp, mm(R_vb, R_bp))
    put3(kin.x_p_v, add(x_b_v, mv(R_vb, x_bp)))
    put9(kin.R_wb, R_wb)
    put3(kin.x_b_w, x_b_w)
    R_wp = mm(R_wb, R_bp)
    put9(kin.R_wp, R_wp)
    put9(kin.R_we, R_wp if tool_is_wrist else mm(R_wb, R_be))
    put3(kin.x_p_w, add(x_b_w, mv(R_wb, x_bp)))
    put3(kin.x_e_w, add(x_b_w, mv(R_wb, x_be)))


@kernel(inline=True)
def _zebra_pose(q, L1, L2, L3):
    """(R_bp, x_bp, R_be, x_be) of the Zebra-Zero in closed form (D.4)-(D.8), R_be = R_bp."""
    R_bp, x_bp = fk_wrist(q, L1, L2)  # (D.4)-(D.7)
    x_be = (R_bp[2] * L3 + x_bp[0], R_bp[5] * L3 + x_bp[1], R_bp[8] * L3 + x_bp[2])  # (D.8)
    return R_bp, x_bp, R_bp, x_be


@kernel(inline=True)
def kin_pose(kin, q, x_w, R_wv, L1, L2, L3, R_vb, x_b_v):
    """The poses of ``kin`` for the Zebra-Zero in closed form at q (6,) rad and the vehicle
    pose x_w (3-tuple, m), R_wv (9-tuple).

    L1, L2, L3: the Zebra-Zero's lengths (m); R_vb 9-tuple, x_b_v 3-tuple: the mounting (D.2).
    :func:`arm_pose` picks this or the serial chain from the run's parameters.
    """
    R_bp, x_bp, R_be, x_be = _zebra_pose(q, L1, L2, L3)
    _put_pose(kin, x_w, R_wv, R_bp, x_bp, R_be, x_be, R_vb, x_b_v, True)


@kernel(inline=True)
def arm_pose(kin, p, q, x_w, R_wv):
    """The poses of ``kin`` at q (n,) and the vehicle pose x_w (3-tuple, m), R_wv (9-tuple)
    for the arm of the parameter record p.

    ``p.d.arm_kind`` :data:`ARM_CLOSED_FORM`: the Zebra-Zero of ``p.geom`` (as
    :func:`kin_pose`); :data:`ARM_CHAIN`: the serial chain ``p.chain``
    (:func:`uvms.kernels.chain.chain_fk`, Eq. 2.10; its tool axes need not be the wrist's).
    The mounting is ``p.mount`` (D.2).
    """
    if p.d.arm_kind == ARM_CHAIN:
        _chain_pose(kin, p, q, x_w, R_wv)
    else:
        g = p.geom
        kin_pose(kin, q, x_w, R_wv, g.L1, g.L2, g.L3, mat33(p.mount.R_vb), vec3(p.mount.x_b_v))


@kernel
def _chain_pose(kin, p, q, x_w, R_wv):
    """:func:`arm_pose` for the chain ``p.chain`` (its own function: the closed form's
    kernel stays as lean as before)."""
    c = p.chain
    R_bp, x_bp, R_be, x_be = chain_fk(q, c.links, c.offsets, c.ends, c.kinds, c.wrist_joint)
    R_vb, x_b_v = mat33(p.mount.R_vb), vec3(p.mount.x_b_v)
    _put_pose(kin, x_w, R_wv, R_bp, x_bp, R_be, x_be, R_vb, x_b_v, False)


@kernel(inline=True)
def _put_jacobians(kin, J11, J21, J22):
    """Write the Jacobian blocks (in b), Je_b, SJw_b, the singular values, cond and w."""
    r_b = sub(vec3(kin.x_be), vec3(kin.x_bp))
    S_r = skew(r_b)
    SJ21 = mm(S_r, J21)
    A = (
        J11[0] - SJ21[0], J11[1] - SJ21[1], J11[2] - SJ21[2],
        J11[3] - SJ21[3], J11[4] - SJ21[4], J11[5] - SJ21[5],
        J11[6] - SJ21[6], J11[7] - SJ21[7], J11[8] - SJ21[8],
    )  # fmt: skip  # v_e = v_p + omega x r (2.18)
    s_lo, s_hi = singular_extremes(A)
    put9(kin.Jp_b, J11)
    put9(kin.Jo_b, J21)
    put9(kin.Jw_b, J22)
    put9(kin.Je_b, A)
    put9(kin.SJw_b, mm(S_r, J22))
    kin.sigma_min, kin.sigma_max = s_lo, s_hi
    kin.cond = max(s_hi / s_lo if s_lo > 0 else math.inf, cond3(J22))
    kin.w = abs(det3(J11))  # (6.3)


@kernel
def kin_jacobians(kin, q, L1, L2):
    """The Jacobians of ``kin`` at q for the Zebra-Zero in closed form (see the module);
    :func:`arm_jacobians` picks this or the serial chain from the run's parameters."""
    J11, J21, J22 = jacobian_wrist(q, L1, L2)
    _put_jacobians(kin, J11, J21, J22)


@kernel(inline=True)
def arm_jacobians(kin, p, q):
    """The Jacobians of ``kin`` at q (the q of the last :func:`arm_pose`) for p's arm.

    Closed form (:func:`kin_jacobians`), or for a chain the geometric Jacobians of p and e
    (:func:`uvms.kernels.chain.chain_jacobian`, Eq. 2.15, 2.16, kept in ``kin.J_p``,
    ``kin.J_e`` (6, n) in b) and the wrist blocks J11, J21, J22 of J_p (Eq. 2.17, 4.28).
    """
    if p.d.arm_kind == ARM_CHAIN:
        _chain_jacobians(kin, p, q)
    else:
        kin_jacobians(kin, q, p.geom.L1, p.geom.L2)


@kernel
def _chain_jacobians(kin, p, q):
    """:func:`arm_jacobians` for the chain ``p.chain``."""
    c = p.chain
    chain_jacobian(q, c.links, c.offsets, c.ends, c.kinds, c.wrist_joint, kin.J_p, kin.J_e)
    J11, J21, J22 = wrist_blocks(kin.J_p)
    _put_jacobians(kin, J11, J21, J22)
    if q.shape[0] < 6:  # the tool point only (arm.py, POSITION_ONLY): Je_b alone is inverted
        s_lo, s_hi = kin.sigma_min, kin.sigma_max
        kin.cond = s_hi / s_lo if s_lo > 0 else math.inf
