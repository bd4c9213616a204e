"""Force safety: the protective stop above arm.force_limit_n, non-finite sensor frames held
then a fault, and a low-pass filter that never keeps a non-finite value."""

import numpy as np
import pytest

from uvms.arms import zebra_zero
from uvms.contact import sensor_init, sensor_step
from uvms.control import ArmController, ArmInputs
from uvms.faults import Fault
from uvms.frames import pose_in_world, zenom_mounting
from uvms.scenarios import load_scenario_with_overrides
from uvms.scenarios.schema import ArmSpec, Gains, SensorSpec
from uvms.sim import simulate
from uvms.tasks import Reference

ARM = zebra_zero()
Q_STAR = np.radians([0.0, 45.0, -180.0, 180.0, -45.0, 90.0])
PUSH = ["duration_s=1.2", "pushes.0.t_start_s=0.3", "pushes.0.duration_s=2"]
PUSH += ["pushes.0.rise_s=0.5", "pushes.0.force_n=[-240,180,0]"]  # 300 N at full


@pytest.mark.parametrize("engine", ["python", "auto"])
def test_a_force_above_the_limit_stops_the_arm_within_one_arm_period(engine):
    """A push rising to 300 N (regulation, 8.1.1). The same run with the limit out of the way
    shows where the measured force passes 150 N: the stop comes at the first arm tick that
    sees it, so at most one arm period (7 ms) after the crossing; the command there is 0."""
    free = simulate(
        load_scenario_with_overrides("regulation", [*PUSH, "arm.force_limit_n=1e6"]), engine=engine
    )
    r = simulate(load_scenario_with_overrides("regulation", PUSH), engine=engine)
    f_free = np.linalg.norm(free.columns("force_x", "force_y", "force_z"), axis=1)
    assert free.complete and f_free.max() > 200.0
    first = int(np.argmax(f_free > 150.0))  # the first 7 ms row over the limit
    assert not r.complete
    assert r.stop_reason.startswith(f"protective stop at t = {free.t[first]:.3f} s: measured")
    assert "> arm.force_limit_n = 150 N" in r.stop_reason
    assert len(r.t) == first + 1 and f_free[first - 1] <= 150.0  # crossed within one period
    assert np.array_equal(r.data[:first], free.data[:first])  # the same run until then
    assert np.all(r.columns("u1", "u2", "u3", "u4", "u5", "u6")[-1] == 0.0)


def _controllers():
    spec = ArmSpec(
        frame="wrist",
        selection=(0.0, 0.0, 1.0),
        position=Gains((15.0, 15.0, 0.0)),
        force=Gains((0.0, 0.0, -0.05), (0.0, 0.0, 0.1)),
        orientation="open_loop",
    )
    return [_Run(ArmController(ARM, zenom_mounting(), spec, 800.0)) for _ in range(2)]


class _Run:
    """An arm controller and its state carried between steps (the tests' convenience)."""

    def __init__(self, ctl: ArmController) -> None:
        self.ctl, self.state = ctl, ctl.init_state()

    def step(self, inp: ArmInputs):
        self.state, out = self.ctl.step(self.state, inp)
        return out

    def reset(self) -> None:
        self.state = self.ctl.init_state()


def _inputs(wrench):
    T0 = pose_in_world(ARM.fk(Q_STAR), np.zeros(3), zenom_mounting())
    ref = Reference(T0[:3, 3] + [0.0, 0.01, 0.0], np.zeros(3), T0[:3, :3], np.zeros(3))
    return ArmInputs(Q_STAR, np.zeros(3), np.zeros(3), np.asarray(wrench, float), ref, 10.0)


GOOD = np.array([0.3, -0.2, -9.0, 0.01, 0.02, 0.0])
BAD_FRAMES = [
    np.full(6, np.nan),
    np.array([np.nan, 0, 0, 0, 0, 0]),
    np.array([0, 0, np.inf, 0, 0, 0]),
    np.array([0, 0, 0, 0, 0, -np.inf]),
]


