"""Manipulability measure and the preferred posture q* that maximises it (thesis 4.1.2, 6.4.3).

``w = sqrt(det(J J^T))`` (Eq. 4.4), which is ``|det J|`` for a square J (Eq. 4.5), with J the
geometric Jacobian. The thesis picks q* on the map of ``w(q2, q3)`` at ``q1 = 0`` for the
wrist-position Jacobian of the Zebra-Zero (Eq. 6.2, 6.3, fig. 6.5); :func:`optimize_posture`
computes the maximum within the joint limits instead of reading it off the map.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from types import MappingProxyType
from typing import Literal

import numpy as np

from uvms import _validate
from uvms.arms.base import Arm

__all__ = ["manipulability", "optimize_posture", "manipulability_map"]

Objective = Literal["wrist_position", "tool_position", "wrist", "tool"]

# objective -> (point of the Jacobian, rows kept)
_OBJECTIVES: Mapping[str, tuple[str, slice]] = MappingProxyType(
    {
        "wrist_position": ("wrist", slice(0, 3)),
        "tool_position": ("tool", slice(0, 3)),
        "wrist": ("wrist", slice(0, 6)),
        "tool": ("tool", slice(0, 6)),
    }
)


def manipulability(J: np.ndarray) -> float:
    """Manipulability ``w`` of a (m, n) Jacobian with m <= n (Eq. 4.4, 4.5).

    Square J: ``|det J|`` (Eq. 4.5). Wide J (m < n): ``sqrt(det(J J^T))`` (Eq. 4.4), computed
    as the product of J's m singular values, which is the same number without the loss of
    accuracy of forming J J^T near a singularity (there sqrt(det(J J^T)) is off by about
    sqrt(machine eps) times the scale of J). A tall J (m > n) is refused: det(J J^T) is then zero
    for every configuration. Units are those of J's entries to the power m.
    """
    try:
        shape = np.shape(J)
    except ValueError:
        raise ValueError("J: expected a 2-D matrix of numbers") from None
    if len(shape) != 2:
        raise ValueError(f"J: expected a 2-D matrix, got shape {shape}")
    J = _validate.matrix("J", J, shape)
    m, n = shape
    if m == 0 or m > n:
        raise ValueError(f"J: expected m <= n rows (m >= 1), got shape {shape}")
    if m == n:
        return float(abs(np.linalg.det(J)))
    return float(np.prod(np.linalg.svd(J, compute_uv=False)))


def _measure(
    arm: Arm, objective: str, columns: Sequence[int] | None
) -> Callable[[np.ndarray], float]:
    if objective not in _OBJECTIVES:
        raise ValueError(f"objective: must be one of {sorted(_OBJECTIVES)}, got {objective!r}")
    point, rows = _OBJECTIVES[objective]
    cols = list(range(arm.n)) if columns is None else _indices("columns", columns, arm.n)

    def w(q: np.ndarray) -> float:
        return manipulability(arm.jacobian(q, point)[rows][:, cols])

    return w


def _indices(name: str, values: Sequence[int], n: int) -> list[int]:
    out = []
    for k in values:
        if isinstance(k, bool) or not isinstance(k, int | np.integer):
            raise ValueError(f"{name}: joint indices must be integers, got {k!r}")
        if not 0 <= k < n:
            raise ValueError(f"{name}: joint index {k} out of range 0..{n - 1}")
        out.append(int(k))
    if not out:
        raise ValueError(f"{name}: needs at least one joint index")
    if len(set(out)) != len(out):
        raise ValueError(f"{name}: repeated joint index in {out}")
    return out


def _base_posture(
    arm: Arm, moving: list[int], fixed: Mapping[int, float] | None, q0: np.ndarray | None
) -> np.ndarray:
    """q0 (default: limit midpoints) with the fixed joints set; checks everything."""
    q_min, q_max = np.asarray(arm.q_min, dtype=float), np.asarray(arm.q_max, dtype=float)
    if q0 is None:
        q = 0.5 * (q_min + q_max)
    else:
        q = np.array(_validate.vector("q0", q0, arm.n))
        if np.any(q < q_min) or np.any(q > q_max):
            raise ValueError(f"q0: outside the joint limits, got {q.tolist()}")
    fixed = {} if fixed is None else fixed
    if not isinstance(fixed, Mapping):
        raise ValueError(f"fixed: expected a mapping joint index -> value, got {fixed!r}")
    for k in _indices("fixed", list(fixed), arm.n) if fixed else []:
        if k in moving:
            raise ValueError(f"fixed: joint {k} is also free")
        value = _validate.finite_scalar(f"fixed[{k}]", fixed[k])
        if not q_min[k] <= value <= q_max[k]:
            raise ValueError(
                f"fixed[{k}]: {value!r} outside the joint limits [{q_min[k]!r}, {q_max[k]!r}]"
            )
        q[k] = value
    return q


def optimize_posture(
    arm: Arm,
    free_joints: Sequence[int],
    fixed: Mapping[int, float] | None = None,
    objective: Objective = "wrist_position",
    q0: np.ndarray | None = None,
    columns: Sequence[int] | None = None,
    n_grid: int = 5,
    max_starts: int = 256,
) -> tuple[np.ndarray, float]:
    """Preferred posture q* (n,) rad maximising manipulability within the limits (Eq. 6.2, 6.3).

    arm: any :class:`uvms.arms.Arm`. free_joints: indices (from 0) of the joints optimised.
    fixed: joint index -> value (rad) held fixed. Joints neither free nor fixed stay at ``q0``
    ((n,) rad, default the midpoints of the limits; pass q0 when they matter: for the
    Zebra-Zero the midpoint q5 = 0 is the wrist singularity, harmless to the wrist-position
    measure but not to a q* used as the vehicle's reference, Eq. 4.48-4.50).
    objective: the Jacobian measured,
    ``"wrist_position"`` (rows 0..2 of ``jacobian(q, "wrist")``, the thesis's choice, 6.3),
    ``"tool_position"``, ``"wrist"`` or ``"tool"`` (all six rows). columns: joint columns kept
    in J (default all n). w is :func:`manipulability` of that J: for the Zebra-Zero's
    wrist-position Jacobian the wrist columns are zero, so w = |det J_p| of (D.7), Eq. (6.3).

    Method: bounded L-BFGS-B (central-difference gradient) from a deterministic grid of starts,
    ``n_grid`` cell centres per free joint (fewer when the grid would exceed ``max_starts``).
    Returns ``(q_star, w_star)``.
    """
    free = _indices("free_joints", free_joints, arm.n)
    n_grid = int(_validate.positive("n_grid", n_grid))
    max_starts = int(_validate.positive("max_starts", max_starts))
    q_base = _base_posture(arm, free, fixed, q0)
    w = _measure(arm, objective, columns)
    lo = np.asarray(arm.q_min, dtype=float)[free]
    hi = np.asarray(arm.q_max, dtype=float)[free]

    def full(x: np.ndarray) -> np.ndarray:
        q = q_base.copy()
        q[free] = np.clip(x, lo, hi)
        return q

    per_joint = max(1, min(n_grid, int(np.floor(max_starts ** (1.0 / len(free)) + 1e-9))))
    ticks = [lo + (k + 0.5) / per_joint * (hi - lo) for k in range(per_joint)]
    axes = np.array(ticks).T  # (d, per_joint)
    starts = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, len(free))
    w_starts = np.array([w(full(x)) for x in starts])
    scale = float(w_starts.max()) if w_starts.max() > 0.0 else 1.0

    best_x, best_w = starts[int(np.argmax(w_starts))], float(w_starts.max())
    from scipy.optimize import minimize  # 0.4 s to import: only when optimising

    for x0 in starts:
        res = minimize(
            lambda x: -w(full(x)) / scale,
            x0,
            method="L-BFGS-B",
            jac="3-point",
            bounds=list(zip(lo, hi, strict=True)),
            options={"ftol": 1e-15, "gtol": 1e-11, "maxiter": 1000},
        )
        value = w(full(res.x))
        if value > best_w:
            best_x, best_w = res.x, value
    q_star = full(best_x)
    return q_star, float(w(q_star))


def manipulability_map(
    arm: Arm,
    i: int,
    j: int,
    fixed: Mapping[int, float] | None = None,
    n: int = 101,
    objective: Objective = "wrist_position",
    q0: np.ndarray | None = None,
    columns: Sequence[int] | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Manipulability over joints i and j on their whole range (fig. 6.5, Eq. 6.3).

    i, j: joint indices (from 0), distinct. fixed, q0, objective, columns: as in
    :func:`optimize_posture`. n: grid points per joint (>= 2), limits included.
    Returns ``(qi_grid (n,), qj_grid (n,), W (n, n))`` (rad, rad, units of w) with
    ``W[a, b] = w(q)`` at ``q[i] = qi_grid[a]``, ``q[j] = qj_grid[b]``.
    """
    pair = _indices("i", [i], arm.n) + _indices("j", [j], arm.n)
    if pair[0] == pair[1]:
        raise ValueError(f"j: must differ from i, got i = j = {i}")
    if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 2:
        raise ValueError(f"n: expected an integer >= 2, got {n!r}")
    q = _base_posture(arm, pair, fixed, q0)
    w = _measure(arm, objective, columns)
    qi_grid = np.linspace(arm.q_min[pair[0]], arm.q_max[pair[0]], n)
    qj_grid = np.linspace(arm.q_min[pair[1]], arm.q_max[pair[1]], n)
    W = np.empty((n, n))
    for a, qi in enumerate(qi_grid):
        for b, qj in enumerate(qj_grid):
            q[pair[0]], q[pair[1]] = qi, qj
            W[a, b] = w(q)
    return qi_grid, qj_grid, W
