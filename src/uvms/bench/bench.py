"""Benchmarks of the simulator's hot paths, side by side, with ratios (issues 5 and 11).

Each figure is the median over repeats of a time per call (or per plant step), measured in
the same process and run, so that the ratios compare like with like:

- kinematics: the Zebra-Zero's tool pose, 6x6 tool Jacobian and manipulability |det J_p|, in
  NumPy (:class:`uvms.arms.ZebraZero`), Pinocchio from Python (forwardKinematics +
  computeFrameJacobian of the shipped URDF, no manipulability), the compiled kernel called
  once from Python, and the compiled kernel inside a compiled loop;
- one RK4 step of the vehicle (3.1) on the thesis's reduced model, the kernel
  :func:`uvms.kernels.rov6.rk4_nu6`: as Python
  (under :func:`uvms.kernels.jit.jit_disabled`, the Python baseline: the package keeps no
  NumPy copy of the law) and compiled, inside a compiled loop;
- the closed loop per plant step (plant, both controllers, log amortised): the Python engine
  on a short run, the compiled engine on the whole 25 s ``line-contact`` run (1 ms steps),
  whole ``simulate()`` call (packing, noise table, result) and tick-loop kernel alone, with
  its factor over real time;
- a 6-joint URDF arm (the package's ``zebra_zero.urdf``, the generic chain kernel) in the
  compiled loop against the closed-form Zebra-Zero (:mod:`uvms.bench.urdf`; skipped, with
  the reason, where the compiled engine does not take a URDF arm);
- the MuJoCo plant's real-time factor next to the internal plant's, on the same run
  (:mod:`uvms.bench.mujoco`; skipped, with the reason, without the ``mujoco`` package);
- a sweep's overhead over its runs' own compute: 400 full ``line-contact`` runs on 2 local
  workers (100 with ``quick``) against one run alone (:mod:`uvms.bench.sweep`);
- the BlueROV2 Heavy + Reach Alpha 5's 32 s ``hull-cleaning`` beside the thesis's
  ``line-contact``, interleaved (:mod:`uvms.bench.platforms`);
- the compiled engine's first call in fresh processes: whether numba's on-disk cache was
  used (no compilation) and how long import plus first run took; and (not with ``quick``)
  one process with an empty cache directory, which shows the compile time.

Never run from the tests: speed is measured here, not asserted.
"""

from __future__ import annotations

import dataclasses
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from uvms.atomic import write_text_atomic

__all__ = ["run_benchmarks", "format_table", "write_json"]


