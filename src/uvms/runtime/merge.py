"""The ``up`` supervisor's log: the three nodes' rows joined on the plant tick.

The plant writes one row per arm period (the state it published); the arm writes one row per
command, keyed by the tick of the state it used; the vehicle one per controller update.
Joined, each row holds the state at tick k, the arm's outputs computed from it, and the
vehicle's last outputs (held between updates, as in :func:`uvms.sim.simulate`). Rows an arm
never answered (it was dead or late) have NaN in its columns.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from uvms.atomic import write_text_atomic
from uvms.control.ticks import kinematics as kinematics_at
from uvms.kernels import records
from uvms.kernels.kinematics import Kinematics
from uvms.runtime import strict_json
from uvms.runtime.recorder import read_rows
from uvms.runtime.setup import RunSetup
from uvms.sim.result import SIGNALS, Result

__all__ = ["merge_rows", "merge_faults", "merge_timing"]


def _cols(names, data):
    return {n: data[:, i] for i, n in enumerate(names)}


def merge_rows(nodes_dir: Path, setup: RunSetup, complete: bool, stop_reason: str) -> Result:
    """A :class:`Result` with the columns of ``uvms run`` from ``nodes_dir/{plant,arm,vehicle}``."""
    got = {n: read_rows(nodes_dir / n, "rows") for n in ("plant", "arm", "vehicle")}
    if got["plant"] is None:
        raise RuntimeError(f"{nodes_dir}/plant: no rows written")
    plant = _cols(*got["plant"])
    ticks = plant["tick"].astype(np.int64)
    n = ticks.size
    names = tuple(SIGNALS)
    data = np.full((n, len(names)), np.nan)
    col = {name: i for i, name in enumerate(names)}
    data[:, col["t"]] = ticks * setup.dt
    for name, v in plant.items():
        if name in col:
            data[:, col[name]] = v
    if got["arm"] is not None and got["arm"][1].size:
        arm = _cols(*got["arm"])
        at = arm["tick"].astype(np.int64)
        order = np.argsort(at, kind="stable")
        at_sorted = at[order]
        i = np.searchsorted(at_sorted, ticks, side="right") - 1
        hit = (i >= 0) & (at_sorted[np.clip(i, 0, None)] == ticks)
        for name, v in arm.items():
            if name in col:
                data[hit, col[name]] = v[order][i[hit]]
        lim = np.zeros(n)
        lim[hit] = arm["arm_limited"][order][i[hit]]
        data[:, col["joint_limited"]] = np.maximum(plant["plant_limited"], lim)
    else:
        data[:, col["joint_limited"]] = plant["plant_limited"]
    if got["vehicle"] is not None and got["vehicle"][1].size:
        veh = _cols(*got["vehicle"])
        vt = veh["tick"].astype(np.int64)
        i = np.searchsorted(vt, ticks, side="right") - 1
        ok = i >= 0
        for name, v in veh.items():
            if name in col:
                data[ok, col[name]] = v[i[ok]]
    p = records.one(setup.params.p)  # the run's parameters: |det J_p| at each row's q (6.3)
    kin, z3 = records.one(records.record(Kinematics())), np.zeros(3)
    q = np.ascontiguousarray(data[:, col["q1"] : col["q1"] + setup.arm.n])
    for r in range(n):
        kinematics_at(kin, p, q[r], z3)
        data[r, col["manipulability"]] = kin[0]["w"]
    data[:, col["dls_active"]] = np.nan_to_num(data[:, col["dls_active"]])
    meta = {
        "q_star_deg": np.degrees(setup.q_star).tolist(),
        "x_e0_w": setup.x_e0_w.tolist(),
        "w_star": float(p[0]["d"]["w_star"]),
        "plant_ticks": int(ticks[-1]) if n else 0,
        "arm_rows_missing": int(n - np.isfinite(data[:, col["u1"]]).sum()),
    }
    return Result(setup.scenario, data, names, meta, complete=complete, stop_reason=stop_reason)


def merge_faults(nodes_dir: Path, out: Path) -> list[dict]:
    """All nodes' fault lines, in time order, to ``out`` (faults.jsonl); returns them."""
    events = []
    for node in ("plant", "arm", "vehicle"):
        p = nodes_dir / node / "faults.jsonl"
        if p.exists():
            for line in p.read_text(encoding="utf-8").splitlines():
                try:
                    events.append(json.loads(line))
                except json.JSONDecodeError:  # a line cut by a kill
                    pass
    events.sort(key=lambda e: e["wall_ns"])
    write_text_atomic(out, "".join(json.dumps(e) + "\n" for e in events))
    return events


def merge_timing(nodes_dir: Path, out: Path, pids: dict[str, int], exits: dict) -> dict:
    """Per node: pid, period_mean_s, jitter_p50_s, jitter_p99_s, overruns, compute_p50_s,
    compute_p99_s (and more), to ``out`` as strict JSON (a figure without samples: null)."""
    timing = {}
    for node, pid in pids.items():
        p = nodes_dir / node / "timing.json"
        d = json.loads(p.read_text()) if p.exists() else {"node": node, "pid": pid,
                                                             "period_mean_s": None,
                                                             "jitter_p50_s": None,
                                                             "jitter_p99_s": None,
                                                             "compute_p50_s": None,
                                                             "compute_p99_s": None,
                                                             "overruns": None}  # fmt: skip
        d["pid"] = pid
        d["exit"] = exits.get(node)
        timing[node] = d
    timing = strict_json.strict(timing)
    write_text_atomic(out, strict_json.dumps(timing))
    return timing
