"""Command line: a thin layer over the library.

Commands: ``posture`` (fig. 6.5 and the pose at q*), ``list`` (built-ins and suites), ``run``
(one scenario to ``signals.csv``, ``scenario.toml`` and figures) and ``reproduce`` (the
thesis's five cases and a report). Exit status: 0 on success, 2 on bad input (one line naming
the field or file), 1 otherwise (one line; ``UVMS_DEBUG=1`` shows the traceback).

Output of ``run`` and ``reproduce`` (docs/safety.md): ``--out`` must be empty or new unless
``--force``; it is marked ``INCOMPLETE`` until ``manifest.json`` lists every file written
(:class:`uvms.outputs.OutputDir`).
"""

from __future__ import annotations

import argparse
import json
import os
import sys

import numpy as np

from uvms import __version__
from uvms.outputs import OutputDir, out_dir_arg, write_extras, write_scenario
from uvms.runs import (
    Progress,
    check_plant,
    plant_arg,
    reproduce_cases,
    simulate_cli,
    stopped_early,
)
from uvms.scenarios import (
    BUILTIN_SECTIONS,
    Q_STAR_DEG,
    builtin_names,
)
from uvms.usage import UsageError, load_scenario_arg, one_line

__all__ = ["Progress", "build_parser", "main"]

_MCAP_HELP = "also write run.mcap and robot.urdf (Foxglove, PlotJuggler; docs/tutorials/mcap.md)"


PLANTS = ("internal", "mujoco")
PLANT_HELP = (
    "internal (default): the project's plant; mujoco: the same controllers on MuJoCo "
    "(pip install 'uvms[mujoco]')"
)


def _list(args: argparse.Namespace) -> int:
    """Every built-in, one a line: name, what it is, description. The thesis's five (their
    section), the contact coordination's (``contact``, docs/contact.md), the BlueROV2 Heavy
    + Reach Alpha 5's (``bluerov``), then the suites of
    ``uvms reproduce --suite NAME`` (``--suite``)."""
    from uvms.scenarios.load import BLUEROV_BUILTINS, CONTACT_BUILTINS
    from uvms.suites import suite_summaries

    rows = [(n, BUILTIN_SECTIONS[n], load_scenario_arg(n, ()).description) for n in builtin_names()]
    rows += [(n, "contact", load_scenario_arg(n, ()).description) for n in CONTACT_BUILTINS]
    rows += [(n, "bluerov", load_scenario_arg(n, ()).description) for n in BLUEROV_BUILTINS]
    rows += [
        (n, "--suite", f"uvms reproduce --suite {n}: {text}")
        for n, text in suite_summaries().items()
    ]
    width = max(14, *(len(n) for n, _, _ in rows))
    for name, kind, text in rows:
        print(f"{name:<{width}} {kind:<7} {text}")
    return 0


def _run(args: argparse.Namespace) -> int:
    scenario = load_scenario_arg(args.scenario, args.set)
    check_plant(scenario, args.plant)
    how = " ".join(["uvms run", args.scenario] + [f"--set {a}" for a in args.set]
                   + plant_arg(args))  # fmt: skip
    with OutputDir(args.out, args.force, how) as output:
        out = output.out
        written = [write_scenario(scenario, out / "scenario.toml", how)]
        result = simulate_cli(scenario, args.scenario, args.engine, args.plant)
        written.insert(0, result.to_csv(out / "signals.csv"))
        from uvms.report.surfaces import write_contact_events

        events = write_contact_events(result, out / "contact_events.csv")  # docs/contact.md
        written += [events] if events is not None else []
        from uvms.viz import write_replay

        problems: list[str] = []  # a figure or the replay failing never hides the run's end
        written += write_extras(
            "replay.html", lambda: [write_replay(result, out / "replay.html")], problems
        )
        if not args.no_figures:
            from uvms.report.figures import write_run_figures

            written += write_extras("figures", lambda: write_run_figures(result, out), problems)
        if args.mcap:
            from uvms.export.cli import export_run

            written += write_extras(
                "run.mcap", lambda: export_run(out, result.stop_reason), problems
            )
        reason = "; ".join(r for r in (result.stop_reason, *problems) if r)
        output.finish(result.complete and not problems, reason)
    n_rows, n_cols = np.shape(result.data)
    print(f"{scenario.name}: {n_rows} rows x {n_cols} signals")
    for path in written:
        print(f"wrote {output.published(path)}")
    stopped = stopped_early(scenario.name, result)
    for problem in problems:
        print(f"uvms: {problem}", file=sys.stderr)
    return 1 if stopped or problems else 0