def test_non_finite_frames_are_replaced_by_the_last_good_one_then_a_fault():
    """Up to arm.sensor_max_bad_frames = 3 in a row: the controller acts exactly as if the
    last good frame had come again. The 4th in a row is a fault: zero command, latched."""
    ctl, twin = _controllers()
    for c in (ctl, twin):
        c.step(_inputs(GOOD))
    for bad in BAD_FRAMES[:3]:
        out, expected = ctl.step(_inputs(bad)), twin.step(_inputs(GOOD))
        assert out.wrench_held and not out.fault
        assert np.array_equal(out.u, expected.u)
        assert np.array_equal(out.e_f_r, expected.e_f_r, equal_nan=True)
        assert np.array_equal(out.e_x_r, expected.e_x_r)
    out = ctl.step(_inputs(BAD_FRAMES[3]))
    assert out.fault is Fault.SENSOR and out.fault_value == 4.0  # 4 non-finite in a row
    assert np.all(out.u == 0.0)
    assert ctl.step(_inputs(GOOD)).fault == out.fault  # latched until reset
    ctl.reset()
    assert not ctl.step(_inputs(GOOD)).fault


def test_a_good_frame_between_bad_ones_resets_the_count():
    (ctl, _) = _controllers()
    for _ in range(5):
        for bad in BAD_FRAMES[:3]:
            assert not ctl.step(_inputs(bad)).fault
        assert not ctl.step(_inputs(GOOD)).wrench_held


def test_non_finite_frames_in_a_simulated_run_stop_it_at_once(monkeypatch):
    """The simulated plant's sensor made to report NaN from t = 0.5 s (the sensor kernel
    replaced, in the Python engine, by one that does). The plant's own ROV emulation feeds on
    the measured wrench (4.51), so the simulator cannot hold frames as the controller does:
    the run stops at that plant step, naming the measured wrench, and no NaN reaches the log
    or the joints."""
    import uvms.kernels.plant as plant_kernels
    from uvms.kernels.sensor import sensor_step

    real = sensor_step.py_func

    def failing(ss, sp, limit, a, w, t, noise):
        real(ss, sp, limit, a, w, t, noise)
        if t >= 0.5:
            for j in range(6):
                ss.out[j] = np.nan

    monkeypatch.setattr(plant_kernels, "sensor_step", failing)
    r = simulate(load_scenario_with_overrides("line-contact", ["duration_s=1"]), engine="python")
    assert r.stop_reason == "unstable at t = 0.500 s: measured wrench is not finite (nan)"
    assert r.t[-1] < 0.5 and np.all(np.isfinite(r.data[:, :24]))


@pytest.mark.parametrize(
    "params",
    [
        SensorSpec(bias=np.full(6, 1e308), time_constant_s=0.002),
        SensorSpec(bias=np.full(6, 1e308)),
        SensorSpec(noise_std=np.full(6, 1e308), time_constant_s=0.002, seed=3),
    ],
    ids=["filter-overflow", "no-filter-overflow", "noise-overflow"],
)
def test_the_filter_never_keeps_a_non_finite_value(params):
    """A finite input that overflows the filter (1e308 + bias 1e308) is rejected like a NaN:
    the filter state stays finite and a later ordinary input reads normally."""
    state = sensor_init(params, 0.0, np.full(6, -1e308))  # y = 0: finite to begin with
    for k in range(1, 20):
        reading, state = sensor_step(params, state, np.full(6, 1e308), k / 8000)
        assert np.all(np.isfinite(state.y)) and np.all(np.isfinite(reading.wrench))
    assert reading.rejected or np.all(np.isfinite(reading.wrench))
    reading, state = sensor_step(params, state, np.full(6, -1e308), 1.0)
    assert np.all(np.isfinite(reading.wrench)) and np.all(np.isfinite(state.y))
