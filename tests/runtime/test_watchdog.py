"""The command watchdog's tick rules (the force samples' health is the kernels':
tests/runtime/test_arm_node.py)."""

from __future__ import annotations

import numpy as np

from uvms.runtime.watchdog import CommandWatchdog

P = 7  # period in ticks


def test_hold_three_periods_ramp_from_the_fourth_latch_at_twenty():
    wd = CommandWatchdog(2, P, hold=3, latch=20, ramp=3 * P, start_tick=0)
    u = np.array([1.0, -2.0])
    assert wd.command(0, u) == []
    for j in range(1, 4 * P):  # up to 3 whole periods missing: held, no fault
        out, ch = wd.output(j)
        assert np.array_equal(out, u) and ch == [], j
    out, ch = wd.output(4 * P)  # the 4th period missing
    assert ch == [("timeout", True)]
    assert np.allclose(out, u * (1 - 1 / (3 * P)))
    prev = out
    for j in range(4 * P + 1, 7 * P + 2):  # linear ramp, monotone, reaches zero and stays
        out, ch = wd.output(j)
        assert ch == [] and np.all(np.abs(out) <= np.abs(prev) + 1e-15)
        prev = out
    assert np.array_equal(prev, np.zeros(2))
    out, ch = wd.output(20 * P - 1)
    assert ch == []
    out, ch = wd.output(20 * P)
    assert ch == [("latch", True)] and not out.any()
    assert wd.command(20 * P + 1, u) == [] and wd.refused == 1  # refused while latched
    assert not wd.output(20 * P + 2)[0].any()
    assert wd.reset(20 * P + 3, accept_tol=0.5) == [("latch", False), ("timeout", False)]
    # after the reset: refused far from hold (|u| 2 > 0.5), then accepted near it, ramped in
    assert wd.command(20 * P + 4, u) == [] and wd.refused_after_reset == 1
    assert not wd.output(20 * P + 4)[0].any()
    small = u * 0.2
    wd.command(20 * P + 5, small)
    ramp_in = [wd.output(20 * P + 5 + i)[0] for i in range(3 * P + 1)]
    assert np.allclose(ramp_in[0], small / (3 * P))
    assert np.allclose(np.diff([r[0] for r in ramp_in[: 3 * P]]), small[0] / (3 * P))
    assert np.array_equal(ramp_in[3 * P - 1], small) and np.array_equal(ramp_in[-1], small)
    # and later commands pass as they come
    wd.command(20 * P + 5 + 3 * P + 1, u)
    assert np.array_equal(wd.output(20 * P + 5 + 3 * P + 1)[0], u)


def test_the_ramp_of_one_period_reaches_zero_in_the_fourth():
    wd = CommandWatchdog(1, P, hold=3, latch=20, ramp=P)
    wd.command(0, np.ones(1))
    out = [wd.output(j)[0][0] for j in range(4 * P, 5 * P + 1)]
    assert out[0] == 1 - 1 / P and out[P - 1] == 0.0 == out[P]
    assert np.allclose(np.diff(out[:P]), -1 / P)


def test_a_command_before_the_latch_clears_the_timeout():
    wd = CommandWatchdog(1, P, hold=3, latch=20, ramp=0)
    wd.command(0, np.ones(1))
    assert wd.output(4 * P)[1] == [("timeout", True)]
    assert wd.output(4 * P)[0][0] == 0.0  # ramp 0: zero at once
    assert wd.command(5 * P, np.full(1, 3.0)) == [("timeout", False)]
    assert wd.output(5 * P + 1)[0][0] == 3.0


def test_without_latch_it_never_latches():
    wd = CommandWatchdog(3, P, hold=3, latch=None, ramp=0)
    wd.command(0, np.ones(3))
    wd.output(4 * P)
    out, ch = wd.output(1000 * P)
    assert ch == [] and not wd.latched and not out.any()
