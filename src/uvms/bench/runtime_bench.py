"""``uvms bench --runtime``: the networked runtime's deadlines, measured (not asserted).

For each transport (zenoh, udp), arm period (7 ms, the thesis's; 1 ms, a modern arm's) and load
(idle; two CPU-bound processes beside the nodes) it runs ``uvms up line-contact`` for
``duration_s`` (60 s by default) and reports, per case: the arm's jitter p50 / p99 / max, its
overruns, its compute p50 / p99 (wall and the thread's CPU time), the plant's jitter p99 and
overrun fraction, what the OS granted (``realtime``), whether the run was complete and why not,
and each target of docs/runtime.md met or not:

- arm compute p99 <= 50 us;
- arm jitter p99 <= 0.5 ms idle, <= 2 ms under load;
- plant overruns < 0.1 % under load.

The machine and its load decide these figures: the result records the CPU count and the load
average before each case, and the run directories stay under ``--runtime-dir`` for a look.
Beside each case runs :mod:`uvms.bench.latency_probe`, an unrelated process at a higher
real-time priority than the nodes: its gaps (``machine``) are the machine's, not the nodes';
and ``plant_stalls`` counts the plant's stalls (runs of ticks 5 ms late or more, from its
``ticks.npz``) and how many of them fall in one of the probe's gaps. Before the cases,
:mod:`uvms.bench.sleep_penalty` times a workload that is not the project's after a sleep
and back to back (``sleep_penalty``).
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

__all__ = ["CASES", "run_runtime_bench", "format_runtime_table", "TARGETS"]

CASES = [(t, p, load) for load in (False, True) for t in ("udp", "zenoh") for p in (0.007, 0.001)]
TARGETS = {"arm_compute_p99_s": 50e-6, "arm_jitter_p99_idle_s": 0.5e-3,
           "arm_jitter_p99_load_s": 2e-3, "plant_overrun_fraction_load": 1e-3}  # fmt: skip


def _burners(n: int) -> list[subprocess.Popen]:
    """n CPU-bound processes (a busy loop each), at the default priority."""
    return [subprocess.Popen([sys.executable, "-I", "-c", "while True: pass"])
            for _ in range(n)]  # fmt: skip


def _stop(procs: list[subprocess.Popen]) -> None:
    for p in procs:
        p.kill()
        p.wait()


def _probe(path: Path) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-I", "-m", "uvms.bench.latency_probe", str(path)])


def _machine(probe: subprocess.Popen, path: Path) -> dict | None:
    """Stop the probe (SIGTERM: it writes its file) and summarise it; None if it failed."""
    from uvms.bench.latency_probe import summarise

    probe.terminate()
    try:
        probe.wait(timeout=10)
    except subprocess.TimeoutExpired:
        probe.kill()
        probe.wait()
    return summarise(path) if probe.returncode == 0 and path.exists() else None


def _plant_stalls(run_dir: Path, probe_file: Path) -> dict | None:
    """The plant's stalls and the probe's gaps side by side
    (:func:`uvms.bench.latency_probe.coincidences`), or None without both files."""
    from uvms.bench.latency_probe import coincidences

    f = run_dir / "nodes" / "plant" / "ticks.npz"
    return coincidences(probe_file, f) if f.exists() and probe_file.exists() else None


def _case(out: Path, transport: str, period_s: float, load: bool, duration_s: float,
          settings: dict) -> dict[str, Any]:  # fmt: skip
    from uvms.runtime.supervisor import run_up
    from uvms.scenarios import load_scenario_with_overrides

    s = load_scenario_with_overrides(
        "line-contact", [f"duration_s={duration_s}", f"arm.period_s={period_s}"]
    )
    load_avg = os.getloadavg()[0]
    probe_file = out.with_name(out.name + "-probe.npz")
    probe = _probe(probe_file)
    burners = _burners(2) if load else []
    try:
        up = run_up(s, out, transport, "uvms bench --runtime", settings)
    finally:
        _stop(burners)
        machine = _machine(probe, probe_file)
    arm, plant = up.timing["arm"], up.timing["plant"]
    ticks = plant.get("ticks") or 0
    frac = (plant.get("overruns") or 0) / ticks if ticks else None
    r = {
        "transport": transport, "period_s": period_s, "load": load,
        "load_average_before": load_avg, "complete": up.complete, "reason": up.reason,
        "arm": {k: arm.get(k) for k in (
            "period_mean_s", "jitter_p50_s", "jitter_p99_s", "jitter_max_s", "overruns",
            "iterations", "compute_p50_s", "compute_p99_s", "compute_cpu_p99_s", "realtime")},
        "plant": {k: plant.get(k) for k in ("jitter_p99_s", "jitter_max_s", "overruns", "ticks",
                                            "rephases", "compute_p99_s")},
        "plant_overrun_fraction": frac,
        "plant_stalls": _plant_stalls(out, probe_file),
        "machine": machine,
        "force_settled_n": _settled(up.result),
    }  # fmt: skip
    jit_target = TARGETS["arm_jitter_p99_load_s" if load else "arm_jitter_p99_idle_s"]
    met = {
        "arm_compute_p99": _le(arm.get("compute_p99_s"), TARGETS["arm_compute_p99_s"]),
        "arm_jitter_p99": _le(arm.get("jitter_p99_s"), jit_target),
    }
    if load:
        met["plant_overruns"] = _le(frac, TARGETS["plant_overrun_fraction_load"], strict=True)
    r["targets_met"] = met
    return r


def _le(x, limit: float, strict: bool = False) -> bool | None:
    if x is None:
        return None
    return x < limit if strict else x <= limit


def _settled(result) -> float | None:
    import numpy as np

    t, f = result.t, result["force_z"]
    sel = t >= t[-1] - 4.0 if t.size else t > 0
    v = float(np.nanmean(f[sel])) if sel.any() else float("nan")
    return v if np.isfinite(v) else None


def run_runtime_bench(duration_s: float = 60.0, out_dir: str | os.PathLike[str] = "runtime-bench",
                      cases=None, settings: dict | None = None) -> dict[str, Any]:  # fmt: skip
    """Run every case (``cases``: (transport, period_s, load) tuples; default :data:`CASES`)
    for ``duration_s`` each; run directories under ``out_dir``. ``settings``: RuntimeConfig
    fields for every case (e.g. ``{"cpus": {...}}``)."""
    base = Path(out_dir)
    base.mkdir(parents=True, exist_ok=True)
    from uvms.bench.sleep_penalty import measure

    res: dict[str, Any] = {"cpus": os.cpu_count(), "duration_s": duration_s,
                           "settings": settings or {}, "targets": TARGETS,
                           "sleep_penalty": measure(), "cases": []}  # fmt: skip
    for transport, period_s, load in cases or CASES:
        name = f"{transport}-{period_s * 1e3:g}ms-{'load' if load else 'idle'}"
        t0 = time.monotonic()
        r = _case(base / name, transport, period_s, load, duration_s, dict(settings or {}))
        r["name"], r["wall_s"] = name, time.monotonic() - t0
        res["cases"].append(r)
    return res


def _ms(x) -> str:
    return "    -" if x is None else f"{x * 1e3:6.3f}"


def _us(x) -> str:
    return "    -" if x is None else f"{x * 1e6:6.1f}"


def format_runtime_table(r: dict[str, Any]) -> str:
    """The table of :func:`run_runtime_bench`'s result."""
    lines = [
        f"runtime deadlines: {r['duration_s']:g} s per case, {r['cpus']} CPUs, "
        f"settings {r['settings'] or 'defaults'}",
        "case                 load-avg  arm jitter p50/p99/max ms   overruns  compute p50/p99 "
        "(cpu p99) us  plant p99 ms  plant overruns  complete  targets",
    ]
    for c in r["cases"]:
        a, p = c["arm"], c["plant"]
        frac = c["plant_overrun_fraction"]
        met = ", ".join(f"{k} {'ok' if v else 'MISSED' if v is not None else '-'}"
                        for k, v in c["targets_met"].items())  # fmt: skip
        lines.append(
            f"{c['name']:20s} {c['load_average_before']:6.2f}  {_ms(a['jitter_p50_s'])} "
            f"{_ms(a['jitter_p99_s'])} {_ms(a['jitter_max_s'])}  {a['overruns']!s:>5}/"
            f"{a['iterations']!s:<6} {_us(a['compute_p50_s'])} {_us(a['compute_p99_s'])} "
            f"({_us(a['compute_cpu_p99_s'])})  {_ms(p['jitter_p99_s'])}     "
            f"{'-' if frac is None else f'{frac:.3%}':>8}     {c['complete']!s:5}     {met}"
        )
        if not c["complete"]:
            lines.append(f"{'':20s} not complete: {c['reason']}")
        m, st = c.get("machine"), c.get("plant_stalls")
        if m and m["wakeups"] and st:
            lines.append(
                f"{'':20s} plant stalls >= 5 ms: {st['stalls']}, {st['stalls_in_a_gap']} of them "
                f"in a gap of the machine probe (SCHED_FIFO {m['sched_fifo'] or 'refused'}: "
                f"{m['gaps']} gaps >= 5 ms, max {m['lateness_max_s'] * 1e3:.1f} ms)"
            )
    sp = r.get("sleep_penalty")
    if sp:
        lines.append(
            f"the machine after a {sp['sleep_s'] * 1e3:g} ms sleep (a workload not ours): "
            f"p50 {_us(sp['slept_p50_s']).strip()} us against {_us(sp['hot_p50_s']).strip()} us "
            f"back to back (x{sp['ratio_p50']:.2f}), CPU time "
            f"{_us(sp['slept_cpu_p50_s']).strip()} against {_us(sp['hot_cpu_p50_s']).strip()} us"
        )
    rt = next((c["arm"]["realtime"] for c in r["cases"] if c["arm"].get("realtime")), None)
    if rt is not None:
        lines.append(f"granted to the arm: {rt}")
    return "\n".join(lines)
