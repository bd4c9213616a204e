"""The compiled loop's time on a URDF arm against the closed form (not a pytest test).

Usage: ``python tests/sim/urdf_speed.py [N] [SCENARIO]``: the scenario (default line-contact,
25 s) run N times (default 30) each on the closed-form Zebra-Zero and on the package's
zebra_zero.urdf, interleaved in one process; prints the best ``run_ticks`` time of each (the
loop alone, ``Result.meta["wall_time_s"]``), the best ``simulate()`` call and the ratios.
"""

import dataclasses
import sys
import time

from uvms.arms.urdf import zebra_zero_urdf_path
from uvms.scenarios import load_scenario
from uvms.sim import simulate

n = int(sys.argv[1]) if len(sys.argv) > 1 else 30
s = load_scenario(sys.argv[2] if len(sys.argv) > 2 else "line-contact")
links = {"base_link": "base_link", "tip_link": "tool_link", "wrist_link": "wrist_link"}
arm = dataclasses.replace(s.arm, urdf=str(zebra_zero_urdf_path()), **links)
cases = {"closed": s, "urdf": dataclasses.replace(s, arm=arm)}
best = {k: [float("inf"), float("inf")] for k in cases}
for sc in cases.values():
    simulate(sc)  # compile (or load the cache)
for _ in range(n):
    for key, sc in cases.items():
        t0 = time.perf_counter()
        r = simulate(sc)
        call = time.perf_counter() - t0
        best[key][0] = min(best[key][0], r.meta["wall_time_s"])
        best[key][1] = min(best[key][1], call)
for key, (loop, call) in best.items():
    print(f"{key:7s} run_ticks {loop * 1e3:7.2f} ms   simulate() {call * 1e3:7.2f} ms")
print(
    f"ratio urdf / closed: run_ticks {best['urdf'][0] / best['closed'][0]:.3f}, "
    f"simulate() {best['urdf'][1] / best['closed'][1]:.3f}"
)
