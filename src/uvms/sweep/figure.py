"""The figure of a sweep (``DIR/sweep.png``): one metric over the swept parameters.

- two or more grid parameters: a heat map over the first two (the mean over the runs of a
  cell: Monte-Carlo draws and any further parameters); cells without a finished value are grey,
  those where every run failed or was unstable are crossed;
- one grid parameter: the metric against it (the mean as a line; the draws as dots);
- Monte-Carlo only: scatter plots of the metric against the perturbed quantities most
  correlated with it (up to six, with Pearson's r).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from uvms.sweep.definition import SweepDefinition
from uvms.sweep.metrics import METRICS

__all__ = ["plot_sweep", "cell_means"]


def _column(rows: Sequence[Mapping[str, str]], name: str) -> np.ndarray:
    out = np.full(len(rows), np.nan)
    for i, r in enumerate(rows):
        try:
            out[i] = float(r.get(name, ""))
        except ValueError:
            pass
    return out


def _label(metric: str) -> str:
    unit = METRICS[metric][0] if metric in METRICS else ""
    return f"{metric} [{unit}]" if unit and unit != "1" else metric


def cell_means(
    rows: Sequence[Mapping[str, str]], definition: SweepDefinition, metric: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The heat map's data over the first two parameters of ``definition``.

    Returns (a, b, grid, all_bad): a (na,), b (nb,) the sorted values of the two parameters,
    grid (nb, na) the mean of ``metric`` over the "ok" runs of each cell (NaN where none has a
    finite value), all_bad (nb, na) True where every run of a cell failed or was unstable.
    """
    p0, p1 = definition.params[0], definition.params[1]
    y = _column(rows, metric)
    a, b = _column(rows, p0.key), _column(rows, p1.key)
    av, bv = np.array(sorted(set(p0.values()))), np.array(sorted(set(p1.values())))
    grid = np.full((bv.size, av.size), np.nan)
    all_bad = np.zeros_like(grid, dtype=bool)
    ok = np.array([r.get("status") == "ok" for r in rows], dtype=bool)
    for i, va in enumerate(av):
        for j, vb in enumerate(bv):
            cell = np.isclose(a, va, rtol=1e-12, atol=0) & np.isclose(b, vb, rtol=1e-12, atol=0)
            vals = y[cell & ok & np.isfinite(y)]
            if vals.size:
                grid[j, i] = vals.mean()
            all_bad[j, i] = cell.any() and not (cell & ok).any()
    return av, bv, grid, all_bad


def _heat_map(ax, fig, rows, definition, metric, y):
    p0, p1 = definition.params[0], definition.params[1]
    av, bv, grid, all_bad = cell_means(rows, definition, metric)
    ax.set_facecolor("0.85")
    mesh = ax.pcolormesh(av, bv, np.ma.masked_invalid(grid), shading="nearest", cmap="viridis")
    fig.colorbar(mesh, ax=ax, label=_label(metric))
    jj, ii = np.nonzero(all_bad)
    if ii.size:
        ax.plot(av[ii], bv[jj], "x", color="red", label="failed / unstable")
        ax.legend(loc="upper right", fontsize=8)
    ax.set_xlabel(p0.key)
    ax.set_ylabel(p1.key)
    extra = " (mean over draws and further parameters)" if len(rows) > grid.size else ""
    ax.set_title(f"{metric}{extra}", fontsize=10)


def _line(ax, rows, definition, metric, y):
    p0 = definition.params[0]
    x = _column(rows, p0.key)
    ok = np.array([r.get("status") == "ok" for r in rows]) & np.isfinite(y)
    xv = np.array(sorted(set(p0.values())))
    mean = np.array([y[ok & np.isclose(x, v)].mean() if (ok & np.isclose(x, v)).any()
                     else np.nan for v in xv])  # fmt: skip
    if len(rows) > xv.size:
        ax.plot(x[ok], y[ok], ".", alpha=0.4, label="runs")
    ax.plot(xv, mean, "o-", label="mean" if len(rows) > xv.size else None)
    bad = ~np.array([r.get("status") == "ok" for r in rows])
    if bad.any():
        ax.plot(x[bad], np.full(bad.sum(), np.nanmin(y) if ok.any() else 0.0), "x",
                color="red", label="failed / unstable")  # fmt: skip
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=8)
    ax.set_xlabel(p0.key)
    ax.set_ylabel(_label(metric))
    ax.grid(True, alpha=0.3)


def _scatter(fig, rows, definition, metric, y):
    ok = np.array([r.get("status") == "ok" for r in rows]) & np.isfinite(y)
    ranked = []
    for col in definition.param_columns():
        x = _column(rows, col)
        m = ok & np.isfinite(x)
        if m.sum() >= 3 and np.ptp(x[m]) > 0 and np.ptp(y[m]) > 0:
            r = float(np.corrcoef(x[m], y[m])[0, 1])
            ranked.append((abs(r), r, col, x))
    ranked.sort(key=lambda e: -e[0])
    ranked = ranked[:6] or [(0.0, math.nan, "run", np.arange(len(rows), dtype=float))]
    n = len(ranked)
    ncol = min(3, n)
    nrow = math.ceil(n / ncol)
    fig.set_size_inches(4.0 * ncol, 3.2 * nrow)
    for k, (_, r, col, x) in enumerate(ranked):
        ax = fig.add_subplot(nrow, ncol, k + 1)
        ax.plot(x[ok], y[ok], ".", alpha=0.6)
        ax.set_xlabel(col)
        ax.set_ylabel(_label(metric))
        ax.set_title(f"r = {r:+.2f}" if math.isfinite(r) else "", fontsize=9)
        ax.grid(True, alpha=0.3)
    n_bad = int((~ok).sum())
    fig.suptitle(f"{metric}: {int(ok.sum())} runs" + (f", {n_bad} without a value" * bool(n_bad)))


def load_plotting() -> None:
    """Import what :func:`plot_sweep` draws with (matplotlib, the Agg canvas), ahead of it."""
    import matplotlib.backends.backend_agg  # noqa: F401
    import matplotlib.figure  # noqa: F401


def plot_sweep(
    rows: Sequence[Mapping[str, str]], definition: SweepDefinition, metric: str, path: Path
) -> Path:
    """Draw ``metric`` of the result ``rows`` (``results.csv`` as dicts) and save to ``path``."""
    from matplotlib.figure import Figure  # no pyplot: headless, no global state

    if metric not in METRICS:
        raise ValueError(f"--metric {metric!r}: unknown (known: {', '.join(METRICS)})")
    y = _column(rows, metric)
    fig = Figure(figsize=(6.4, 4.8), layout="constrained")
    if len(definition.params) >= 2:
        _heat_map(fig.add_subplot(), fig, rows, definition, metric, y)
    elif len(definition.params) == 1:
        _line(fig.add_subplot(), rows, definition, metric, y)
    else:
        _scatter(fig, rows, definition, metric, y)
    path = Path(path)
    fig.savefig(path, dpi=110)
    return path