def _reproduce(args: argparse.Namespace) -> int:
    from uvms.suites import run_suite

    if (status := run_suite(args)) is not None:  # --suite NAME: uvms.suites
        return status
    names = list(dict.fromkeys(args.only)) if args.only else list(builtin_names())
    for name in names:
        if name not in BUILTIN_SECTIONS:
            raise UsageError(
                f"--only: {name!r} is not a built-in scenario (built-ins: "
                f"{', '.join(builtin_names())})"
            )
    # every scenario is checked before any run
    scenarios = {name: load_scenario_arg(name, args.set) for name in names}
    how_all = " ".join(
        ["uvms reproduce"]
        + [f"--only {n}" for n in args.only or ()]
        + [f"--set {a}" for a in args.set]
        + plant_arg(args)
    )
    return reproduce_cases(args, scenarios, how_all, "uvms reproduce")


def _posture(args: argparse.Namespace) -> int:
    from uvms.arms import manipulability, manipulability_map, optimize_posture, zebra_zero
    from uvms.frames import pose_in_world, zenom_mounting
    from uvms.report.posture import plot_manipulability_map, plot_robot

    q = np.radians(np.array(args.q_deg, dtype=float))
    arm = zebra_zero()
    if not arm.within_limits(q):
        raise UsageError(f"--q-deg: {args.q_deg} is outside the joint limits of table D.1")
    out = out_dir_arg(args.out)
    out.mkdir(parents=True, exist_ok=True)
    mounting = zenom_mounting()
    eta = np.zeros(3)
    T_we = pose_in_world(arm.fk(q), eta, mounting)
    w_q = manipulability(arm.jacobian(q, point="wrist")[:3, :3])

    print("optimising the posture (q2, q3 free, q1 = 0) ...", file=sys.stderr, flush=True)
    # the wrist joints keep their values of q (by default q*'s): a mid-range q5 = 0 would be
    # the wrist singularity, and optimising q2, q3 does not involve them (Eq. 6.3)
    q_opt, w_opt = optimize_posture(arm, free_joints=(1, 2), fixed={0: 0.0}, q0=q)
    qi, qj, W = manipulability_map(arm, 1, 2, fixed={0: 0.0}, n=121)

    label = "q*" if np.allclose(q, np.radians(Q_STAR_DEG)) else "q"
    fig = plot_robot(arm, q, eta, mounting, title=f"ZENOM at {label}")
    fig.savefig(out / "robot_posture.png", dpi=120)
    marks = {"thesis q* (6.4)": np.radians(Q_STAR_DEG)[1:3], "optimum": np.asarray(q_opt)[1:3]}
    if not np.allclose(q, np.radians(Q_STAR_DEG)):
        marks["q (--q-deg)"] = q[1:3]
    fig = plot_manipulability_map(qi, qj, W, marks)
    fig.savefig(out / "fig_6_5_manipulability.png", dpi=120)
    summary = {
        "q_deg": list(map(float, np.degrees(q))),
        "tool_tip_w_m": T_we[:3, 3].tolist(),
        "R_we": T_we[:3, :3].tolist(),
        "w_at_q": float(w_q),
        "optimum_q_deg": list(map(float, np.degrees(q_opt))),
        "optimum_w": float(w_opt),
    }
    (out / "posture.json").write_text(json.dumps(summary, indent=2) + "\n")
    x = T_we[:3, 3]
    print(
        f"tool tip at q: w_x_e = ({x[0]:.4f}, {x[1]:.4f}, {x[2]:.5f}) m"
        "  (thesis 7.1b: 0.6855, 0.008, 0.03592)"
    )
    print(
        f"|det J_p| at q = {w_q:.6f} m^3; optimum {w_opt:.6f} m^3 at q2 = "
        f"{np.degrees(q_opt[1]):.2f} deg, q3 = {np.degrees(q_opt[2]):.2f} deg"
    )
    print(f"wrote {out}/robot_posture.png, fig_6_5_manipulability.png, posture.json")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="uvms",
        description="Coordinated position, orientation and force control of an arm on an ROV.",
    )
    parser.add_argument("--version", action="version", version=f"uvms {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser(
        "posture",
        help="draw the ZENOM at a posture (default q* of Eq. 6.4) and the manipulability map",
    )
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument(
        "--q-deg",
        nargs=6,
        type=float,
        default=list(Q_STAR_DEG),
        metavar="Q",
        help="six joint angles in degrees (default: q* of Eq. 6.4)",
    )
    p.set_defaults(func=_posture)

    p = sub.add_parser("list", help="list the built-in scenarios and the suites")
    p.set_defaults(func=_list)

    set_help = (
        "override a value of the scenario, e.g. task.force_n=12, surface.normal=[-1,0,0], "
        "arm.orientation=quaternion, pushes.0.t_start_s=3 (repeatable)"
    )
    force_help = "write into a non-empty --out (replacing the files of an earlier run)"
    engines = ("auto", "compiled", "python")
    engine_help = (
        "auto (default): the compiled numba loop (a scenario it cannot run is refused); "
        "python: the same kernels with the JIT off (slow; for stepping through in a debugger)"
    )
    p = sub.add_parser("run", help="run one scenario: signals.csv, scenario.toml, figures")
    p.add_argument("scenario", help=f"a built-in ({', '.join(builtin_names())}) or a .toml file")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help=set_help)
    p.add_argument("--no-figures", action="store_true", help="write no figures")
    p.add_argument("--force", action="store_true", help=force_help)
    p.add_argument("--engine", choices=engines, default="auto", help=engine_help)
    p.add_argument("--mcap", action="store_true", help=_MCAP_HELP)
    p.add_argument("--plant", choices=PLANTS, default="internal", help=PLANT_HELP)
    p.set_defaults(func=_run)

    p = sub.add_parser("reproduce", help="run the thesis's five cases and write the report")
    p.add_argument("--out", required=True, help="output directory")
    p.add_argument(
        "--only", action="extend", nargs="+", metavar="NAME", help="run only these built-ins"
    )
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE", help=set_help)
    p.add_argument("--force", action="store_true", help=force_help)
    p.add_argument("--engine", choices=engines, default="auto", help=engine_help)
    p.add_argument("--mcap", action="store_true", help=_MCAP_HELP + " in each case's folder")
    p.add_argument("--plant", choices=PLANTS, default="internal", help=PLANT_HELP)
    from uvms.suites import add_suite_arguments

    add_suite_arguments(p)
    p.set_defaults(func=_reproduce)
    # commands of the runtime, the benchmarks and the sweeps live beside their code
    import importlib
    import importlib.util

    for module in ("uvms.runtime.cli", "uvms.bench.cli", "uvms.sweep.cli", "uvms.export.cli",
                   "uvms.report.crosscheck"):  # fmt: skip
        if importlib.util.find_spec(module.rsplit(".", 1)[0]) and importlib.util.find_spec(module):
            importlib.import_module(module).add_commands(sub, set_help)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except UsageError as exc:
        print(f"uvms: error: {one_line(exc)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("uvms: interrupted", file=sys.stderr)
        return 1
    except Exception as exc:
        if os.environ.get("UVMS_DEBUG") == "1":
            raise
        print(f"uvms: error: {type(exc).__name__}: {one_line(exc)}", file=sys.stderr)
        print("run with UVMS_DEBUG=1 for a traceback", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
