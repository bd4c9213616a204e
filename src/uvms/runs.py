"""Running scenarios for the command line: progress on stderr, the kernels' first compile
announced, bad input as :class:`uvms.usage.UsageError`, and :func:`reproduce_cases`, the run
and report of a set of cases that ``uvms reproduce`` and its suites share."""

from __future__ import annotations

import argparse
import sys
from typing import Any, TextIO

from uvms.outputs import OutputDir, write_scenario
from uvms.scenarios import Scenario
from uvms.usage import UsageError

__all__ = [
    "Progress", "simulate_cli", "stopped_early", "plant_arg", "check_plant", "reproduce_cases",
]  # fmt: skip


class Progress:
    """The ``progress`` callback of :func:`uvms.sim.simulate`: one line on ``stream``.

    On a terminal the line is rewritten in place (``\\r``) at each new percent; otherwise a
    line is printed at each 10 %. ``fraction`` is the part of the run done, 0..1.
    """

    def __init__(self, name: str, duration_s: float, stream: TextIO) -> None:
        self.name, self.duration_s, self.stream = name, duration_s, stream
        self.tty = bool(getattr(stream, "isatty", lambda: False)())
        self.shown = -1 if self.tty else 0  # a log gets 10 %, 20 %, ... 100 %

    def __call__(self, fraction: float) -> None:
        pct = int(100 * min(max(float(fraction), 0.0), 1.0))
        step = pct if self.tty else pct // 10 * 10
        if step <= self.shown:
            return
        self.shown = step
        t = fraction * self.duration_s
        line = f"{self.name}  {step:3d}%  {t:.1f}/{self.duration_s:.1f} s"
        self.stream.write(f"\r{line}" if self.tty else line + "\n")
        self.stream.flush()

    def done(self) -> None:
        if self.tty and self.shown >= 0:
            self.stream.write("\n")
            self.stream.flush()


def plant_arg(args: argparse.Namespace) -> list[str]:
    """The ``--plant`` of a command line that reproduces the run (none for the default)."""
    return [] if args.plant == "internal" else [f"--plant {args.plant}"]


def check_plant(scenario: Scenario, plant: str) -> None:
    """:class:`UsageError` naming ``--plant`` when it cannot run ``scenario``
    (:func:`uvms.sim.engine.unsupported_plant`): before any output is written."""
    from uvms.sim.engine import unsupported_plant

    reason = unsupported_plant(scenario, plant)
    if reason is not None:
        raise UsageError(f"--plant: {scenario.name}: {reason}")


def simulate_cli(
    scenario: Scenario, source: str, engine: str = "auto", plant: str = "internal"
) -> Any:
    from uvms.kernels import kernels_cached
    from uvms.sim import resolve_engine, simulate

    if plant != "internal":
        progress = Progress(scenario.name, scenario.duration_s, sys.stderr)
        try:
            return simulate(scenario, progress=progress, plant=plant)
        except ValueError as exc:
            raise UsageError(f"--plant: {exc}" if str(exc).startswith("plant:") else
                             f"{source}: {exc}") from None
        finally:
            progress.done()

    try:
        engine = resolve_engine(engine, scenario)
    except ValueError as exc:
        raise UsageError(f"--engine: {exc}") from None
    if engine == "compiled" and not kernels_cached():
        print(
            "uvms: compiling the simulation kernels (first run only, about a minute) ...",
            file=sys.stderr,
            flush=True,
        )
    progress = Progress(scenario.name, scenario.duration_s, sys.stderr)
    try:
        return simulate(scenario, progress=progress, engine=engine)
    except ValueError as exc:  # the simulator's own checks of the scenario (q0 in limits ...)
        raise UsageError(f"{source}: {exc}") from None
    finally:
        progress.done()


def stopped_early(name: str, result: Any) -> bool:
    if result.complete:
        return False
    print(f"uvms: {name} stopped early: {result.stop_reason}", file=sys.stderr)
    return True


def reproduce_cases(
    args: argparse.Namespace,
    scenarios: dict[str, Scenario],
    how_all: str,
    how_one: str,
    claims: Any = None,
    title: str | None = None,
    intro: str | None = None,
) -> int:
    """Run ``scenarios`` (case name -> Scenario) into ``args.out`` (each case's folder:
    ``scenario.toml``, ``signals.csv``, with ``--mcap`` ``run.mcap``), then the report of
    ``claims`` (default the thesis's; :func:`uvms.report.reproduce.write_reproduction`).
    how_all: the command line for the manifest; how_one: its head for each case's
    scenario.toml (``HOW --only NAME``). Exit 0 when every claim holds and every run ends."""
    from uvms.report.reproduce import write_reproduction

    for scenario in scenarios.values():
        check_plant(scenario, args.plant)
    with OutputDir(args.out, args.force, how_all) as output:
        out = output.out
        results = {}
        stopped = False
        for name, scenario in scenarios.items():
            run_dir = out / name
            run_dir.mkdir(parents=True, exist_ok=True)
            how = " ".join([how_one, "--only", name] + [f"--set {a}" for a in args.set]
                           + plant_arg(args))  # fmt: skip
            write_scenario(scenario, run_dir / "scenario.toml", how)
            results[name] = simulate_cli(scenario, name, args.engine, args.plant)
            csv_path = results[name].to_csv(run_dir / "signals.csv")
            print(f"{name}: {len(results[name].data)} rows, wrote {output.published(csv_path)}")
            stopped |= stopped_early(name, results[name])
            if args.mcap:
                from uvms.export.cli import export_run

                export_run(run_dir, results[name].stop_reason)
        words = {} if claims is None else {"claims": claims, "title": title, "intro": intro}
        summary = write_reproduction(results, out, **words)
        runs = {
            n: {"complete": r.complete, "stop_reason": r.stop_reason} for n, r in results.items()
        }
        reasons = "; ".join(f"{n}: {r.stop_reason}" for n, r in results.items() if not r.complete)
        output.finish(not stopped, reasons, runs)
    print(f"{summary.n_pass} checks pass, {summary.n_fail} fail")
    print(f"wrote {output.published(summary.md_path)}")
    print(f"wrote {output.published(summary.html_path)}")
    return 0 if summary.n_fail == 0 and not stopped else 1


