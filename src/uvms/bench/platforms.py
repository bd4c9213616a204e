"""The BlueROV2 Heavy + Reach Alpha 5 on the one loop against the thesis's ZENOM, in one run.

The 32 s ``hull-cleaning`` built-in (the full 6-DOF model (3.1) on eight thrusters, a 4-joint
URDF arm, 10 ms control, 1 ms plant steps) and the 25 s ``line-contact`` (the reduced model on
the Nomad, the closed-form Zebra-Zero), both on the compiled engine, interleaved so that the
machine's load falls on both alike: the medians of the tick loop's wall time, its real-time
factor, and the time per plant step of each.
"""

from __future__ import annotations

import statistics

__all__ = ["platforms_side_by_side"]


def platforms_side_by_side(repeat: int = 9) -> dict[str, float]:
    """Figures (s, or a factor) of both runs, ``repeat`` interleaved runs of each."""
    from uvms.scenarios import load_scenario
    from uvms.sim import simulate

    hull, thesis = load_scenario("hull-cleaning"), load_scenario("line-contact")
    simulate(hull), simulate(thesis)  # compile or load the kernels, outside the timing
    h, t = [], []
    for _ in range(repeat):
        h.append(simulate(hull).meta["wall_time_s"])
        t.append(simulate(thesis).meta["wall_time_s"])
    h_s, t_s = statistics.median(h), statistics.median(t)
    h_steps = round(hull.duration_s / hull.plant_dt_s)
    t_steps = round(thesis.duration_s / thesis.plant_dt_s)
    return {
        "hull_cleaning_run_s": h_s,
        "hull_cleaning_realtime_factor": hull.duration_s / h_s,
        "hull_cleaning_step_s": h_s / h_steps,
        "line_contact_run_s": t_s,
        "line_contact_realtime_factor": thesis.duration_s / t_s,
        "hull_cleaning_step_over_line_contact_step": (h_s / h_steps) / (t_s / t_steps),
    }
