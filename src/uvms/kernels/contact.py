"""Contact: the surfaces, the compliant tip (D.3), the pushes and the wrench at the wrist.

Surface kinds are the indices of ``SurfaceSpec.kind``: 0 none, 1 plane, 2 cylinder.

Kernels:

- ``contact(kind, point, normal, radius, fallback, K, x)``: the compliant tip of stiffness K
  (N/m) at the rigid tool point x (w, m) against the surface (point on it or on its axis,
  unit normal or axis, radius m, fallback normal for a point on the axis). Returns
  (delta m, x_tip w, f_w N): penetration, the deformed tip (the closest surface point when
  in contact, else x) and the force K delta n on the tool (D.3).
- ``cylinder_normal(point, axis, radius, fallback, x)``: (n, foot, rho) at x.
- ``surface_point(kind, point, normal, radius, fallback, x)``: (d, closest, n), the signed
  distance, closest point and outward normal of a plane or cylinder at x (the geometry
  :class:`uvms.contact.Plane` and :class:`~uvms.contact.Cylinder` expose).
- ``surface_normal(kind, point, normal, radius, fallback, x)``: (n, ok), the outward unit
  normal at the surface point closest to x (for the surface control frame, 5.2-5.5).
- ``push_force(pushes, t)``: sum of the pushes' forces at t (w, N): a raised-cosine rise and
  fall of ``rise_s`` inside [t_start_s, t_start_s + duration_s). pushes: record array of
  :class:`uvms.scenarios.schema.PushSpec`.
- ``wrench_wrist(R_wp, x_p_w, x_c_w, f_w)``: the force f_w (w) applied at x_c_w as the wrench
  [f; m] on the wrist frame p about the wrist centre x_p_w (6-tuple, N and N m, frame p).
"""

from __future__ import annotations

import math

from uvms.kernels.jit import kernel
from uvms.kernels.linalg import cross, dot, mtv, sub
from uvms.kernels.records import codes
from uvms.scenarios.schema import SurfaceSpec

__all__ = [
    "NONE",
    "PLANE",
    "CYLINDER",
    "cylinder_normal",
    "surface_normal",
    "contact",
    "push_force",
    "wrench_wrist",
]

NONE, PLANE, CYLINDER = codes(SurfaceSpec, "kind", "none", "plane", "cylinder")


@kernel
def cylinder_normal(point, axis, radius, fallback, x):
    """(n, foot, rho): the cylinder's outward unit normal at x's angle, the foot of x on the
    axis and x's distance to it; the fallback normal within 1e-12 radius of the axis."""
    a = axis
    dd = sub(x, point)
    h = dot(dd, a)
    foot = (point[0] + h * a[0], point[1] + h * a[1], point[2] + h * a[2])
    r = sub(x, foot)
    rho = math.sqrt(dot(r, r))
    if rho <= 1e-12 * radius:
        return fallback, foot, rho
    return (r[0] / rho, r[1] / rho, r[2] / rho), foot, rho


@kernel
def surface_normal(kind, point, normal, radius, fallback, x):
    """(n, ok): the surface's outward unit normal at its point closest to x (w); ok False
    (n zero) without a surface."""
    if kind == PLANE:
        return normal, True
    if kind == CYLINDER:
        n, _, _ = cylinder_normal(point, normal, radius, fallback, x)
        return n, True
    return (0.0, 0.0, 0.0), False


@kernel
def surface_point(kind, point, normal, radius, fallback, x):
    """(d, closest, n) of a plane (kind PLANE) or a cylinder (CYLINDER) at the point x (w, m):
    the signed distance (m, > 0 outside, < 0 penetrated), the surface point closest to x and
    the outward unit normal there. ``normal`` is the plane's normal or the cylinder's axis."""
    if kind == PLANE:
        n = normal
        d = dot(sub(x, point), n)  # signed distance, outward positive
        closest = (x[0] - d * n[0], x[1] - d * n[1], x[2] - d * n[2])
        return d, closest, n
    n, foot, rho = cylinder_normal(point, normal, radius, fallback, x)
    d = rho - radius
    closest = (foot[0] + radius * n[0], foot[1] + radius * n[1], foot[2] + radius * n[2])
    return d, closest, n


@kernel
def contact(kind, point, normal, radius, fallback, K, x):
    """(delta, x_tip, f_w) of the compliant tip at x (D.3)."""
    zero = (0.0, 0.0, 0.0)
    if kind == NONE:
        return 0.0, x, zero
    d, closest, n = surface_point(kind, point, normal, radius, fallback, x)
    if d < 0.0:
        delta = -d
        k = K * delta  # |f| = K delta (D.3)
        return delta, closest, (k * n[0], k * n[1], k * n[2])
    return 0.0, x, zero


@kernel
def push_force(pushes, t):
    """Sum of the pushes' forces at t (w, N)."""
    f0, f1, f2 = 0.0, 0.0, 0.0
    for i in range(pushes.shape[0]):
        ps = pushes[i]
        tau = t - ps.t_start_s
        dur, rise = ps.duration_s, ps.rise_s
        if tau < 0.0 or tau >= dur:
            p = 0.0
        elif rise == 0.0:
            p = 1.0
        else:
            edge = min(tau, dur - tau)
            p = 1.0 if edge >= rise else 0.5 * (1.0 - math.cos(math.pi * edge / rise))
        f = ps.force_n
        f0, f1, f2 = f0 + p * f[0], f1 + p * f[1], f2 + p * f[2]
    return (f0, f1, f2)


@kernel
def wrench_wrist(R_wp, x_p_w, x_c_w, f_w):
    """[f; m] in p about the wrist centre of the force f_w (w) applied at x_c_w."""
    f_p = mtv(R_wp, f_w)
    m_p = cross(mtv(R_wp, sub(x_c_w, x_p_w)), f_p)
    return (f_p[0], f_p[1], f_p[2], m_p[0], m_p[1], m_p[2])
