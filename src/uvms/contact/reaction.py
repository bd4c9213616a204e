"""The contact wrench carried to the vehicle, tau_E of the ROV model (Eq. 4.51, 3.8).

The wrench the environment exerts on the tool reaches the vehicle through the arm (statically:
the arm's own dynamics are neglected, as in the thesis). Written in the vehicle frame v about
the vehicle's origin, it is the external wrench ``tau_E`` of Eq. (3.8); its direction drives the
force alignment of the heading (4.52)-(4.57).

The law is written once, in the kernel :func:`uvms.kernels.reaction.tau_e`;
:func:`wrench_on_vehicle` is its wrapper for NumPy callers.
"""

from __future__ import annotations

import numpy as np

from uvms.spatial import transport_wrench

__all__ = ["wrench_on_vehicle", "planar_wrench"]


def wrench_on_vehicle(
    R_ve: np.ndarray, x_e_v: np.ndarray, f_e: np.ndarray, m_e: np.ndarray
) -> np.ndarray:
    """``tau_E = [f_v; m_v]``, the wrench ``[f_e; m_e]`` carried to the vehicle (Eq. 4.51).

    R_ve: (3, 3) rotation of frame e into v. x_e_v: (3,) point e (about which ``m_e`` is
    taken, the origin of e) written in v (m). f_e: (3,) force in e (N). m_e: (3,) moment
    about e in e (N m). Returns (6,) ``[R_ve f_e; x_e_v x (R_ve f_e) + R_ve m_e]`` in v, about
    the origin of v (N, N m). Any frame can stand for e: for the sensor's reading pass
    ``R_vp`` and ``v_x_p`` (the wrist frame and centre).
    """
    w = np.concatenate((np.ravel(f_e), np.ravel(m_e))).astype(float)
    return transport_wrench(w, R_ve, x_e_v)  # the kernel uvms.kernels.reaction.tau_e


def planar_wrench(tau_E: np.ndarray) -> np.ndarray:
    """The part of a (6,) wrench in v that the reduced 3-DOF ROV feels: ``(f_x, f_y, m_z)``.

    The Nomad moves in x_v, y_v and yaw only (Eq. 3.10), so (3.8) with the reduced model of
    (3.12)-(3.14) takes components 0, 1 and 5 of ``tau_E``. Returns (3,) (N, N, N m).
    """
    tau_E = np.asarray(tau_E, dtype=float)
    if tau_E.shape != (6,):
        raise ValueError(f"tau_E: expected shape (6,), got {tau_E.shape}")
    return tau_E[[0, 1, 5]]
