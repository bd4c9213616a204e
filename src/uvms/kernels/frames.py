"""The control frame r of the hybrid law (5.6), (6.1): wrist, world, or fixed to the surface.

Rotations are row-major 9-tuples ``R_wr`` (frame r into the world w). The surface frame keeps
the last one it had while no surface normal is known; that last frame is explicit state of the
caller, passed in and returned (nothing is remembered here).
"""

from __future__ import annotations

import math

from uvms.kernels.jit import kernel
from uvms.kernels.records import codes
from uvms.scenarios.schema import ArmSpec

__all__ = [
    "FRAMES",
    "FRAME_WRIST",
    "FRAME_WORLD",
    "FRAME_SURFACE",
    "tangent_frame",
    "control_frame",
]

#: The names of ``ArmSpec.frame``; a kernel takes the index (an int) as ``frame``.
FRAMES = ("wrist", "world", "surface")
# arm.frame: "wrist" r = p (6.1); "world" r = w; "surface" r fixed to the surface, z along the
# inward normal (5.2)-(5.5). The codes are the indices of the schema's declared choices.
FRAME_WRIST, FRAME_WORLD, FRAME_SURFACE = codes(ArmSpec, "frame", "wrist", "world", "surface")

_IDENTITY = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0)


@kernel
def tangent_frame(z_w):
    """``(R_wr, ok)``: a frame r whose z axis is along ``z_w`` (3-tuple, w), (5.2)-(5.5).

    z_w is normalised here. x is the world axis least aligned with z (the first on a tie),
    made orthogonal to z and normalised; y = z x x. R_wr (9-tuple) has x, y, z as columns and
    is a proper rotation. ok is False (and R_wr the identity) when z_w is zero or not finite.
    """
    n = math.sqrt(z_w[0] * z_w[0] + z_w[1] * z_w[1] + z_w[2] * z_w[2])
    if not (n > 0.0 and math.isfinite(n)):
        return _IDENTITY, False
    z0, z1, z2 = z_w[0] / n, z_w[1] / n, z_w[2] / n
    a0, a1, a2 = abs(z0), abs(z1), abs(z2)
    k = 0  # the world axis e_k with the smallest |z_k|
    if a1 < a0 and a1 <= a2:
        k = 1
    elif a2 < a0 and a2 < a1:
        k = 2
    zk = (z0, z1, z2)[k]
    x0, x1, x2 = -zk * z0, -zk * z1, -zk * z2  # e_k - (e_k . z) z
    if k == 0:
        x0 += 1.0
    elif k == 1:
        x1 += 1.0
    else:
        x2 += 1.0
    m = math.sqrt(x0 * x0 + x1 * x1 + x2 * x2)  # >= sqrt(2/3): |z_k| <= 1/sqrt(3)
    x0, x1, x2 = x0 / m, x1 / m, x2 / m
    y0, y1, y2 = z1 * x2 - z2 * x1, z2 * x0 - z0 * x2, z0 * x1 - z1 * x0  # z x x
    return (x0, y0, z0, x1, y1, z1, x2, y2, z2), True


@kernel
def control_frame(frame, R_wp, normal_w, has_normal, R_wr_last, has_last):
    """The control frame of this tick: ``(R_wr, R_wr_last, has_last)`` (9-tuple, 9-tuple, bool).

    frame: :data:`FRAME_WRIST` (r = p: R_wr = R_wp, 6.1), :data:`FRAME_WORLD` (identity) or
    :data:`FRAME_SURFACE`: z along the inward normal ``-normal_w`` by :func:`tangent_frame`
    (force control presses along z_r, 5.2-5.5). R_wp: wrist rotation in w (9-tuple).
    normal_w: outward surface normal near the tool (3-tuple, w; any length), used only when
    has_normal is True. R_wr_last, has_last: the caller's state, the last surface frame and
    whether there is one. Without a usable normal (has_normal False, or zero or not finite)
    the surface frame keeps R_wr_last, or is the wrist's R_wp when there is none yet. The
    returned R_wr_last, has_last are the state to keep for the next tick (unchanged for the
    wrist and world frames).
    """
    if frame == FRAME_WRIST:
        return R_wp, R_wr_last, has_last
    if frame == FRAME_WORLD:
        return _IDENTITY, R_wr_last, has_last
    if has_normal:
        R_wr, ok = tangent_frame((-normal_w[0], -normal_w[1], -normal_w[2]))
        if ok:
            return R_wr, R_wr, True
    if has_last:
        return R_wr_last, R_wr_last, True
    return R_wp, R_wr_last, False
