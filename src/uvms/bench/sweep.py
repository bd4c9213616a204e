"""The sweep's overhead over its runs' own compute, measured in one run of ``uvms bench``.

A grid of ``n_runs`` full 25 s ``line-contact`` runs (tip stiffness x force gain) is swept on
``workers`` local processes with the compiled engine, through :func:`uvms.sweep.run_sweep`
as ``uvms sweep`` calls it (the definition's check, the results file, the figure and the
workers' start included). The runs' own compute is one ``simulate()`` call of the same
scenario in this process, the median of calls made just before and just after the sweep:

- ``sweep_wall_over_runs_compute`` = wall / (n_runs x single run): 1/workers at best;
- ``sweep_overhead`` = wall x workers / (n_runs x single run) - 1: the wall time above a
  perfect split of the runs over the workers (the issue's target: at most 0.30);
- ``sweep_fixed_s``: wall minus the workers' busy time (the sum of the rows' ``wall_s`` over
  workers): starting the workers, the figure, the parent's own work;
- ``sweep_per_run_in_worker_s``: the median of the rows' ``wall_s`` (a run's scenario, its
  simulation and its metrics in the worker), against the single run alone;
- ``sweep_cpu_over_runs_compute``: the CPU time of this process and its workers during the
  sweep over n_runs x the single run's CPU time: the work the sweep adds (1 at best), which,
  unlike the wall times, other jobs on a busy machine hardly change.
"""

from __future__ import annotations

import io
import resource
import statistics
import tempfile
import time
from typing import Any

__all__ = ["sweep_overhead"]

_GRID = ("tip_stiffness=400:2000:{a}", "arm.force.kp.2=-0.01:-0.2:{b}")


def _single_runs(scenario, repeat: int) -> tuple[list[float], list[float]]:
    """(wall times, CPU times) of ``repeat`` compiled runs of ``scenario`` here (s)."""
    from uvms.sim import simulate

    walls, cpus = [], []
    for _ in range(repeat):
        c0, t0 = time.process_time(), time.perf_counter()
        simulate(scenario, engine="compiled")
        walls.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    return walls, cpus


def _cpu_s() -> float:
    """CPU time (user + system, s) of this process and of its finished child processes."""
    me = resource.getrusage(resource.RUSAGE_SELF)
    kids = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def sweep_overhead(n_runs: int = 400, workers: int = 2, repeat: int = 5) -> dict[str, Any]:
    """Sweep ``n_runs`` (a whole number of 20-point rows) on ``workers``; the figures above."""
    from uvms.scenarios import load_scenario, scenario_to_toml
    from uvms.sim import simulate
    from uvms.sweep import SweepDefinition, parse_param, run_sweep
    from uvms.sweep.store import read_results

    a = 20 if n_runs >= 20 else n_runs
    b = max(1, n_runs // a)
    scenario = load_scenario("line-contact")
    simulate(scenario, engine="compiled")  # load the kernels here, outside the timing
    params = tuple(parse_param(g.format(a=a, b=b)) for g in _GRID[: 1 if b == 1 else 2])
    definition = SweepDefinition(scenario_to_toml(scenario), params)
    walls, cpus = _single_runs(scenario, repeat)
    with tempfile.TemporaryDirectory() as tmp:
        c0, t0 = _cpu_s(), time.perf_counter()
        summary = run_sweep(
            definition, tmp, workers=workers, engine="compiled", stream=io.StringIO()
        )
        wall, cpu = time.perf_counter() - t0, _cpu_s() - c0  # the pool's workers are joined
        _, rows = read_results(summary.results_path)
    more = _single_runs(scenario, repeat)
    single = statistics.median(walls + more[0])
    single_cpu = statistics.median(cpus + more[1])
    n = len(rows)
    in_worker = [float(r["wall_s"]) for r in rows]
    busy = sum(in_worker) / workers
    return {
        "sweep_runs": n,
        "sweep_workers": workers,
        "sweep_ok": summary.counts.get("ok", 0),
        "sweep_wall_s": wall,
        "sweep_single_run_s": single,
        "sweep_wall_per_run_s": wall / n,
        "sweep_per_run_in_worker_s": statistics.median(in_worker),
        "sweep_fixed_s": wall - busy,
        "sweep_wall_over_runs_compute": wall / (n * single),
        "sweep_overhead": wall * workers / (n * single) - 1.0,
        "sweep_cpu_s": cpu,
        "sweep_single_run_cpu_s": single_cpu,
        "sweep_cpu_over_runs_compute": cpu / (n * single_cpu),
    }
