"""The measured wrench carried to the vehicle (4.51): tau_E in v.

Kernel ``tau_e(R_vp, x_p_v, w_p)``: the reading w_p = [f; m] (6-tuple, wrist frame p, about
the wrist centre) as the wrench on the vehicle in v: ``f_v = R_vp f``, ``m_v = x_p_v x f_v +
R_vp m`` (R_vp 9-tuple, x_p_v the wrist centre in v, m). Returns (f_v, m_v), two 3-tuples.
"""

from __future__ import annotations

from uvms.kernels.jit import kernel
from uvms.kernels.linalg import add, cross, mv

__all__ = ["tau_e"]


@kernel
def tau_e(R_vp, x_p_v, w_p):
    """(f_v, m_v) of (4.51)."""
    f_v = mv(R_vp, (w_p[0], w_p[1], w_p[2]))
    m_v = add(cross(x_p_v, f_v), mv(R_vp, (w_p[3], w_p[4], w_p[5])))
    return f_v, m_v