def _per_call(fn: Callable[[], object], number: int, repeat: int) -> float:
    """Median over ``repeat`` of the time per call (s) of ``number`` calls of fn."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(number):
            fn()
        times.append((time.perf_counter() - t0) / number)
    return statistics.median(times)


def _kinematics(quick: bool) -> dict[str, float]:
    import pinocchio as pin

    from uvms.arms import zebra_zero
    from uvms.arms.manipulability import manipulability
    from uvms.arms.urdf import from_urdf, zebra_zero_urdf_path
    from uvms.bench.kernels import kin_loop, kin_tool

    arm = zebra_zero()
    P = arm.params
    rng = np.random.default_rng(5)
    qs = rng.uniform(arm.q_min, arm.q_max, size=(1000, 6))
    q = qs[0].copy()
    number, repeat = (200, 5) if quick else (2000, 9)

    def numpy_kin():
        arm.fk(q)
        arm.jacobian(q, point="tool")
        manipulability(arm.position_jacobian(q))

    urdf = from_urdf(zebra_zero_urdf_path(), "base_link", "tool_link", "wrist_link")
    model = urdf.model
    data = model.createData()
    fid = urdf.tip_frame
    frame = pin.LOCAL_WORLD_ALIGNED

    def pin_kin():
        pin.forwardKinematics(model, data, q)
        pin.computeFrameJacobian(model, data, q, fid, frame)

    T = np.zeros((4, 4))
    J = np.zeros((6, 6))
    kin_tool(q, P.L1, P.L2, P.L3, T, J)  # compile (or load from the cache)
    kin_loop(qs, P.L1, P.L2, P.L3, T, J)
    # the compiled Jacobian is the library's (a sanity check of what is timed)
    kin_tool(q, P.L1, P.L2, P.L3, T, J)
    if not np.allclose(J, arm.jacobian(q, point="tool"), atol=1e-12):
        raise RuntimeError("the compiled tool Jacobian differs from ZebraZero.jacobian")

    def loop_kin():
        kin_loop(qs, P.L1, P.L2, P.L3, T, J)

    return {
        "kin_numpy_s": _per_call(numpy_kin, number // 4, repeat),
        "kin_pinocchio_s": _per_call(pin_kin, number, repeat),
        "kin_compiled_call_s": _per_call(
            lambda: kin_tool(q, P.L1, P.L2, P.L3, T, J), number, repeat
        ),
        "kin_compiled_loop_s": _per_call(loop_kin, 20, repeat) / qs.shape[0],
    }


def _rov(quick: bool) -> dict[str, float]:
    from uvms.bench.kernels import rov_loop
    from uvms.kernels import rov6
    from uvms.kernels.jit import jit_disabled
    from uvms.scenarios.schema import RovSpec
    from uvms.vehicles.model import vehicle_model

    rov = vehicle_model(RovSpec()).record  # table 6.1, (3.1) restricted to the plane
    tau, nu = (20.0, -10.0, 0.0, 0.0, 0.0, 3.0), (0.1, 0.05, 0.0, 0.0, 0.0, 0.02)
    level, still = (1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0), (0.0, 0.0, 0.0)
    dt = 0.001
    number, repeat = (200, 5) if quick else (2000, 9)
    n = 100_000
    rov_loop(rov, nu, tau, dt, 10)
    got = rov_loop(rov, nu, tau, dt, 1)
    with jit_disabled():  # rov6.rk4_nu6 (and what it calls) as Python
        want = rov6.rk4_nu6(rov, nu, tau, level, still, dt)
        python_s = _per_call(lambda: rov6.rk4_nu6(rov, nu, tau, level, still, dt), number,
                             repeat)  # fmt: skip
    if not np.allclose(got, want, rtol=0, atol=1e-15):
        raise RuntimeError("the compiled RK4 step differs from the same kernel run as Python")
    return {
        "rov_python_s": python_s,
        "rov_compiled_loop_s": _per_call(lambda: rov_loop(rov, nu, tau, dt, n), 1, repeat) / n,
    }


def _closed_loop(quick: bool) -> dict[str, Any]:
    from uvms.scenarios import load_scenario
    from uvms.sim import simulate

    full = load_scenario("line-contact")
    short = dataclasses.replace(full, duration_s=0.5 if quick else 2.0)
    ticks_short = round(short.duration_s / short.plant_dt_s)
    ticks_full = round(full.duration_s / full.plant_dt_s)
    t0 = time.perf_counter()
    simulate(short, engine="compiled")  # compile or load the kernels, outside the timing
    first_call_s = time.perf_counter() - t0
    py = []
    for _ in range(1 if quick else 3):
        t0 = time.perf_counter()
        simulate(short, engine="python")
        py.append((time.perf_counter() - t0) / ticks_short)
    comp_short, comp_full, kernel = [], [], []
    for _ in range(5 if quick else 15):
        t0 = time.perf_counter()
        simulate(short, engine="compiled")
        comp_short.append((time.perf_counter() - t0) / ticks_short)
        t0 = time.perf_counter()
        r = simulate(full, engine="compiled")
        comp_full.append(time.perf_counter() - t0)
        kernel.append(r.meta["wall_time_s"])
    kernel_full = statistics.median(kernel)
    full_s = statistics.median(comp_full)
    return {
        "step_python_s": statistics.median(py),
        "step_compiled_short_s": statistics.median(comp_short),
        "step_compiled_s": full_s / ticks_full,
        "run_compiled_25s_s": full_s,
        "run_compiled_25s_kernel_s": kernel_full,
        "step_compiled_kernel_s": kernel_full / ticks_full,
        "realtime_factor": full.duration_s / full_s,
        "first_call_in_process_s": first_call_s,
        "python_short_duration_s": short.duration_s,
    }


_FRESH = (
    "import time; t0 = time.perf_counter(); "
    "from uvms.scenarios import load_scenario; from uvms.sim import simulate; "
    "from uvms.kernels.loop import run_ticks; "
    "r = simulate(load_scenario('line-contact'), engine='compiled'); "
    "import json; print(json.dumps({'s': time.perf_counter() - t0, "
    "'hits': sum(run_ticks.stats.cache_hits.values()), "
    "'misses': sum(run_ticks.stats.cache_misses.values())}))"
)


def _fresh_process(env: dict[str, str] | None = None) -> dict[str, Any]:
    p = subprocess.run(
        [sys.executable, "-c", _FRESH], capture_output=True, text=True, check=True, env=env
    )
    return json.loads(p.stdout.strip().splitlines()[-1])


def _fresh_processes() -> list[dict[str, Any]]:
    """Two fresh interpreters, one after the other: import + first full run, cache use."""
    return [_fresh_process(), _fresh_process()]


def _cold_process() -> dict[str, Any]:
    """A fresh interpreter with an empty numba cache (NUMBA_CACHE_DIR): the compile time."""
    with tempfile.TemporaryDirectory() as tmp:
        return _fresh_process({**os.environ, "NUMBA_CACHE_DIR": tmp})


def run_benchmarks(quick: bool = False, fresh: bool = True, sweep: bool = True) -> dict[str, Any]:
    """Every figure (seconds) and the ratios; ``quick`` for fewer repeats, shorter runs.

    fresh: also time fresh processes (cache use); sweep: also time a sweep (its overhead).
    """
    from uvms.bench.contact import contact_vs_thesis
    from uvms.bench.mujoco import mujoco_vs_internal
    from uvms.bench.platforms import platforms_side_by_side
    from uvms.bench.sweep import sweep_overhead
    from uvms.bench.urdf import urdf_vs_closed_form

    res: dict[str, Any] = {
        "machine": {
            "python": platform.python_version(),
            "processor": platform.processor() or platform.machine(),
            "cpus": os.cpu_count(),
        },
        "quick": quick,
    }
    res.update(_kinematics(quick))
    res.update(_rov(quick))
    res.update(_closed_loop(quick))
    res.update(urdf_vs_closed_form(repeat=3 if quick else 9))
    res.update(mujoco_vs_internal(quick))
    res.update(contact_vs_thesis(repeat=3 if quick else 9))
    res.update(platforms_side_by_side(repeat=3 if quick else 9))
    if sweep:
        res.update(sweep_overhead(n_runs=100 if quick else 400, workers=2))
    if fresh:
        res["fresh_processes"] = _fresh_processes()
        if not quick:
            res["cold_process"] = _cold_process()
    pin_s, step_c = res["kin_pinocchio_s"], res["step_compiled_s"]
    res["ratios"] = {
        "kin_numpy_over_compiled_loop": res["kin_numpy_s"] / res["kin_compiled_loop_s"],
        "kin_pinocchio_over_compiled_loop": pin_s / res["kin_compiled_loop_s"],
        "kin_numpy_over_pinocchio": res["kin_numpy_s"] / pin_s,
        "rov_python_over_compiled": res["rov_python_s"] / res["rov_compiled_loop_s"],
        "step_python_over_compiled": res["step_python_s"] / step_c,
        "step_compiled_over_pinocchio_call": step_c / pin_s,
    }
    for key in (
        "urdf_over_closed_form", "urdf_kernel_over_closed_form",
        "sweep_wall_over_runs_compute", "sweep_overhead",
        "sweep_cpu_over_runs_compute", "mujoco_over_internal",
        "contact_over_thesis_step", "hull_cleaning_step_over_line_contact_step",
    ):  # fmt: skip
        if key in res:
            res["ratios"][key] = res[key]
    res["targets"] = {
        "step_at_most_1us": step_c <= 1e-6,
        "step_not_slower_than_pinocchio_call": step_c <= pin_s,
        "realtime_factor_at_least_1000": res["realtime_factor"] >= 1000.0,
        "hull_cleaning_realtime_factor_at_least_1000": (
            res["hull_cleaning_realtime_factor"] >= 1000.0
        ),
    }
    if fresh:
        second = res["fresh_processes"][1]
        res["targets"]["second_process_does_not_compile"] = bool(
            second["misses"] == 0 and second["hits"] > 0
        )
    if "urdf_over_closed_form" in res:
        res["targets"]["urdf_within_1_5x_of_closed_form"] = res["urdf_over_closed_form"] <= 1.5
        res["targets"]["urdf_signals_within_1e-6"] = res["urdf_max_signal_diff"] <= 1e-6
    if "contact_over_thesis_step" in res:
        res["targets"]["contact_step_within_1_5x_of_thesis"] = (
            res["contact_over_thesis_step"] <= 1.5
        )
    if "sweep_overhead" in res:
        res["targets"]["sweep_overhead_at_most_30pct"] = res["sweep_overhead"] <= 0.30
    return res


def _us(x: float) -> str:
    return f"{x * 1e6:10.3f}"


def format_table(r: dict[str, Any]) -> str:
    """The benchmark table (plain text): per-call medians in microseconds with their ratios."""
    pin_s, py_s = r["kin_pinocchio_s"], r["step_python_s"]
    rows = [
        ("kinematics: NumPy (ZebraZero)", r["kin_numpy_s"], None),
        ("kinematics: Pinocchio from Python", pin_s, None),
        ("kinematics: compiled, one call from Python", r["kin_compiled_call_s"], None),
        ("kinematics: compiled, inside a compiled loop", r["kin_compiled_loop_s"], None),
        ("ROV RK4 step: the kernel as Python (JIT off)", r["rov_python_s"], None),
        ("ROV RK4 step: compiled loop", r["rov_compiled_loop_s"], None),
        (f"plant step, Python engine ({r['python_short_duration_s']:g} s run)", py_s, py_s),
        ("plant step, compiled engine (25 s line-contact)", r["step_compiled_s"], py_s),
        ("  of which the tick loop kernel alone", r["step_compiled_kernel_s"], py_s),
    ]
    lines = [
        f"{'what (median per call)':<52}{'us':>10}{'x Pinocchio':>13}{'Python/this':>13}",
        "-" * 88,
    ]
    for name, v, ref in rows:
        vs_py = f"{ref / v:13.1f}" if ref else f"{'':>13}"
        lines.append(f"{name:<52}{_us(v)}{v / pin_s:13.3f}{vs_py}")
    lines.append("-" * 88)
    lines.append(
        f"25 s line-contact on the compiled engine: {r['run_compiled_25s_s'] * 1e3:.1f} ms "
        f"= {r['realtime_factor']:.0f}x faster than real time"
    )
    lines.append(f"ROV step as Python / compiled: {r['ratios']['rov_python_over_compiled']:.0f}x")
    lines.append(
        "plant step (compiled, 25 s line-contact) / one Pinocchio FK+Jacobian call: "
        f"{r['ratios']['step_compiled_over_pinocchio_call']:.3f}"
    )
    if "urdf_over_closed_form" in r:
        lines.append(
            f"URDF arm ({r['urdf_joints']} joints) / closed-form Zebra-Zero, 25 s "
            f"line-contact compiled: {r['urdf_run_s'] * 1e3:.1f} / "
            f"{r['urdf_closed_form_run_s'] * 1e3:.1f} ms = {r['urdf_over_closed_form']:.2f}x "
            f"(tick loop alone {r['urdf_kernel_over_closed_form']:.2f}x; largest signal "
            f"difference {r['urdf_max_signal_diff']:.1e})"
        )
    elif "urdf_skipped" in r:
        lines.append(f"URDF arm: skipped, {r['urdf_skipped']}")
    if "mujoco_realtime_factor" in r:
        lines.append(
            f"{r['mujoco_run_duration_s']:g} s line-contact, real-time factor: MuJoCo plant "
            f"{r['mujoco_realtime_factor']:.2f}x ({r['mujoco_run_s']:.2f} s), internal plant "
            f"{r['mujoco_internal_realtime_factor']:.0f}x ({r['mujoco_internal_run_s'] * 1e3:.1f}"
            f" ms): MuJoCo / internal = {r['mujoco_over_internal']:.0f}x"
        )
    elif "mujoco_skipped" in r:
        lines.append(f"MuJoCo plant: skipped, {r['mujoco_skipped']}")
    if "contact_over_thesis_step" in r:
        lines.append(
            "plant step, 25 s line-contact, coordination contact / thesis (tick loop): "
            f"{r['contact_contact_step_s'] * 1e9:.0f} / {r['contact_thesis_step_s'] * 1e9:.0f} "
            f"ns = {r['contact_over_thesis_step']:.2f}x"
        )
    if "hull_cleaning_realtime_factor" in r:
        lines.append(
            f"32 s hull-cleaning (BlueROV2 Heavy, 8 thrusters, Reach Alpha 5; 6-DOF (3.1)) / "
            f"25 s line-contact, tick loop: {r['hull_cleaning_run_s'] * 1e3:.1f} / "
            f"{r['line_contact_run_s'] * 1e3:.1f} ms = "
            f"{r['hull_cleaning_realtime_factor']:.0f}x / "
            f"{r['line_contact_realtime_factor']:.0f}x real time; per plant step "
            f"{r['hull_cleaning_step_over_line_contact_step']:.2f}x"
        )
    if "sweep_overhead" in r:
        w, n = r["sweep_workers"], r["sweep_runs"]
        lines.append(
            f"sweep: {n} runs of 25 s line-contact on {w} workers in {r['sweep_wall_s']:.2f} s "
            f"= {r['sweep_wall_per_run_s'] * 1e3:.1f} ms per run against "
            f"{r['sweep_single_run_s'] * 1e3:.1f} ms for one run alone: wall / (runs x run) = "
            f"{r['sweep_wall_over_runs_compute']:.3f} (1/{w} at best), overhead "
            f"{r['sweep_overhead']:+.0%} over a perfect split (fixed "
            f"{r['sweep_fixed_s']:.2f} s; a run in a worker "
            f"{r['sweep_per_run_in_worker_s'] * 1e3:.1f} ms; CPU time / (runs x run's CPU) "
            f"{r['sweep_cpu_over_runs_compute']:.2f})"
        )
    lines.append(
        f"first compiled run in this process (compile or cache load): "
        f"{r['first_call_in_process_s']:.2f} s"
    )
    for i, f in enumerate(r.get("fresh_processes", ())):
        lines.append(
            f"fresh process {i + 1}: import + first 25 s run {f['s']:.2f} s, "
            f"cache hits {f['hits']}, compilations {f['misses']}"
        )
    if "cold_process" in r:
        c = r["cold_process"]
        lines.append(
            f"fresh process, empty numba cache: {c['s']:.2f} s (compiles {c['misses']} entry)"
        )
    for k, ok in r["targets"].items():
        lines.append(f"target {k}: {'met' if ok else 'NOT met'}")
    return "\n".join(lines)


def write_json(r: dict[str, Any], path: str | os.PathLike[str]) -> Path:
    """Write the figures as JSON (written whole, then renamed)."""
    return write_text_atomic(path, json.dumps(r, indent=2, sort_keys=True) + "\n")
