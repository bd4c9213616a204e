"""The Zebra-Zero arm in closed form (thesis appendix D.2-D.3).

Six revolute joints: an anthropomorphic arm ``q_p = (q1, q2, q3)`` and a spherical wrist
``q_o = (q4, q5, q6)`` (Eq. 4.27). The chain is ``T_bp = T01 T12 T23 T36`` (Eq. D.3, D.4a) and
the tool tip sits on the wrist z axis, ``T_pe = [I, (0, 0, L3)]`` (Eq. D.8).

Structure read off (D.3), used for the joint axes of the geometric Jacobian:

- ``R01 = Rz(q1) Rx(pi/2)``; ``T12 = Rz(q2) Tx(L1)``; ``T23 = Rz(q3 + pi/2) Tx(L2)`` (the
  ``-s3, -c3`` entries of T23 are an angle offset of +pi/2 on joint 3).
- ``R36 = Q Rz(q4) Ry(q5) Rz(q6) Rz(pi)`` with the fixed cyclic permutation
  ``Q = [[0, 0, 1], [1, 0, 0], [0, 1, 0]]``: joint 4 turns about x3, joint 5 about
  ``R03 Q Rz(q4) y``, joint 6 about the wrist's z axis, all through the wrist centre.

The printed (D.4b) entries r11..r33 and (D.5) agree with the product of (D.3); the printed
(D.7) has a misprint in column 2 (rows 1, 2), corrected here (see :meth:`ZebraZero.jacobian`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from uvms import _validate
from uvms.arms.base import Point
from uvms.kernels import zebra
from uvms.kernels.records import floats
from uvms.spatial import make_transform, shift_jacobian

__all__ = ["ZebraZeroParams", "ZebraZero", "zebra_zero", "wrist_ik"]



def _deg(values: tuple[float, ...]) -> np.ndarray:
    return np.deg2rad(np.array(values, dtype=float))


@dataclass(frozen=True)
class ZebraZeroParams:
    """Link lengths and joint limits of the Zebra-Zero (appendix D.2, D.3, table D.1).

    L1: upper-arm length (m), 0.2794. L2: forearm length, shoulder-to-wrist side (m), 0.2286.
    L3: wrist-to-tool-tip length on the wrist z axis (m), 0.1763 (Eq. D.8).
    q_min, q_max: (6,) joint limits (rad), table D.1: q1 [-180, 180], q2 [-45, 135],
    q3 [-220, -90], q4 [0, 360], q5 [-100, 100], q6 [-180, 180] deg.
    """

    L1: float = 0.2794
    L2: float = 0.2286
    L3: float = 0.1763
    q_min: np.ndarray = field(default_factory=lambda: _deg((-180, -45, -220, 0, -100, -180)))
    q_max: np.ndarray = field(default_factory=lambda: _deg((180, 135, -90, 360, 100, 180)))

    def __post_init__(self) -> None:
        for name in ("L1", "L2", "L3"):
            object.__setattr__(self, name, _validate.positive(name, getattr(self, name)))
        q_min = _validate.vector("q_min", self.q_min, 6)
        q_max = _validate.vector("q_max", self.q_max, 6)
        q_min, q_max = _validate.limits("q_min", q_min, q_max, 6)
        object.__setattr__(self, "q_min", q_min)
        object.__setattr__(self, "q_max", q_max)


def _mat(R9: tuple) -> np.ndarray:
    return np.array(R9).reshape(3, 3)


def _transform(R9: tuple, x: tuple) -> np.ndarray:
    return make_transform(_mat(R9), np.array(x))


@dataclass(frozen=True)
class ZebraZero:
    """Closed-form kinematics of the Zebra-Zero (appendix D); implements :class:`uvms.arms.Arm`.

    params: link lengths and limits. ``n`` is 6. Frames: b base, p wrist (centre of the
    spherical wrist, frame 6 of Eq. D.3), e tool tip (Eq. D.8).
    """

    params: ZebraZeroParams = field(default_factory=ZebraZeroParams)
    n: int = field(default=6, init=False)

    def __post_init__(self) -> None:
        if not isinstance(self.params, ZebraZeroParams):
            raise ValueError(f"params: expected ZebraZeroParams, got {type(self.params).__name__}")

    @property
    def q_min(self) -> np.ndarray:
        """(6,) lower joint limits (rad), table D.1."""
        return self.params.q_min

    @property
    def q_max(self) -> np.ndarray:
        """(6,) upper joint limits (rad), table D.1."""
        return self.params.q_max

    def _q(self, q: np.ndarray) -> np.ndarray:
        return _validate.vector("q", q, 6)

    def within_limits(self, q: np.ndarray) -> bool:
        """True when ``q_min <= q <= q_max`` for every joint. q: (6,) rad."""
        q = self._q(q)
        return bool(np.all(q >= self.q_min) and np.all(q <= self.q_max))

    def fk_wrist(self, q: np.ndarray) -> np.ndarray:
        """Wrist pose ``T_bp = T01 T12 T23 T36`` (4, 4) in the base frame b (Eq. D.3-D.5).

        q: (6,) joint angles (rad). The translation is ``b_x_p`` of (D.5) (m). The law is the
        kernel :func:`uvms.kernels.zebra.fk_wrist`.
        """
        R_bp, x_bp = zebra.fk_wrist(self._q(q), self.params.L1, self.params.L2)
        return _transform(R_bp, x_bp)

    def fk(self, q: np.ndarray) -> np.ndarray:
        """Tool-tip pose ``T_be = T_bp T_pe`` (4, 4) in the base frame b (Eq. D.8, 2.10).

        q: (6,) joint angles (rad).
        """
        T_pe = make_transform(np.eye(3), (0.0, 0.0, self.params.L3))
        return self.fk_wrist(q) @ T_pe

    def link_frames(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Frames 1, 2, 3 of Eq. (D.3) in the base b: ``T01, T02 = T01 T12, T03 = T02 T23``.

        q: (6,) rad (only q1..q3 matter). Each (4, 4); translations in m. Frame 2's origin is
        the elbow, frame 3's the wrist centre (its x axis along the forearm). The law is the
        kernel :func:`uvms.kernels.zebra.link_frames`.
        """
        R01, R02, x02, R03, x03, _ = zebra.link_frames(self._q(q), self.params.L1, self.params.L2)
        return _transform(R01, (0.0, 0.0, 0.0)), _transform(R02, x02), _transform(R03, x03)

    def link_origins(self, q: np.ndarray) -> np.ndarray:
        """(4, 3) points in frame b (m): shoulder (base origin), elbow, wrist centre, tool tip.

        q: (6,) rad. The elbow is the origin of frame 2 (Eq. D.3, T01 T12).
        """
        _, T02, T03 = self.link_frames(q)
        T_be = self.fk(q)
        return np.array([np.zeros(3), T02[:3, 3], T03[:3, 3], T_be[:3, 3]])

    def position_jacobian(self, q: np.ndarray) -> np.ndarray:
        """Wrist-position Jacobian ``b_J_p`` (3, 3) = d(b_x_p)/d(q1, q2, q3), Eq. (D.6), (D.7).

        q: (6,) rad (only q1..q3 matter). Returns m/rad. Column 2 is the derivative of (D.5):
        ``(-c1 (L1 s2 + L2 c23), -s1 (L1 s2 + L2 c23), L1 c2 - L2 s23)``; the printed (D.7)
        has ``L1 c2 - L2 s23`` in rows 1 and 2 of that column, a misprint (docs/errata.md
        item 12). The law is the kernel :func:`uvms.kernels.zebra.jacobian_wrist`.
        """
        return self.jacobian(q, point="wrist")[:3, :3]

    def jacobian(self, q: np.ndarray, point: Point = "tool") -> np.ndarray:
        """Geometric Jacobian (6, 6) in the base frame b, rows [linear; angular] (Eq. 2.15-2.16).

        q: (6,) rad. ``point="wrist"``: ``b_J_p = [[J11, 0], [J21, J22]]`` (Eq. 2.17, 4.28), with
        J11 the corrected (D.7) and the angular rows the joint axes z0..z5 in b
        (:func:`uvms.kernels.zebra.jacobian_wrist`). ``"tool"``: the same moved to the tool tip
        by ``b_x_e - b_x_p = R_bp (0, 0, L3)`` (Eq. 2.18). Linear rows in m/rad, angular rows
        dimensionless (rad/s per rad/s).
        """
        if point not in ("tool", "wrist"):
            raise ValueError(f"point: must be 'tool' or 'wrist', got {point!r}")
        q = self._q(q)
        J11, J21, J22 = zebra.jacobian_wrist(q, self.params.L1, self.params.L2)
        J = np.zeros((6, 6))
        J[:3, :3] = _mat(J11)
        J[3:, :3] = _mat(J21)
        J[3:, 3:] = _mat(J22)
        if point == "wrist":
            return J
        R_bp = self.fk_wrist(q)[:3, :3]
        return shift_jacobian(J, np.eye(3), R_bp @ np.array([0.0, 0.0, self.params.L3]))

    def wrist_ik(
        self, R_bp: np.ndarray, q_p: np.ndarray, q_o_prev: np.ndarray | None = None
    ) -> np.ndarray:
        """Wrist joints q_o (3,) that give orientation ``R_bp`` at arm joints ``q_p``.

        See :func:`wrist_ik`; the limits are this arm's.
        """
        return wrist_ik(R_bp, q_p, q_o_prev, params=self.params)


