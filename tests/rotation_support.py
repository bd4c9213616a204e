"""Rotations for the tests, from scipy (an independent reference): RPY by (B.1), random
rotations, and rotations at and next to the RPY representation's gimbal lock."""

from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation


def rot_rpy(rpy) -> np.ndarray:
    """R = Rz(phi) Ry(theta) Rx(psi) of rpy = (psi, theta, phi), by scipy."""
    psi, theta, phi = rpy
    return Rotation.from_euler("ZYX", [phi, theta, psi]).as_matrix()


def random_rotations(seed: int, n: int) -> np.ndarray:
    """(n, 3, 3) uniformly random rotations."""
    return Rotation.random(n, random_state=np.random.default_rng(seed)).as_matrix()


def gimbal_rotations(seed: int, n: int) -> list[np.ndarray]:
    """Rotations with pitch exactly +-90 deg and within 1e-11 rad of it."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        psi, phi = rng.uniform(-math.pi, math.pi, 2)
        sign = rng.choice([-1.0, 1.0])
        for off in (0.0, 1e-11):
            out.append(rot_rpy((psi, sign * (math.pi / 2 - off), phi)))
    return out
