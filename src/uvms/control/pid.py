"""The PID of the thesis, u = Kp [e + Kd e_dot + Ki int(e) dt] (Eq. 6.6), per axis.

Kd and Ki sit inside the bracket, so the integral rate of an axis is ``Kp Ki`` and its
derivative gain ``Kp Kd``; a zero gain switches that part off, and Kp = 0 switches the axis off
(6.4.4). The controller is discrete, stepped at its own fixed period: the integral is a
forward-Euler sum and the derivative a backward difference of e (zero on the first step after
a reset, so a step in the reference gives no derivative kick).

Anti-windup by conditional integration (clamping): when the output of an axis is at a limit and
the error would drive it further out, the integral of that axis is not advanced. The limits
are optional (+-inf by default).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from uvms import _validate

__all__ = ["PidGains", "Pid"]


def _gains(name: str, value: object, n: int) -> np.ndarray:
    return _validate.vector(name, value, n)


@dataclass(frozen=True, eq=False)
class PidGains:
    """Gains of (6.6) for n axes: kp, ki, kd (n,) each, and optional output limits.

    Units: u has the unit of kp times the unit of e; ki in 1/s, kd in s. u_max: (n,) limits,
    each > 0 or +inf (symmetric, |u_i| <= u_max[i]). Build with :meth:`of` from sequences.
    """

    kp: np.ndarray
    ki: np.ndarray
    kd: np.ndarray
    u_max: np.ndarray = field(default=None)  # type: ignore[assignment]

    def __post_init__(self) -> None:
        kp = _validate.vector("kp", self.kp, np.size(self.kp))
        n = kp.size
        object.__setattr__(self, "kp", kp)
        object.__setattr__(self, "ki", _gains("ki", self.ki, n))
        object.__setattr__(self, "kd", _gains("kd", self.kd, n))
        if self.u_max is None:
            u_max = np.full(n, np.inf)
        else:
            u_max = _number_array("u_max", self.u_max).reshape(-1).copy()
            if u_max.shape != (n,) or np.any(np.isnan(u_max)) or np.any(u_max <= 0):
                raise ValueError(f"u_max: expected {n} values > 0 (or inf), got {self.u_max!r}")
        u_max.setflags(write=False)
        object.__setattr__(self, "u_max", u_max)

    @property
    def n(self) -> int:
        """Number of axes."""
        return int(self.kp.size)

    @classmethod
    def of(cls, kp: object, ki: object = 0.0, kd: object = 0.0, u_max: object = None) -> PidGains:
        """Gains from scalars or sequences; scalars ki, kd, u_max are broadcast to kp's length."""
        kp_a = _validate.vector("kp", np.atleast_1d(_number_array("kp", kp)), np.size(kp))
        n = kp_a.size
        if n == 0:
            raise ValueError("kp: expected at least one axis")

        def b(name: str, v: object) -> np.ndarray:
            a = np.atleast_1d(_number_array(name, v))
            return np.full(n, a[0]) if a.size == 1 else a

        return cls(kp_a, b("ki", ki), b("kd", kd), None if u_max is None else b("u_max", u_max))


def _number_array(name: str, value: object) -> np.ndarray:
    if isinstance(value, str | bytes):
        raise ValueError(f"{name}: expected numbers, got the string {value!r}")
    try:
        return np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected numbers, got {value!r}") from None


class Pid:
    """Discrete PID of (6.6) with explicit state; ``step(e)`` once per period ``dt``.

    State: ``integral`` (n,), integral of e (unit of e times s); ``e_prev`` (n,) or None.
    ``saturated`` (n,) bool: the axes whose unclipped output exceeded the limit at the last
    step (with the integral then frozen, the output may sit just inside the limit).
    """

    def __init__(self, gains: PidGains, dt: float) -> None:
        self.gains = gains
        self.dt = _validate.positive("dt", dt)
        self.reset()

    def reset(self, integral: np.ndarray | None = None) -> None:
        """Zero the integral (or set it to ``integral``) and forget the previous error."""
        n = self.gains.n
        self.integral = (
            np.zeros(n) if integral is None else _validate.vector("integral", integral, n)
        )
        self.integral = np.array(self.integral)
        self.e_prev: np.ndarray | None = None
        self.saturated = np.zeros(n, dtype=bool)

    def step(self, e: np.ndarray) -> np.ndarray:
        """Output u (n,) for the error e (n,) of this period (Eq. 6.6)."""
        g = self.gains
        e = np.asarray(e, dtype=float)
        if e.shape != (g.n,):
            raise ValueError(f"e: expected shape ({g.n},), got {e.shape}")
        e_dot = np.zeros(g.n) if self.e_prev is None else (e - self.e_prev) / self.dt
        integral = self.integral + e * self.dt
        u_raw = g.kp * (e + g.kd * e_dot + g.ki * integral)
        u = np.clip(u_raw, -g.u_max, g.u_max)
        sat = u != u_raw
        # clamping: do not integrate on an axis whose output is clipped and whose error pushes
        # it further into the limit
        winding = sat & (np.sign(g.kp * e) == np.sign(u_raw))
        self.integral = np.where(winding, self.integral, integral)
        if np.any(winding):
            u = np.clip(g.kp * (e + g.kd * e_dot + g.ki * self.integral), -g.u_max, g.u_max)
        self.saturated = sat
        self.e_prev = e.copy()
        return u
