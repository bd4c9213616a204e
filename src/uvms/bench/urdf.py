"""A 6-joint URDF arm in the compiled loop against the closed-form Zebra-Zero, in one run.

The arm is the package's own ``zebra_zero.urdf`` through :func:`uvms.arms.urdf.from_urdf`
(the generic serial-chain kernel), the baseline the closed form of appendix D: the same 25 s
``line-contact`` run, ``engine="compiled"``, timed alternately so that both see the same load.
``urdf_over_closed_form`` is the ratio of the median ``simulate()`` times (target: at most
1.5), ``urdf_kernel_over_closed_form`` that of the tick loop alone (``meta["wall_time_s"]``,
without building the parameters and the result); ``urdf_max_signal_diff`` the largest
difference of a logged signal between the two (SI units; the issue asks 1e-6), a check that
the URDF run did the same work.

Where the compiled engine does not take a URDF arm yet, the case is skipped: ``urdf_skipped``
holds the reason (the engine's own message) and no figure is given.
"""

from __future__ import annotations

import statistics
import time
from typing import Any

import numpy as np

__all__ = ["urdf_vs_closed_form"]


def urdf_vs_closed_form(repeat: int = 9) -> dict[str, Any]:
    """The figures above (``repeat`` timed runs of each arm), or ``urdf_skipped``."""
    from uvms.arms.urdf import from_urdf, zebra_zero_urdf_path
    from uvms.scenarios import load_scenario
    from uvms.sim import simulate

    scenario = load_scenario("line-contact")
    arm = from_urdf(zebra_zero_urdf_path(), "base_link", "tool_link", "wrist_link")
    try:
        r_urdf = simulate(scenario, arm=arm, engine="compiled")  # compiles or loads it
    except (ValueError, NotImplementedError, TypeError) as exc:
        return {"urdf_skipped": f"the compiled engine does not run a URDF arm yet: {exc}"}
    r_closed = simulate(scenario, engine="compiled")
    a, b = np.asarray(r_urdf.data), np.asarray(r_closed.data)
    diff = np.abs(a - b) if a.shape == b.shape else np.array([np.inf])
    t_urdf, t_closed, k_urdf, k_closed = [], [], [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = simulate(scenario, engine="compiled")
        t_closed.append(time.perf_counter() - t0)
        k_closed.append(r.meta["wall_time_s"])
        t0 = time.perf_counter()
        r = simulate(scenario, arm=arm, engine="compiled")
        t_urdf.append(time.perf_counter() - t0)
        k_urdf.append(r.meta["wall_time_s"])
    urdf_s, closed_s = statistics.median(t_urdf), statistics.median(t_closed)
    kernel_urdf_s, kernel_closed_s = statistics.median(k_urdf), statistics.median(k_closed)
    return {
        "urdf_run_s": urdf_s,
        "urdf_closed_form_run_s": closed_s,
        "urdf_over_closed_form": urdf_s / closed_s,
        "urdf_kernel_s": kernel_urdf_s,
        "urdf_closed_form_kernel_s": kernel_closed_s,
        "urdf_kernel_over_closed_form": kernel_urdf_s / kernel_closed_s,
        "urdf_max_signal_diff": float(np.nanmax(diff)) if diff.size else float("nan"),
        "urdf_joints": int(arm.n),
    }
