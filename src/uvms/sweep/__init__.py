"""Sweeps: a scenario over grids of parameters and Monte-Carlo draws, run in parallel.

:class:`SweepDefinition` (the runs), :func:`compute_metrics` (a run's numbers),
:func:`run_sweep` (run them into a resumable ``results.csv`` and draw ``sweep.png``).
"""

from uvms.sweep.definition import ParamRange, RunSpec, SweepDefinition, parse_param
from uvms.sweep.metrics import METRICS, MetricOptions, compute_metrics
from uvms.sweep.montecarlo import Spreads, draw
from uvms.sweep.runner import SweepSummary, run_sweep
from uvms.sweep.store import ResultsStore, SweepMismatch

__all__ = [
    "METRICS",
    "MetricOptions",
    "ParamRange",
    "ResultsStore",
    "RunSpec",
    "Spreads",
    "SweepDefinition",
    "SweepMismatch",
    "SweepSummary",
    "compute_metrics",
    "draw",
    "parse_param",
    "run_sweep",
]
