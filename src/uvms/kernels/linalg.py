"""Allocation-free 3-vector and 3x3-matrix arithmetic for the compiled engine (numba).

A vector is a tuple ``(a0, a1, a2)``, a matrix a row-major 9-tuple ``(r00, r01, ..., r22)``:
tuples live in registers, so none of these functions touches the heap. Sums are written in
the order NumPy's small products use (row times column, left to right), so the compiled
engine's arithmetic follows the Python engine's closely. Pure functions.
"""

from __future__ import annotations

import math

from uvms.kernels.jit import kernel

__all__ = [
    "mm",
    "mtm",
    "mmt",
    "mv",
    "mtv",
    "tr",
    "cross",
    "dot",
    "add",
    "sub",
    "scale",
    "skew",
    "det3",
    "solve3",
    "sigma_min3",
    "singular_extremes",
    "cond3",
    "dls3",
    "dls3_s",
]


@kernel
def mm(A, B):
    """A @ B of two 3x3 matrices."""
    return (
        A[0] * B[0] + A[1] * B[3] + A[2] * B[6],
        A[0] * B[1] + A[1] * B[4] + A[2] * B[7],
        A[0] * B[2] + A[1] * B[5] + A[2] * B[8],
        A[3] * B[0] + A[4] * B[3] + A[5] * B[6],
        A[3] * B[1] + A[4] * B[4] + A[5] * B[7],
        A[3] * B[2] + A[4] * B[5] + A[5] * B[8],
        A[6] * B[0] + A[7] * B[3] + A[8] * B[6],
        A[6] * B[1] + A[7] * B[4] + A[8] * B[7],
        A[6] * B[2] + A[7] * B[5] + A[8] * B[8],
    )


@kernel
def tr(A):
    """A^T of a 3x3 matrix."""
    return (A[0], A[3], A[6], A[1], A[4], A[7], A[2], A[5], A[8])


@kernel
def mtm(A, B):
    """A^T @ B."""
    return mm(tr(A), B)


@kernel
def mmt(A, B):
    """A @ B^T."""
    return mm(A, tr(B))


@kernel
def mv(A, x):
    """A @ x, 3x3 times 3-vector."""
    return (
        A[0] * x[0] + A[1] * x[1] + A[2] * x[2],
        A[3] * x[0] + A[4] * x[1] + A[5] * x[2],
        A[6] * x[0] + A[7] * x[1] + A[8] * x[2],
    )


@kernel
def mtv(A, x):
    """A^T @ x."""
    return mv(tr(A), x)


