"""The compliant tool tip: a spring of stiffness K at the end of link L3 (appendix D.3).

Contact model of the thesis's simulation (section 5, figures of chapter 7): the rigid tool
point ``x_rigid_w`` (where the tip would be without the spring, Eq. D.8) penetrating a surface
by ``delta`` produces the force ``K delta`` along the surface's outward normal, so a force
appears across the tool axis when the tool is not normal to the surface (case 7.2); the
deformed tip, the reported tool position, lies on the surface. Friction is not modelled, as in
the thesis.

The model is written once, in the kernel :func:`uvms.kernels.contact.contact`; :func:`contact`
here is its wrapper for NumPy callers, for the surfaces the kernel has (:class:`Plane`,
:class:`Cylinder`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from uvms import _validate
from uvms.contact.surfaces import Cylinder, Plane, Surface
from uvms.kernels import contact as contact_kernels
from uvms.kernels.records import floats
from uvms.scenarios.schema import TIP_STIFFNESS

__all__ = ["CompliantTip", "Contact", "contact"]


@dataclass(frozen=True)
class CompliantTip:
    """Spring of the compliant tip (appendix D.3).

    stiffness: K > 0 (N/m); the default is the scenario's ``tip_stiffness``
    (:data:`uvms.scenarios.schema.TIP_STIFFNESS`, the thesis's 800 N/m).
    """

    stiffness: float = TIP_STIFFNESS

    def __post_init__(self) -> None:
        object.__setattr__(self, "stiffness", _validate.positive("stiffness", self.stiffness))


@dataclass(frozen=True, eq=False)
class Contact:
    """Result of :func:`contact`, all in the world frame w.

    delta: penetration depth of the rigid tool point, >= 0 (m).
    force_w: (3,) force the surface exerts on the tool, ``K delta n`` (N).
    x_tip_w: (3,) deformed tip: the surface point nearest the rigid point when in contact,
    else the rigid point itself (m).
    normal_w: (3,) unit outward normal of the surface at ``x_tip_w`` when in contact, zeros
    otherwise.
    in_contact: True when the rigid point is strictly inside the surface (delta > 0).
    """

    delta: float
    force_w: np.ndarray
    x_tip_w: np.ndarray
    normal_w: np.ndarray
    in_contact: bool


def contact(tip: CompliantTip, surface: Surface, x_rigid_w: np.ndarray) -> Contact:
    """Spring force and deformed tip for the rigid tool point ``x_rigid_w`` (appendix D.3).

    tip: the spring. surface: a :class:`~uvms.contact.surfaces.Plane` or
    :class:`~uvms.contact.surfaces.Cylinder` (world frame; ValueError for another surface).
    x_rigid_w: (3,) undeformed tool point, ``T_we`` of Eq. (2.14) with ``T_pe`` of Eq. (D.8),
    in w (m). The force ``K delta n`` is continuous in ``x_rigid_w`` (zero at delta = 0).
    Returns a :class:`Contact`: penetration (m), force on the tool (N), deformed tip (m) and
    normal, all in w.
    """
    x = _validate.vector("x_rigid_w", x_rigid_w, 3)
    z3 = (0.0, 0.0, 0.0)
    if isinstance(surface, Plane):
        geometry = (contact_kernels.PLANE, floats(surface.point), floats(surface.normal_w), 0.0, z3)
    elif isinstance(surface, Cylinder):
        geometry = (contact_kernels.CYLINDER, floats(surface.point), floats(surface.axis),
                    float(surface.radius), floats(surface.fallback_normal))  # fmt: skip
    else:
        raise ValueError(f"surface: expected a Plane or a Cylinder, got {type(surface).__name__}")
    delta, x_tip, force = contact_kernels.contact(*geometry, float(tip.stiffness), floats(x))
    x_tip, force = np.array(x_tip), np.array(force)
    in_contact = delta > 0.0
    n = force / (tip.stiffness * delta) if in_contact else np.zeros(3)  # K delta n / (K delta)
    for a in (n, x_tip, force):
        a.setflags(write=False)
    return Contact(delta=float(delta), force_w=force, x_tip_w=x_tip, normal_w=n,
                   in_contact=bool(in_contact))  # fmt: skip
