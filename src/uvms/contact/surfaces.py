"""Rigid surfaces the tool presses on: a plane (7.1) and a circular cylinder (7.2).

Each surface has an outside, the side the tool comes from, and an inside the rigid tool point
may penetrate in the contact model (thesis section 5 as its simulation shows, appendix D.3).
All points and directions are in the world frame w, in metres.

Every query takes one point ``x_w`` of shape (3,) or a stack of points of shape (N, 3); the
result has the matching leading shape (a float for one point, (N,) or (N, 3) for a stack).
The geometry is the kernel :func:`uvms.kernels.contact.surface_point`, which the contact model
of the simulator and the runtime uses too.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol, runtime_checkable

import numpy as np

from uvms import _validate
from uvms.kernels import contact as kernel
from uvms.kernels.records import floats

_NO_FALLBACK = (0.0, 0.0, 0.0)

__all__ = ["Surface", "Plane", "Cylinder"]


@runtime_checkable
class Surface(Protocol):
    """What the contact model needs of a surface (all in the world frame w, metres)."""

    def signed_distance(self, x_w: np.ndarray) -> float | np.ndarray:
        """Distance of ``x_w`` from the surface: > 0 outside, < 0 when penetrated (m)."""
        ...

    def closest_point(self, x_w: np.ndarray) -> np.ndarray:
        """Point of the surface nearest to ``x_w``, (3,) or (N, 3) in w (m)."""
        ...

    def normal(self, x_w: np.ndarray) -> np.ndarray:
        """Unit outward normal at the surface point nearest to ``x_w``, (3,) or (N, 3) in w."""
        ...


def _points(x_w: object) -> np.ndarray:
    """``x_w`` as a finite (3,) or (N, 3) float array (ValueError naming ``x_w`` otherwise)."""
    if np.ndim(x_w) == 2:
        return _validate.matrix("x_w", x_w, (np.shape(x_w)[0], 3))
    return _validate.vector("x_w", x_w, 3)


def _query(kind: int, point, normal, radius: float, fallback, x_w: object):
    """(d, closest, n) of :func:`uvms.kernels.contact.surface_point` at one point (3,) or at
    each of a stack (N, 3): shapes () / (N,), (3,) / (N, 3), (3,) / (N, 3)."""
    x = _points(x_w)
    args = (kind, floats(point), floats(normal), float(radius), floats(fallback))
    rows = [kernel.surface_point(*args, floats(xi)) for xi in x.reshape(-1, 3)]
    d = np.array([r[0] for r in rows])
    closest = np.array([r[1] for r in rows]).reshape(x.shape)
    n = np.array([r[2] for r in rows]).reshape(x.shape)
    return (float(d[0]) if x.ndim == 1 else d), closest, n


@dataclass(frozen=True, eq=False)
class Plane:
    """The plane through ``point`` with outward unit ``normal`` (world frame w).

    point: (3,) any point of the plane (m). normal: (3,) non-zero, stored normalised; it points
    out of the surface, toward the side the tool comes from. The plane x = 0.6755 of case 7.1.1,
    approached from smaller x, is ``Plane((0.6755, 0, 0), (-1, 0, 0))``.

    The normalised normal is stored as ``normal_w`` (the name ``normal`` is the method of
    :class:`Surface`), so the constructor is written by hand rather than generated.
    """

    point: np.ndarray
    normal_w: np.ndarray

    def __init__(self, point: object, normal: object) -> None:
        object.__setattr__(self, "point", _validate.vector("point", point, 3))
        object.__setattr__(self, "normal_w", _validate.unit_vector("normal", normal, 3))

    def signed_distance(self, x_w: object) -> float | np.ndarray:
        """``n . (x_w - point)`` (m): > 0 on the tool's side, < 0 when penetrated.

        x_w: (3,) or (N, 3) points in w (m). Returns a float, or (N,).
        """
        return self._query(x_w)[0]

    def closest_point(self, x_w: object) -> np.ndarray:
        """Orthogonal projection of ``x_w`` onto the plane, (3,) or (N, 3) in w (m)."""
        return self._query(x_w)[1]

    def normal(self, x_w: object) -> np.ndarray:
        """The plane's unit outward normal (the same everywhere), (3,) or (N, 3) in w."""
        return self._query(x_w)[2]

    def _query(self, x_w: object):
        return _query(kernel.PLANE, self.point, self.normal_w, 0.0, _NO_FALLBACK, x_w)


@dataclass(frozen=True, eq=False)
class Cylinder:
    """Infinite circular cylinder; the tool works outside it (case 7.2, world frame w).

    point: (3,) any point of the axis (m). axis: (3,) non-zero axis direction, stored
    normalised. radius: > 0 (m). The cylinder of case 7.2 is
    ``Cylinder((0.9855, 0.008, 0), (0, 0, 1), 0.3)``.

    On the axis itself the outward normal is undefined; there this class chooses, without
    raising, the fixed direction ``fallback_normal``: the unit vector of ``axis x e_k``, where
    e_k is the world basis vector least aligned with the axis (first such index on ties).
    "On the axis" means within ``1e-12 * radius`` of it.
    """

    point: np.ndarray
    axis: np.ndarray
    radius: float
    fallback_normal: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "point", _validate.vector("point", self.point, 3))
        a = _validate.unit_vector("axis", self.axis, 3)
        e_k = np.zeros(3)
        e_k[int(np.argmin(np.abs(a)))] = 1.0
        fallback = np.cross(a, e_k)
        fallback = fallback / np.linalg.norm(fallback)
        fallback.setflags(write=False)
        object.__setattr__(self, "axis", a)
        object.__setattr__(self, "radius", _validate.positive("radius", self.radius))
        object.__setattr__(self, "fallback_normal", fallback)

    def signed_distance(self, x_w: object) -> float | np.ndarray:
        """Radial distance from the axis minus the radius (m): > 0 outside, < 0 inside.

        x_w: (3,) or (N, 3) points in w (m). Returns a float, or (N,).
        """
        return self._query(x_w)[0]

    def closest_point(self, x_w: object) -> np.ndarray:
        """Radial projection of ``x_w`` onto the cylinder's surface, (3,) or (N, 3) in w (m)."""
        return self._query(x_w)[1]

    def normal(self, x_w: object) -> np.ndarray:
        """Unit outward (radial) normal at the surface point nearest ``x_w``, (3,) or (N, 3).

        On the axis this is ``fallback_normal`` (see the class docstring).
        """
        return self._query(x_w)[2]

    def _query(self, x_w: object):
        args = (self.point, self.axis, self.radius, self.fallback_normal)
        return _query(kernel.CYLINDER, *args, x_w)
