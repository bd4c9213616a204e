"""External pushes on the tool: a person pressing a wooden board against it (chapter 8).

The thesis gives no force profile for the push (8.1.1, 8.1.2); this module gives a smooth one:
a raised-cosine ramp up over ``rise_s``, a flat top, and a mirrored ramp down, zero outside.
Its value and its first derivative are continuous when ``rise_s > 0``.

A push is the scenario's own :class:`uvms.scenarios.schema.PushSpec` (a ``[[pushes]]`` table,
declared once there: t_start_s, duration_s, force_n in w, rise_s). The profile is written
once, in the kernel :func:`uvms.kernels.contact.push_force` (over a record array of
PushSpec); the functions here are its wrappers.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable

import numpy as np

from uvms import _validate
from uvms.kernels import contact as contact_kernels
from uvms.kernels import records
from uvms.scenarios.schema import PushSpec

__all__ = ["push_profile", "push_force"]


def _specs(pushes: Iterable[PushSpec]) -> tuple[PushSpec, ...]:
    specs = tuple(pushes)
    for i, p in enumerate(specs):
        if not isinstance(p, PushSpec):
            raise TypeError(f"pushes[{i}]: expected a PushSpec, got {type(p).__name__}")
    return specs


def push_profile(push: PushSpec, t: float) -> float:
    """Dimensionless envelope in [0, 1] of ``push`` at time ``t`` (s): 0 outside, 1 on the
    flat top (the kernel's force of the same push with a unit force)."""
    t = _validate.finite_scalar("t", t)
    (push,) = _specs((push,))
    unit = dataclasses.replace(push, force_n=(1.0, 0.0, 0.0))
    return float(contact_kernels.push_force(records.array_of((unit,), unit), t)[0])


def push_force(pushes: Iterable[PushSpec], t: float) -> np.ndarray:
    """Sum of the forces of ``pushes`` (each a :class:`~uvms.scenarios.schema.PushSpec`) at
    time ``t`` (s), (3,) in w (N); zeros if none. A new array."""
    t = _validate.finite_scalar("t", t)
    specs = _specs(pushes)
    if not specs:
        return np.zeros(3)
    return np.array(contact_kernels.push_force(records.array_of(specs, PushSpec()), t))
