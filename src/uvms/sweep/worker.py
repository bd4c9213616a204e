"""One run of a sweep, as a worker process (local pool or Dask) executes it.

The payload is small and picklable: the base scenario's TOML text, the run's ``KEY=VALUE``
overrides, the engine and, with ``--keep-signals``, the directory for its ``signals.csv``.
The answer is a small dict of metrics: the run's :class:`~uvms.sim.Result` never leaves the
worker.
"""

from __future__ import annotations

import inspect
import os
import socket
import time
import tomllib
from pathlib import Path
from typing import Any

__all__ = ["init_worker", "run_payload", "simulate_kwargs", "engines_supported"]


def init_worker() -> None:
    """Pool initializer: import the simulator (Pinocchio, SciPy, ...) once per process."""
    import uvms.sim  # noqa: F401
    import uvms.sweep.metrics  # noqa: F401


def engines_supported() -> bool:
    """True when :func:`uvms.simulate` takes an ``engine`` argument."""
    import uvms

    try:
        return "engine" in inspect.signature(uvms.simulate).parameters
    except (TypeError, ValueError):
        return False


def simulate_kwargs(engine: str | None) -> dict[str, str]:
    """The keyword arguments that pass ``engine`` to :func:`uvms.simulate`, where it takes one.

    Without an engine argument only the Python engine exists: "auto" and "python" run it,
    "compiled" raises ``ValueError``.
    """
    if engine is None:
        return {}
    if engines_supported():
        return {"engine": engine}
    if engine == "compiled":
        raise ValueError(
            "--engine compiled: this uvms has no compiled engine (uvms.simulate "
            "takes no engine argument); use --engine python or auto"
        )
    return {}


def _one_line(exc: BaseException) -> str:
    return f"{type(exc).__name__}: " + " ".join(str(exc).split())


def run_payload(payload: dict[str, Any]) -> dict[str, Any]:
    """Run one sweep run; never raises for a failure of the run itself.

    payload: ``run_id``, ``scenario_toml``, ``overrides`` (list of str), ``engine`` (str or
    None), ``signals_dir`` (str or None: write ``signals.csv`` there). Returns ``run_id``,
    ``status`` ("ok", "unstable" or "failed"), ``error`` (one line), ``metrics`` (dict, empty
    when failed), ``wall_s`` and ``worker`` ("host:pid").
    """
    import uvms
    from uvms.scenarios import apply_overrides, scenario_from_dict
    from uvms.sweep.metrics import compute_metrics, run_status

    t0 = time.perf_counter()
    answer: dict[str, Any] = {
        "run_id": payload["run_id"],
        "status": "failed",
        "error": "",
        "metrics": {},
        "worker": f"{socket.gethostname()}:{os.getpid()}",
    }
    try:
        d = apply_overrides(tomllib.loads(payload["scenario_toml"]), payload["overrides"])
        scenario = scenario_from_dict(d, f"run {payload['run_id']}")
        result = uvms.simulate(scenario, **simulate_kwargs(payload.get("engine")))
        answer["status"], answer["error"] = run_status(result)
        answer["metrics"] = compute_metrics(result)
        if payload.get("signals_dir"):
            run_dir = Path(payload["signals_dir"])
            run_dir.mkdir(parents=True, exist_ok=True)
            result.to_csv(run_dir / "signals.csv")
    except Exception as exc:  # one run's failure is data; the sweep goes on
        answer["status"], answer["error"] = "failed", _one_line(exc)
    answer["wall_s"] = time.perf_counter() - t0
    return answer