def zebra_zero(params: ZebraZeroParams | None = None) -> ZebraZero:
    """The Zebra-Zero of the thesis (default parameters of appendix D), or one with ``params``."""
    return ZebraZero(ZebraZeroParams() if params is None else params)


def wrist_ik(
    R_bp: np.ndarray,
    q_p: np.ndarray,
    q_o_prev: np.ndarray | None = None,
    params: ZebraZeroParams | None = None,
) -> np.ndarray:
    """Spherical-wrist inverse kinematics: q_o = (q4, q5, q6) (rad) with ``R_bp(q) = R_bp``.

    The open-loop wrist position command of section 6.4.1. R_bp: (3, 3) desired rotation of the
    wrist frame p into the base b. q_p: (3,) arm joints q1..q3 (rad). q_o_prev: (3,) previous
    wrist joints (rad), default the midpoints of their limits. params: limits (default table D.1).

    Solves ``R36 = R03(q_p)^T R_bp`` (Eq. D.3) as ``Q^T R36 Rz(pi)^T = Rz(q4) Ry(q5) Rz(q6)``
    (Z-Y-Z Euler angles, two branches q5 >= 0 and q5 <= 0, each up to 2 pi shifts of q4, q6) and
    returns the solution within the joint limits closest (Euclidean, rad) to q_o_prev. At the
    wrist singularity q5 = 0 only q4 + q6 is defined; q4 is then kept at q_o_prev's (clipped).
    Raises ``ValueError`` naming ``R_bp`` when no solution lies within the limits.
    """
    params = ZebraZeroParams() if params is None else params
    R_bp = _validate.matrix("R_bp", R_bp, (3, 3))
    if not np.allclose(R_bp.T @ R_bp, np.eye(3), atol=1e-9) or np.linalg.det(R_bp) < 0.0:
        raise ValueError("R_bp: must be a rotation matrix (orthonormal, det +1)")
    q_p = _validate.vector("q_p", q_p, 3)
    lo, hi = params.q_min[3:], params.q_max[3:]
    prev = 0.5 * (lo + hi) if q_o_prev is None else _validate.vector("q_o_prev", q_o_prev, 3)
    ok, q4, q5, q6 = zebra.wrist_ik(
        floats(R_bp), *floats(q_p), *floats(prev), *floats(lo), *floats(hi),
    )  # fmt: skip
    if not ok:
        raise ValueError("R_bp: no wrist solution (q4, q5, q6) within the joint limits")
    return np.array([q4, q5, q6])
