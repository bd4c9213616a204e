"""The PID of the thesis (6.6), three axes: u = Kp [e + Kd e_dot + Ki int(e) dt].

Kd and Ki sit inside the bracket (6.6). The integral is a forward-Euler sum, the derivative a
backward difference of e (zero on the first step after a reset). Output limits u_max (3,),
each > 0 or +inf; anti-windup by conditional integration (clamping): on an axis whose
unclipped output is beyond its limit and whose error drives it further out (sign(Kp e) =
sign(u_raw)), the integral is not advanced and the output is recomputed with the held one.
With u_max = inf the arithmetic is exactly the unclipped law.

State: :class:`PidState` (record via :func:`init_pid_state`): ``integral`` (3,) (unit of e
times s), ``e_prev`` (3,), ``started`` (0 before the first step), ``saturated`` (3,) 0/1.

Kernel ``pid_step(st, kp, ki, kd, u_max, e, dt)``: kp, ki, kd, u_max (3,) arrays or tuples,
e a 3-tuple, dt the period (s, > 0). Returns u (3-tuple); updates st in place.
"""

from __future__ import annotations

from dataclasses import dataclass

from uvms.kernels import records
from uvms.kernels.jit import kernel

__all__ = ["PidState", "init_pid_state", "pid_step"]


@dataclass(frozen=True)
class PidState:
    """Declaration of a 3-axis PID's state record."""

    integral: tuple[float, float, float] = (0.0, 0.0, 0.0)
    e_prev: tuple[float, float, float] = (0.0, 0.0, 0.0)
    started: float = 0.0
    saturated: tuple[float, float, float] = (0.0, 0.0, 0.0)


def init_pid_state():
    """A reset PID state record (zero integral, no previous error)."""
    return records.record(PidState())


@kernel
def _sign(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


@kernel
def pid_step(st, kp, ki, kd, u_max, e, dt):
    """u of (6.6) for the error e (3-tuple) of this period; st updated in place."""
    first = st.started == 0.0
    u0 = u1 = u2 = 0.0
    for i in range(3):
        e_dot = 0.0 if first else (e[i] - st.e_prev[i]) / dt
        integral = st.integral[i] + e[i] * dt
        u_raw = kp[i] * (e[i] + kd[i] * e_dot + ki[i] * integral)  # (6.6)
        lim = u_max[i]
        u = min(max(u_raw, -lim), lim)
        sat = u != u_raw
        if sat and _sign(kp[i] * e[i]) == _sign(u_raw):  # clamping anti-windup
            integral = st.integral[i]
            u = min(max(kp[i] * (e[i] + kd[i] * e_dot + ki[i] * integral), -lim), lim)
        st.integral[i] = integral
        st.e_prev[i] = e[i]
        st.saturated[i] = 1.0 if sat else 0.0
        if i == 0:
            u0 = u
        elif i == 1:
            u1 = u
        else:
            u2 = u
    st.started = 1.0
    return (u0, u1, u2)
