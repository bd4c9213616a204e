"""The arrays of a serial chain for :mod:`uvms.kernels.chain`, read off a URDF arm's model.

:func:`chain_params` turns a :class:`uvms.arms.urdf.UrdfArm` (a Pinocchio model reduced to the
chain's joints) into a frozen :class:`ChainParams`: each joint's fixed placement after the
previous joint (the first one after the base link b), its axis and kind, and the fixed
transforms to the wrist link p and the tool tip e (Eq. 2.8-2.10). The kernels then compute
poses and geometric Jacobians in b (Eq. 2.15, 2.16) without Pinocchio.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, field, replace

import numpy as np
import pinocchio as pin

from uvms.arms.urdf import UrdfArm
from uvms.kernels.chain import PRISMATIC, REVOLUTE, chain_jacobian

__all__ = ["ChainParams", "chain_params", "chain_record_dtype"]

_SELF_CHECK_TOL = 1e-9  # m and rad: the arrays against Pinocchio at a few configurations
_SPHERICAL_TOL = 1e-9  # m/rad: |J12| of a spherical wrist (the wrist point on the last axes)


def _frozen(a: np.ndarray, dtype: type) -> np.ndarray:
    out = np.ascontiguousarray(a, dtype=dtype).copy()
    out.setflags(write=False)
    return out


@dataclass(frozen=True, eq=False)
class ChainParams:
    """A chain of ``n`` one-degree-of-freedom joints as arrays (see :mod:`uvms.kernels.chain`).

    placements: (n + 2, 4, 4) fixed transforms (translations in m): joint i's frame at q_i = 0
    in the frame of joint i - 1 after its motion (b for i = 0); then the wrist link p in the
    frame of joint ``wrist_joint``; then the tool tip e in the last joint's frame.
    axes: (n, 3) unit joint axes, each in its joint's frame. kinds: (n,) int64,
    :data:`~uvms.kernels.chain.REVOLUTE` (rad) or :data:`~uvms.kernels.chain.PRISMATIC` (m).
    wrist_joint: index of the joint carrying the wrist link (-1: fixed to b).
    q_min, q_max: (n,) joint limits (rad or m). has_wrist: a wrist link was named (else p is
    the tool tip). spherical_wrist: n == 6, the last three joints revolute, p moved by all
    three and on their axes (J12 = 0, Eq. 2.17): the decoupled law and
    :func:`~uvms.kernels.chain.chain_wrist_ik` apply. source: where the chain came from.
    Derived, for the kernels (see :mod:`uvms.kernels.chain`): ``links`` (n, 3, 3, 3) the
    Rodrigues terms of each link, ``offsets`` (n, 2, 3) its translation and axis in the
    previous frame, ``ends`` (2, 4, 4) = placements[n:]. Arrays are read-only.
    """

    placements: np.ndarray
    axes: np.ndarray
    kinds: np.ndarray
    wrist_joint: int
    q_min: np.ndarray
    q_max: np.ndarray
    has_wrist: bool = True
    spherical_wrist: bool = False
    source: str = ""
    links: np.ndarray = field(init=False, repr=False)
    offsets: np.ndarray = field(init=False, repr=False)
    ends: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        axes = np.asarray(self.axes, dtype=float)
        if axes.ndim != 2 or axes.shape[1] != 3 or axes.shape[0] < 1:
            raise ValueError(f"axes: expected an (n, 3) array, got shape {axes.shape}")
        n = axes.shape[0]
        if not np.allclose(np.linalg.norm(axes, axis=1), 1.0, atol=1e-12):
            raise ValueError("axes: each joint axis must be a unit vector")
        placements = np.asarray(self.placements, dtype=float)
        if placements.shape != (n + 2, 4, 4) or not np.all(np.isfinite(placements)):
            raise ValueError(
                f"placements: expected a finite ({n + 2}, 4, 4) array, got {placements.shape}"
            )
        kinds = np.asarray(self.kinds)
        if kinds.shape != (n,) or not np.all(np.isin(kinds, (REVOLUTE, PRISMATIC))):
            raise ValueError(f"kinds: expected ({n},) entries REVOLUTE or PRISMATIC")
        wj = self.wrist_joint
        if isinstance(wj, bool) or not isinstance(wj, int | np.integer) or not -1 <= wj < n:
            raise ValueError(f"wrist_joint: expected an integer in [-1, {n - 1}], got {wj!r}")
        for name in ("q_min", "q_max"):
            v = np.asarray(getattr(self, name), dtype=float)
            if v.shape != (n,) or not np.all(np.isfinite(v)):
                raise ValueError(f"{name}: expected a finite ({n},) vector")
        if not np.all(np.asarray(self.q_min) < np.asarray(self.q_max)):
            raise ValueError("q_min: each lower limit must be below its upper limit q_max")
        # the kernels' arrays (uvms.kernels.chain): Rodrigues terms and offsets of each link
        links = np.zeros((n, 3, 3, 3))
        offsets = np.zeros((n, 2, 3))
        for i in range(n):
            P_R, a = placements[i, :3, :3], axes[i]
            S = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
            links[i, 0] = P_R
            if kinds[i] == REVOLUTE:  # P_R Rot(a, q) = P_R (I + sin q S + (1 - cos q) S^2)
                links[i, 1] = P_R @ S
                links[i, 2] = P_R @ S @ S
            offsets[i] = (placements[i, :3, 3], P_R @ a)
        for name, value, dtype in (
            ("placements", placements, np.float64),
            ("axes", axes, np.float64),
            ("kinds", kinds, np.int64),
            ("q_min", self.q_min, np.float64),
            ("q_max", self.q_max, np.float64),
            ("links", links, np.float64),
            ("offsets", offsets, np.float64),
            ("ends", placements[n:], np.float64),
        ):
            object.__setattr__(self, name, _frozen(value, dtype))
        object.__setattr__(self, "wrist_joint", int(wj))

    @property
    def n(self) -> int:
        """Number of joints."""
        return int(self.axes.shape[0])

    def kernel_args(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, int]:
        """``(links, offsets, ends, kinds, wrist_joint)``, the chain arguments of every kernel
        of :mod:`uvms.kernels.chain`: ``chain_fk(q, *p.kernel_args())``."""
        return self.links, self.offsets, self.ends, self.kinds, self.wrist_joint

    def record(self) -> np.record:
        """The chain as one NumPy structured record of :func:`chain_record_dtype` (fields
        ``links``, ``offsets``, ``ends``, ``kinds``, ``wrist_joint``, ``q_min``, ``q_max``),
        usable in numba: ``chain_fk(q, r.links, r.offsets, r.ends, r.kinds, r.wrist_joint)``."""
        rec = np.rec.array(np.zeros(1, chain_record_dtype(self.n)))[0]
        for name in ("links", "offsets", "ends", "kinds", "q_min", "q_max"):
            getattr(rec, name)[...] = getattr(self, name)
        rec.wrist_joint = self.wrist_joint
        return rec


def chain_record_dtype(n: int) -> np.dtype:
    """The structured dtype of :meth:`ChainParams.record` for ``n`` joints."""
    return np.dtype(
        [
            ("links", np.float64, (n, 3, 3, 3)),
            ("offsets", np.float64, (n, 2, 3)),
            ("ends", np.float64, (2, 4, 4)),
            ("kinds", np.int64, (n,)),
            ("wrist_joint", np.int64),
            ("q_min", np.float64, (n,)),
            ("q_max", np.float64, (n,)),
        ]
    )


def _joint_motion(model: pin.Model, j: int, path: str) -> tuple[int, np.ndarray]:
    """(kind, unit axis in the joint's frame) of the 1-DOF joint ``j``, from its motion subspace.

    The spatial velocity of joint j's frame when only its own rate is 1 is S_j: a revolute
    joint gives (0, a), a prismatic one (a, 0); anything else (a helical joint) is refused.
    """
    data = model.createData()
    v = np.zeros(model.nv)
    v[model.joints[j].idx_v] = 1.0
    pin.forwardKinematics(model, data, pin.neutral(model), v)
    lin, ang = np.array(data.v[j].linear), np.array(data.v[j].angular)
    liMi = data.liMi[j]
    if not np.allclose(liMi.homogeneous, model.jointPlacements[j].homogeneous, atol=1e-12):
        raise ValueError(f"path: joint {model.names[j]!r} in {path} is not at rest at q = 0")
    if np.linalg.norm(lin) < 1e-12 and abs(np.linalg.norm(ang) - 1.0) < 1e-9:
        return REVOLUTE, ang / np.linalg.norm(ang)
    if np.linalg.norm(ang) < 1e-12 and abs(np.linalg.norm(lin) - 1.0) < 1e-9:
        return PRISMATIC, lin / np.linalg.norm(lin)
    raise ValueError(
        f"path: joint {model.names[j]!r} in {path} is neither revolute nor prismatic "
        f"({model.joints[j].shortname()})"
    )


def _self_check(params: ChainParams, arm: UrdfArm) -> None:
    """The arrays' poses and Jacobians against Pinocchio's at a few configurations."""
    rng = np.random.default_rng(0)
    n = params.n
    J_p, J_e = np.zeros((6, n)), np.zeros((6, n))
    for _ in range(3):
        q = rng.uniform(params.q_min, params.q_max)
        R_bp, x_p, R_be, x_e = chain_jacobian(q, *params.kernel_args(), J_p, J_e)
        T_be = arm.fk(q)
        ok = np.allclose(np.reshape(R_be, (3, 3)), T_be[:3, :3], atol=_SELF_CHECK_TOL)
        ok &= np.allclose(x_e, T_be[:3, 3], atol=_SELF_CHECK_TOL)
        ok &= np.allclose(J_e, arm.jacobian(q, "tool"), atol=_SELF_CHECK_TOL)
        if params.has_wrist:
            T_bp = arm.fk_wrist(q)
            ok &= np.allclose(np.reshape(R_bp, (3, 3)), T_bp[:3, :3], atol=_SELF_CHECK_TOL)
            ok &= np.allclose(x_p, T_bp[:3, 3], atol=_SELF_CHECK_TOL)
            ok &= np.allclose(J_p, arm.jacobian(q, "wrist"), atol=_SELF_CHECK_TOL)
        if not ok:
            raise ValueError(f"path: the chain of {arm.path} is not a plain serial chain")


def _is_spherical(params: ChainParams) -> bool:
    """n == 6, the last three joints revolute and carrying p, J12 = 0 at a few configurations."""
    n = params.n
    if n != 6 or params.wrist_joint != n - 1 or not params.has_wrist:
        return False
    if not np.all(params.kinds[3:] == REVOLUTE):
        return False
    rng = np.random.default_rng(1)
    J_p, J_e = np.zeros((6, n)), np.zeros((6, n))
    for _ in range(3):
        chain_jacobian(rng.uniform(params.q_min, params.q_max), *params.kernel_args(), J_p, J_e)
        if np.max(np.abs(J_p[:3, 3:])) > _SPHERICAL_TOL:
            return False
    return True


def chain_params(arm: UrdfArm) -> ChainParams:
    """The :class:`ChainParams` of a URDF arm built by :func:`uvms.arms.urdf.from_urdf`.

    The model's joints 1..n form the chain (each the child of the previous); the base link's
    frame is fixed in the world (locked joints only above it). Without a wrist link, p is the
    tool tip. The arrays are checked against Pinocchio at three configurations. Raises
    ``ValueError`` naming ``path`` when the model is not such a chain. A UrdfArm is immutable,
    so the result is kept per arm object (building and checking it takes about 4 ms, a fifth
    of a 25 s run).
    """
    if not isinstance(arm, UrdfArm):
        raise ValueError(f"arm: expected a UrdfArm, got {type(arm).__name__}")
    return _chain_params(arm)


@functools.lru_cache(maxsize=16)
def _chain_params(arm: UrdfArm) -> ChainParams:  # keyed by identity (UrdfArm has eq=False)
    model, path, n = arm.model, arm.path, arm.n
    if list(model.parents)[1:] != list(range(n)) or model.njoints != n + 1:
        raise ValueError(f"path: the joints of {path} do not form one serial chain")
    if model.frames[arm.base_frame].parentJoint != 0:
        raise ValueError(f"base_link: {arm.base_link!r} moves with a joint of the chain")
    data = _neutral_data(model)
    bMo = data.oMf[arm.base_frame].inverse()

    placements = np.zeros((n + 2, 4, 4))
    axes = np.zeros((n, 3))
    kinds = np.zeros(n, dtype=np.int64)
    for i in range(n):
        j = i + 1
        M = model.jointPlacements[j]
        placements[i] = (bMo * M).homogeneous if i == 0 else M.homogeneous
        kinds[i], axes[i] = _joint_motion(model, j, path)

    wrist_frame = arm.tip_frame if arm.wrist_frame is None else arm.wrist_frame
    wrist_joint = int(model.frames[wrist_frame].parentJoint) - 1
    M_w = model.frames[wrist_frame].placement
    placements[n] = (bMo * M_w).homogeneous if wrist_joint == -1 else M_w.homogeneous
    if model.frames[arm.tip_frame].parentJoint != n:
        raise ValueError(f"tip_link: {arm.tip_link!r} is not moved by the chain's last joint")
    placements[n + 1] = model.frames[arm.tip_frame].placement.homogeneous

    params = ChainParams(
        placements=placements,
        axes=axes,
        kinds=kinds,
        wrist_joint=wrist_joint,
        q_min=arm.q_min,
        q_max=arm.q_max,
        has_wrist=arm.wrist_frame is not None,
        source=path,
    )
    _self_check(params, arm)
    return replace(params, spherical_wrist=_is_spherical(params))


def _neutral_data(model: pin.Model) -> pin.Data:
    data = model.createData()
    pin.forwardKinematics(model, data, pin.neutral(model))
    pin.updateFramePlacements(model, data)
    return data
