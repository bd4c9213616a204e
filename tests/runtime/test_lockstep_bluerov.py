"""The three nodes in lock step (one in-memory bus, one fake clock) on hull-cleaning, the
BlueROV2 Heavy on thrusters with the 4-joint Reach Alpha 5: the in-process run
(:func:`uvms.sim.simulate`) split across the nodes, the commands used
``command_delay_ticks`` (4 ms) later. Over 2 s (the tool reaches the wall under the force
loop, the force ramps to 20 N) the runs agree to the tolerances below."""

from __future__ import annotations

import numpy as np
import pytest
from runtime_support import rt_config
from test_lockstep import _lockstep

from uvms.runtime.merge import merge_rows
from uvms.runtime.setup import build_setup
from uvms.scenarios import load_scenario_with_overrides
from uvms.sim import SIGNALS, simulate


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    setup = build_setup(load_scenario_with_overrides("hull-cleaning", ["duration_s=2"]))
    out = tmp_path_factory.mktemp("hull")
    nodes = _lockstep(setup, rt_config(), out)
    return setup, nodes, merge_rows(out, setup, True, ""), simulate(setup.scenario)


def test_the_nodes_run_the_platform_of_the_scenario(runs):
    setup, nodes, _, _ = runs
    assert setup.arm.n == 4 and setup.scenario.rov.actuation == "thrusters"
    assert nodes["plant"].late_commands == 0
    assert nodes["plant"].veh_applied > 0 and nodes["plant"].arm_applied > 0
    assert not [e for n in nodes.values() for e in n.faults.events if e["active"]]


def test_lockstep_hull_cleaning_follows_the_in_process_run(runs):
    _, _, got, ref = runs
    assert got.names == tuple(SIGNALS) == ref.names
    assert got.data.shape == ref.data.shape
    assert np.array_equal(got.t, ref.t)
    assert np.isnan(got["u1"]).sum() == 0

    def dmax(*cols):
        return float(np.max(np.abs(got.columns(*cols) - ref.columns(*cols))))

    # the commands act 4 ms later than in-process (the arm's and the thrusters'): measured
    # here 0.28 N, 0.18 mm, 0.38 mm, 3e-3 rad, 0.014 at most; the bounds about twice that
    assert dmax("force_x", "force_y", "force_z") < 0.5
    assert abs(np.mean(got["force_z"][got.t >= 1.0] - ref["force_z"][ref.t >= 1.0])) < 0.02
    assert dmax("ee_x", "ee_y", "ee_z") < 5e-4
    assert dmax("veh_x", "veh_y", "veh_z") < 1e-3
    assert dmax("veh_yaw") < 1e-4
    assert dmax("q1", "q2", "q3", "q4") < 6e-3
    assert dmax("thr_1", "thr_2", "thr_3", "thr_4", "thr_5", "thr_6", "thr_7", "thr_8") < 0.03
    # a 4-joint arm logs q5, q6, u5, u6 as 0, as in-process
    assert np.all(got.columns("q5", "q6", "u5", "u6") == 0.0)
    assert np.allclose(got["manipulability"], ref["manipulability"], rtol=0.05)
