"""``uvms up hull-cleaning``: the BlueROV2 Heavy on its thrusters with the 4-joint Reach Alpha 5
as three networked processes (the simulator's kernels in each node: the plant's
``plant_step`` under the thrusters' commands, the vehicle's ``vehicle_step`` and
``allocate_thrusters`` on the full measured pose, the arm's ``arm_step_full`` on it), over
UDP: it runs whole and holds the 20 N of the scenario. ~30 s."""

from __future__ import annotations

import numpy as np
import pytest

from uvms.runtime.supervisor import run_up
from uvms.scenarios import load_scenario_with_overrides

pytestmark = pytest.mark.live  # `uvms up`: three node processes


def test_up_hull_cleaning_holds_20_n(tmp_path):
    s = load_scenario_with_overrides("hull-cleaning", ["duration_s=6"])
    up = run_up(s, tmp_path, "udp")
    r = up.result
    assert r.complete, r.stop_reason
    assert up.exits == {"plant": 0, "arm": 0, "vehicle": 0}
    assert r.t[-1] == pytest.approx(6.0)
    # the arm answered its states; 4 joints: the log's q5, q6, u5, u6 are 0
    assert np.isfinite(r["u1"]).mean() > 0.99
    assert np.all(r["u5"][np.isfinite(r["u5"])] == 0.0)
    # the force ramps to 20 N over 2 s (compression: force_z < 0) and is held from 3 s
    f = r["force_z"][r.t >= 3.0]
    assert np.all(np.abs(f + 20.0) <= 2.0), (f.min(), f.max())
    assert abs(float(np.mean(f)) + 20.0) < 0.2
    # the vehicle held its depth and level on its thrusters
    assert np.all(np.abs(r["veh_z"] + 2.045) < 0.01)
    assert np.any(r["thr_1"] != 0.0)
