"""What the vehicle controller reads and returns (:class:`uvms.control.VehicleController`)."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from uvms.kernels.orientation import wrap_angle
from uvms.kernels.rotation import heading
from uvms.tasks import Reference

__all__ = ["VehicleInputs", "VehicleOutput", "heading_of"]


def heading_of(R_wv_: np.ndarray) -> float:
    """Heading phi (rad, wrapped) of D.1 of a vehicle orientation (3, 3)
    (:func:`uvms.kernels.rotation.heading`)."""
    return float(wrap_angle(heading(tuple(float(v) for v in np.ravel(R_wv_)))))


class VehicleInputs(NamedTuple):
    """eta: (3,) vehicle pose (m, m, rad). q: (n,) joints (rad). wrench_p: (6,) measured
    wrench on the tool, wrist frame (N, N m). ref: the tool reference now. t, nav_t: the
    tick's time and the navigation's timestamp (s); when both are given, navigation older
    than ``vehicle.nav_stale_periods`` periods holds, as a non-finite one does."""

    eta: np.ndarray
    q: np.ndarray
    wrench_p: np.ndarray
    ref: Reference
    t: float | None = None
    nav_t: float | None = None


class VehicleOutput(NamedTuple):
    """tau: (3,) control (X, Y, N: N, N, N m) in v (6.7) of the planar vehicle (the kernel's
    6-vector's planar part). eta_ref: (3,) reference (4.58).
    mu: filtered heading offset (rad). moving: Gamma of (6.5). f_v: (3,) measured force in v.
    nav_invalid: navigation was not finite or stale: tau is zero, integrators frozen
    (:attr:`uvms.faults.Fault.NAV_INVALID`). tau_limited: ``vehicle.tau_max`` cut tau."""

    tau: np.ndarray
    eta_ref: np.ndarray
    mu: float
    moving: bool
    f_v: np.ndarray
    nav_invalid: bool = False
    tau_limited: bool = False
