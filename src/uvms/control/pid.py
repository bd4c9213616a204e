"""The PID of the thesis, u = Kp [e + Kd e_dot + Ki int(e) dt] (Eq. 6.6), per axis, for
NumPy callers: gains checked here, the law in :func:`uvms.kernels.pid.pid_step`.

Kd and Ki sit inside the bracket, so the integral rate of an axis is ``Kp Ki`` and its
derivative gain ``Kp Kd``; a zero gain switches that part off, and Kp = 0 switches the axis off
(6.4.4). The controller is discrete, stepped at its own fixed period: the integral is a
forward-Euler sum and the derivative a backward difference of e (zero on the first step after
a reset, so a step in the reference gives no derivative kick). Anti-windup by conditional
integration (clamping), with optional output limits (+-inf by default): see the kernel.

State is explicit: :meth:`Pid.init_state` creates it, :meth:`Pid.step` takes it and returns
a new one with the output, ``state, u = pid.step(state, e)``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from uvms import _validate
from uvms.kernels import pid as _kernels
from uvms.kernels import records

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
    """Discrete PID of (6.6) for ``gains.n`` axes, stepped once per period ``dt`` (s).

    The kernel works on three axes at a time: the axes are taken in groups of three (the last
    group padded with switched-off axes, Kp = 0), each group a
    :class:`uvms.kernels.pid.PidState` record. The state is the record array of the groups
    (``(ceil(n / 3),)``): read it with :meth:`integral`, :meth:`saturated`.
    """

    def __init__(self, gains: PidGains, dt: float) -> None:
        self.gains = gains
        self.dt = _validate.positive("dt", dt)
        n = gains.n
        self.groups = -(-n // 3)
        pad = 3 * self.groups - n

        def padded(v: np.ndarray, fill: float) -> np.ndarray:
            out = np.concatenate((np.asarray(v, dtype=float), np.full(pad, fill)))
            out.setflags(write=False)
            return out

        self._kp, self._ki = padded(gains.kp, 0.0), padded(gains.ki, 0.0)
        self._kd, self._u_max = padded(gains.kd, 0.0), padded(gains.u_max, np.inf)
        self._dtype = records.dtype_of(_kernels.PidState())

    def init_state(self, integral: np.ndarray | None = None) -> np.recarray:
        """A reset state: zero integral (or ``integral`` (n,), unit of e times s), no
        previous error (the first step has no derivative)."""
        st = np.rec.array(np.zeros(self.groups, self._dtype))
        if integral is not None:
            v = _validate.vector("integral", integral, self.gains.n)
            for i, v_i in enumerate(v):  # a field of a record array is strided: no reshape
                st[i // 3].integral[i % 3] = v_i
        return st

    def step(self, state: np.recarray, e: np.ndarray) -> tuple[np.recarray, np.ndarray]:
        """``(new_state, u)``: the output u (n,) for the error e (n,) of this period (6.6).
        ``state`` is not changed."""
        g = self.gains
        e = np.asarray(e, dtype=float)
        if e.shape != (g.n,):
            raise ValueError(f"e: expected shape ({g.n},), got {e.shape}")
        new = state.copy()
        ep = np.zeros(3 * self.groups)
        ep[: g.n] = e
        u = np.empty(3 * self.groups)
        for i in range(self.groups):
            sl = slice(3 * i, 3 * i + 3)
            u[sl] = _kernels.pid_step(
                new[i], self._kp[sl], self._ki[sl], self._kd[sl], self._u_max[sl],
                (ep[3 * i], ep[3 * i + 1], ep[3 * i + 2]), self.dt,
            )  # fmt: skip
        return new, u[: g.n]

    def integral(self, state: np.recarray) -> np.ndarray:
        """The integral of e (n,) held in ``state`` (unit of e times s), a copy."""
        return state.integral.reshape(-1)[: self.gains.n].copy()

    def saturated(self, state: np.recarray) -> np.ndarray:
        """(n,) bool: the axes whose unclipped output exceeded the limit at the last step."""
        return state.saturated.reshape(-1)[: self.gains.n] != 0.0
