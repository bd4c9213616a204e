"""A whole sweep: open the results, run what is not finished, draw the figure.

:func:`run_sweep` is what ``uvms sweep`` calls; it is usable from Python as well.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from uvms.sweep.definition import RunSpec, SweepDefinition
from uvms.sweep.executor import run_dask, run_local, run_serial
from uvms.sweep.figure import plot_sweep
from uvms.sweep.metrics import METRICS
from uvms.sweep.progress import SweepProgress
from uvms.sweep.store import ResultsStore
from uvms.sweep.worker import simulate_kwargs

__all__ = ["SweepSummary", "make_payload", "run_sweep"]


@dataclass(frozen=True)
class SweepSummary:
    """What a call of :func:`run_sweep` did. counts: status -> runs, over the whole sweep."""

    n_runs: int
    n_skipped: int
    n_ran: int
    counts: dict[str, int]
    wall_s: float
    results_path: Path
    figure_path: Path | None


def make_payload(
    definition: SweepDefinition, spec: RunSpec, engine: str | None, signals_dir: Path | None
) -> dict[str, Any]:
    """What a worker gets for one run: strings only (the base TOML, the overrides)."""
    return {
        "run_id": spec.run_id,
        "scenario_toml": definition.scenario_toml,
        "overrides": list(spec.overrides),
        "engine": engine,
        "signals_dir": None if signals_dir is None else str(signals_dir),
    }


def run_sweep(
    definition: SweepDefinition,
    out_dir: str | Path,
    *,
    workers: int = 1,
    scheduler: str | None = None,
    engine: str | None = None,
    keep_signals: bool = False,
    metric: str = "force_err_rms_n",
    force: bool = False,
    command: str = "",
    stream: TextIO | None = None,
) -> SweepSummary:
    """Run every unfinished run of ``definition`` into ``out_dir`` and draw ``metric``.

    workers: 1 runs in this process, more on a local process pool; scheduler: a Dask
    scheduler's address (then ``workers`` is unused). engine: passed to :func:`uvms.simulate`
    where it takes one (None: its default). Raises ``ValueError`` for a bad definition or
    engine and :class:`~uvms.sweep.store.SweepMismatch` for a directory of another sweep.
    """
    stream = sys.stderr if stream is None else stream
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ValueError(f"--workers: expected an integer >= 1, got {workers!r}")
    if metric not in METRICS:
        raise ValueError(f"--metric {metric!r}: unknown (known: {', '.join(METRICS)})")
    simulate_kwargs(engine)  # an engine this uvms lacks is refused before any run
    definition.check()
    t0 = time.perf_counter()
    with ResultsStore(Path(out_dir), definition, command, force) as store:
        done = store.done_ids()
        progress = SweepProgress(definition.n_runs, len(done), stream)
        values: dict[str, dict[str, Any]] = {}  # only the runs in flight

        def payloads() -> Iterator[dict[str, Any]]:
            for spec in definition.runs():
                if spec.run_id in done:
                    continue
                values[spec.run_id] = spec.values
                signals = store.signals_dir(spec.run_id) if keep_signals else None
                yield make_payload(definition, spec, engine, signals)

        def on_answer(answer: dict[str, Any]) -> None:
            store.append(values.pop(answer["run_id"]), answer)
            progress.update(answer["status"])

        progress.start()
        try:
            if scheduler:
                run_dask(payloads(), scheduler, on_answer)
            elif workers == 1:
                run_serial(payloads(), on_answer)
            else:
                run_local(payloads(), workers, on_answer)
        finally:
            progress.close()
        rows = store.rows()
    counts = {"ok": 0, "failed": 0, "unstable": 0}
    for r in rows:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    figure = plot_sweep(rows, definition, metric, Path(out_dir) / "sweep.png") if rows else None
    return SweepSummary(
        definition.n_runs, len(done), sum(progress.counts.values()), counts,
        time.perf_counter() - t0, store.csv_path, figure,
    )  # fmt: skip
