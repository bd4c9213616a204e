"""The fixed frames of the vehicle-manipulator chain (thesis section 2.2 and appendix D).

Chain: world w -> vehicle v (planar pose ``eta = (x, y, phi)``, Eq. D.1) -> arm base b (fixed
mounting, Eq. D.2) -> wrist p -> tool tip e (Eq. 2.14: ``T_we = T_wv T_vb T_bp T_pe``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from uvms import _validate
from uvms.kernels import rotation
from uvms.spatial import make_transform, rpy_to_rot

__all__ = ["R_wv", "T_wv", "Mounting", "zenom_mounting", "mounting_of", "pose_in_world"]


def R_wv(phi: float) -> np.ndarray:
    """Rotation of the vehicle frame v into the world w for heading ``phi`` (rad) (Eq. D.1).

    ``[[sin phi, cos phi, 0], [-cos phi, sin phi, 0], [0, 0, 1]]``: at phi = 0 the vehicle's
    front, its +y axis, points along world +x. Returns (3, 3). The law is the kernel
    :func:`uvms.kernels.rotation.R_wv`.
    """
    return np.array(rotation.R_wv(float(phi))).reshape(3, 3)


def T_wv(eta: np.ndarray) -> np.ndarray:
    """Pose of the vehicle in the world, ``eta = (x, y, phi)`` in m, m, rad (Eq. D.1, 3.15).

    Returns (4, 4).
    """
    x, y, phi = np.asarray(eta, dtype=float)
    return make_transform(R_wv(phi), (x, y, 0.0))


def _zenom_R_vb() -> np.ndarray:
    return np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class Mounting:
    """Where the arm base b sits on the vehicle v (Eq. D.2).

    R_vb: (3, 3) rotation of b into v. x_b_v: (3,) origin of b written in v (m).
    Defaults are the ZENOM's: b turned +90 deg about v's z, at (-0.008, 0.15, 0) m.
    """

    R_vb: np.ndarray = field(default_factory=_zenom_R_vb)
    x_b_v: np.ndarray = field(default_factory=lambda: np.array([-0.008, 0.15, 0.0]))

    def __post_init__(self) -> None:
        R = _validate.matrix("R_vb", self.R_vb, (3, 3))
        if not np.allclose(R.T @ R, np.eye(3), atol=1e-9) or np.linalg.det(R) < 0.0:
            raise ValueError("R_vb: must be a rotation matrix (orthonormal, det +1)")
        object.__setattr__(self, "R_vb", R)
        object.__setattr__(self, "x_b_v", _validate.vector("x_b_v", self.x_b_v, 3))

    @property
    def T_vb(self) -> np.ndarray:
        """Homogeneous transform of b in v, (4, 4) (Eq. D.2)."""
        return make_transform(self.R_vb, self.x_b_v)


def zenom_mounting() -> Mounting:
    """The Zebra-Zero's mounting on the Nomad, Eq. (D.2)."""
    return Mounting()


def mounting_of(spec: object) -> Mounting:
    """The arm's mounting of a scenario (or its ``[arm]`` table): ``arm.mount_xyz_m`` and
    ``arm.mount_rpy_deg`` (R_vb = Rz Ry Rx of the angles, B.1), or the ZENOM's (D.2) when they
    are omitted."""
    arm = getattr(spec, "arm", spec)
    if getattr(arm, "mount_xyz_m", None) is None:
        return zenom_mounting()
    return Mounting(rpy_to_rot(np.radians(arm.mount_rpy_deg)), np.array(arm.mount_xyz_m))


def pose_in_world(T_bx: np.ndarray, eta: np.ndarray, mounting: Mounting) -> np.ndarray:
    """Pose of an arm frame x in the world, ``T_wx = T_wv(eta) T_vb T_bx`` (Eq. 2.14).

    T_bx: (4, 4) frame x in the arm base b: the tool ``Arm.fk(q)`` gives ``T_we``, the wrist
    ``Arm.fk_wrist(q)`` gives ``T_wp``. eta: (3,) vehicle pose (m, m, rad). Returns (4, 4).
    """
    return T_wv(eta) @ mounting.T_vb @ np.asarray(T_bx, dtype=float)
