"""``uvms sweep``: grids of parameters and Monte-Carlo draws of a scenario, in parallel.

Writes ``DIR/sweep.json`` (the definition), ``DIR/results.csv`` (a row per run, appended as
each ends) and ``DIR/sweep.png``; re-running the same command resumes. See docs/sweeps.md.
"""

from __future__ import annotations

import argparse
import os
import shlex

from uvms.sweep.metrics import METRICS
from uvms.sweep.montecarlo import SPREAD_NAMES

__all__ = ["add_commands"]


def _command(args: argparse.Namespace) -> str:
    """The sweep's defining command line, for sweep.json and the messages of a refusal."""
    words = ["uvms", "sweep", args.scenario, "--out", args.out]
    for option, values in (("--param", args.param), ("--set", args.set)):
        for v in values:
            words += [option, v]
    if args.monte_carlo:
        words += ["--monte-carlo", str(args.monte_carlo), "--seed", str(args.seed)]
        for v in args.spread:
            words += ["--spread", v]
    return shlex.join(words)


def _sweep(args: argparse.Namespace) -> int:
    from uvms.outputs import out_dir_arg
    from uvms.scenarios import load_scenario_with_overrides, scenario_to_toml
    from uvms.sweep.definition import SweepDefinition, parse_param
    from uvms.sweep.montecarlo import Spreads, parse_spread
    from uvms.sweep.runner import run_sweep
    from uvms.sweep.store import SweepMismatch
    from uvms.usage import UsageError

    out_dir_arg(args.out)  # not "", not a file: before anything is loaded
    try:
        base = load_scenario_with_overrides(args.scenario, args.set)
        params = tuple(parse_param(p) for p in args.param)
        spreads = Spreads().replace(dict(parse_spread(s) for s in args.spread))
        if args.spread and not args.monte_carlo:
            raise ValueError("--spread: only with --monte-carlo N")
        definition = SweepDefinition(
            scenario_to_toml(base), params, args.monte_carlo, args.seed, spreads
        )
    except ValueError as exc:
        raise UsageError(str(exc)) from None
    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    command = _command(args)
    try:
        summary = run_sweep(
            definition, args.out, workers=workers, scheduler=args.scheduler,
            engine=args.engine, keep_signals=args.keep_signals, metric=args.metric,
            force=args.force, command=command, plant=args.plant,
        )  # fmt: skip
    except (SweepMismatch, ConnectionError) as exc:
        raise UsageError(str(exc)) from None
    except ValueError as exc:  # a parameter the schema rejects, --workers, --engine
        if str(exc).startswith("--"):
            raise UsageError(str(exc)) from None
        raise
    c = summary.counts
    print(
        f"{summary.n_runs} runs: ok {c.get('ok', 0)}, failed {c.get('failed', 0)}, unstable "
        f"{c.get('unstable', 0)}; ran {summary.n_ran} in {summary.wall_s:.1f} s"
        + (f", {summary.n_skipped} finished earlier" if summary.n_skipped else "")
    )
    print(f"wrote {summary.results_path}")
    if summary.figure_path is not None:
        print(f"wrote {summary.figure_path}")
    n_done = sum(c.values())
    return 1 if n_done and c.get("ok", 0) == 0 and c.get("unstable", 0) == 0 else 0


def add_commands(sub, set_help: str) -> None:
    """Add the ``sweep`` subcommand to the subparsers ``sub`` of ``uvms``."""
    p = sub.add_parser(
        "sweep",
        help="run a scenario over a grid of parameters and/or Monte-Carlo draws",
        description="Run a scenario over the full grid of the --param ranges and/or N "
        "Monte-Carlo draws; writes DIR/results.csv (one row per run), DIR/sweep.json and "
        "DIR/sweep.png. Re-running the same command resumes an interrupted sweep.",
    )
    p.add_argument("scenario", help="a built-in scenario or a .toml file")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument(
        "--param", action="append", default=[], metavar="KEY=LO:HI:N",
        help="a swept scenario key with N values from LO to HI, e.g. tip_stiffness=400:1600:5 "
        "or arm.force.kp.2=-0.02:-0.2:10 (repeatable: the full grid)",
    )  # fmt: skip
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help=set_help)
    p.add_argument(
        "--monte-carlo", type=int, default=0, metavar="N",
        help="N perturbed draws (per grid point) of masses, damping, tip stiffness, sensor "
        "noise and the surface pose",
    )  # fmt: skip
    p.add_argument("--seed", type=int, default=0, help="seed of the Monte-Carlo draws")
    p.add_argument(
        "--spread", action="append", default=[], metavar="NAME=VALUE",
        help=f"size of one perturbation ({', '.join(SPREAD_NAMES)}; relative, except "
        "surface.point in m and surface.tilt_deg in deg)",
    )  # fmt: skip
    p.add_argument(
        "--workers", type=int, default=None,
        help="local worker processes (default: the number of CPUs; 1 runs in this process)",
    )  # fmt: skip
    p.add_argument("--scheduler", metavar="ADDRESS", help="run on this Dask scheduler")
    p.add_argument(
        "--engine", choices=("auto", "compiled", "python"), default=None,
        help="simulation engine, where uvms.simulate offers a choice (default: its own)",
    )  # fmt: skip
    p.add_argument(
        "--metric", default="force_err_rms_n", choices=tuple(METRICS), metavar="NAME",
        help=f"the metric of the figure: {', '.join(METRICS)} (default force_err_rms_n)",
    )  # fmt: skip
    p.add_argument(
        "--keep-signals", action="store_true", help="write each run's DIR/runs/ID/signals.csv"
    )
    p.add_argument("--force", action="store_true", help="replace a different sweep in DIR")
    p.add_argument(
        "--plant", choices=("internal", "mujoco"), default="internal",
        help="internal (default) or mujoco: the same controllers on MuJoCo ('uvms[mujoco]')",
    )  # fmt: skip
    p.set_defaults(func=_sweep)