@kernel
def cross(a, b):
    """a x b."""
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@kernel
def dot(a, b):
    """a . b."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


@kernel
def add(a, b):
    """a + b (3-vectors)."""
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@kernel
def sub(a, b):
    """a - b (3-vectors)."""
    return (a[0] - b[0], a[1] - b[1], a[2] - b[2])


@kernel
def scale(k, a):
    """k a (scalar times 3-vector)."""
    return (k * a[0], k * a[1], k * a[2])


@kernel
def skew(a):
    """S(a) with S(a) b = a x b, as a 3x3 matrix."""
    return (0.0, -a[2], a[1], a[2], 0.0, -a[0], -a[1], a[0], 0.0)


@kernel
def det3(A):
    """det A of a 3x3 matrix (cofactors along the first row)."""
    return (
        A[0] * (A[4] * A[8] - A[5] * A[7])
        - A[1] * (A[3] * A[8] - A[5] * A[6])
        + A[2] * (A[3] * A[7] - A[4] * A[6])
    )


@kernel
def solve3(A, b):
    """x with A x = b (3x3), Gaussian elimination with partial pivoting (as LAPACK's gesv).

    An exactly singular A gives NaN entries (the caller checks finiteness), never an exception.
    """
    a00, a01, a02, a10, a11, a12, a20, a21, a22 = A
    b0, b1, b2 = b
    # pivot column 0
    if abs(a10) > abs(a00) and abs(a10) >= abs(a20):
        a00, a01, a02, b0, a10, a11, a12, b1 = a10, a11, a12, b1, a00, a01, a02, b0
    elif abs(a20) > abs(a00):
        a00, a01, a02, b0, a20, a21, a22, b2 = a20, a21, a22, b2, a00, a01, a02, b0
    nan = (math.nan, math.nan, math.nan)
    if a00 == 0.0:
        return nan
    l1 = a10 / a00
    l2 = a20 / a00
    a11 -= l1 * a01
    a12 -= l1 * a02
    b1 -= l1 * b0
    a21 -= l2 * a01
    a22 -= l2 * a02
    b2 -= l2 * b0
    if abs(a21) > abs(a11):
        a11, a12, b1, a21, a22, b2 = a21, a22, b2, a11, a12, b1
    if a11 == 0.0:
        return nan
    l3 = a21 / a11
    a22 -= l3 * a12
    b2 -= l3 * b1
    if a22 == 0.0:
        return nan
    x2 = b2 / a22
    x1 = (b1 - a12 * x2) / a11
    x0 = (b0 - a01 * x1 - a02 * x2) / a00
    return (x0, x1, x2)


@kernel
def singular_extremes(A):
    """(sigma_min, sigma_max) of a 3x3 matrix: square roots of the extreme eigenvalues of A^T A.

    The symmetric eigenproblem is solved in closed form (the trigonometric solution of the
    characteristic cubic); the absolute error of sigma_min is about eps |A|^2 / sigma_min, far
    below the DLS thresholds and condition bounds it is compared with.
    """
    G = mtm(A, A)
    p1 = G[1] * G[1] + G[2] * G[2] + G[5] * G[5]
    q = (G[0] + G[4] + G[8]) / 3.0
    if p1 == 0.0:
        lo = min(G[0], min(G[4], G[8]))
        hi = max(G[0], max(G[4], G[8]))
        return math.sqrt(max(lo, 0.0)), math.sqrt(max(hi, 0.0))
    d0, d1, d2 = G[0] - q, G[4] - q, G[8] - q
    p2 = d0 * d0 + d1 * d1 + d2 * d2 + 2.0 * p1
    p = math.sqrt(p2 / 6.0)
    B = (d0 / p, G[1] / p, G[2] / p, G[3] / p, d1 / p, G[5] / p, G[6] / p, G[7] / p, d2 / p)
    r = det3(B) / 2.0
    r = min(1.0, max(-1.0, r))
    phi = math.acos(r) / 3.0
    lo = q + 2.0 * p * math.cos(phi + 2.0 * math.pi / 3.0)
    hi = q + 2.0 * p * math.cos(phi)
    return math.sqrt(max(lo, 0.0)), math.sqrt(max(hi, 0.0))


@kernel
def sigma_min3(A):
    """Smallest singular value of a 3x3 matrix (see :func:`singular_extremes`)."""
    return singular_extremes(A)[0]


@kernel
def cond3(A):
    """Condition number sigma_max / sigma_min of a 3x3 matrix (inf when singular)."""
    lo, hi = singular_extremes(A)
    return hi / lo if lo > 0 else math.inf


@kernel
def dls3(A, b, sigma_min, lambda_max):
    """(x, damped) of :func:`uvms.control.kinematic.dls_solve` for a 3x3 A.

    Plain solve while sigma_min(A) >= sigma_min (or sigma_min = 0); else damped least squares
    ``x = A^T (A A^T + lambda^2 I)^-1 b``, ``lambda^2 = lambda_max^2 (1 - (s / sigma_min)^2)``.
    """
    if sigma_min == 0.0:
        return solve3(A, b), False
    return dls3_s(A, b, sigma_min3(A), sigma_min, lambda_max)


@kernel
def dls3_s(A, b, s, sigma_min, lambda_max):
    """:func:`dls3` with A's smallest singular value ``s`` already known."""
    if s >= sigma_min or sigma_min == 0.0:
        return solve3(A, b), False
    lam2 = lambda_max**2 * (1.0 - (s / sigma_min) ** 2)
    G = mmt(A, A)
    G = (G[0] + lam2, G[1], G[2], G[3], G[4] + lam2, G[5], G[6], G[7], G[8] + lam2)
    return mtv(A, solve3(G, b)), True
