"""External pushes on the tool: a person pressing a wooden board against it (chapter 8).

The thesis gives no force profile for the push (8.1.1, 8.1.2); this module gives a smooth one:
a raised-cosine ramp up over ``rise_time``, a flat top, and a mirrored ramp down, zero outside.
Its value and its first derivative are continuous when ``rise_time > 0``.

The profile is written once, in the kernel :func:`uvms.kernels.contact.push_force` (over the
records of :class:`uvms.scenarios.schema.PushSpec`); the functions here are its wrappers.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from uvms import _validate
from uvms.kernels import contact as contact_kernels
from uvms.kernels import records
from uvms.scenarios.schema import PushSpec

__all__ = ["Push", "push_force"]


@dataclass(frozen=True, eq=False)
class Push:
    """One push, in the world frame w.

    t_start: start time (s). duration: > 0, total length of the push, ramps included (s).
    force_w: (3,) force on the tool on the flat top, in w (N). rise_time: length of each
    ramp, ``0 <= 2 rise_time <= duration`` (s); 0 gives a rectangular push on
    ``[t_start, t_start + duration)``.
    """

    t_start: float
    duration: float
    force_w: np.ndarray
    rise_time: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "t_start", _validate.finite_scalar("t_start", self.t_start))
        object.__setattr__(self, "duration", _validate.positive("duration", self.duration))
        object.__setattr__(self, "force_w", _validate.vector("force_w", self.force_w, 3))
        rise = _validate.non_negative("rise_time", self.rise_time)
        if 2.0 * rise > self.duration:
            raise ValueError(
                f"rise_time: 2 * rise_time must be <= duration ({self.duration!r}), got {rise!r}"
            )
        object.__setattr__(self, "rise_time", rise)
        # the kernel's record of this push, and of the same push with a unit force (profile)
        unit = PushSpec(self.t_start, self.duration, (1.0, 0.0, 0.0), rise)
        object.__setattr__(self, "_unit", records.array_of((unit,), unit))

    def profile(self, t: float) -> float:
        """Dimensionless envelope in [0, 1] at time ``t`` (s): 0 outside, 1 on the flat top."""
        return float(contact_kernels.push_force(self._unit, float(t))[0])

    def force(self, t: float) -> np.ndarray:
        """Force of this push on the tool at time ``t`` (s), (3,) in w (N)."""
        return self.profile(t) * self.force_w


def push_force(pushes: Iterable[Push], t: float) -> np.ndarray:
    """Sum of the forces of ``pushes`` at time ``t`` (s), (3,) in w (N); zeros if none."""
    t = _validate.finite_scalar("t", t)
    specs = tuple(PushSpec(p.t_start, p.duration, tuple(p.force_w), p.rise_time) for p in pushes)
    if not specs:
        return np.zeros(3)
    return np.array(contact_kernels.push_force(records.array_of(specs, specs[0]), t))
