"""A run of a scenario on the MuJoCo plant: :func:`simulate_mujoco`, the same controllers and
the same :class:`uvms.sim.Result` (the ``signals.csv`` columns of :mod:`uvms.signals`).

The loop is a Python loop over the plant ticks k (t = k dt) around the compiled loop's own
kernels: at each tick :func:`uvms.kernels.loop.control_tick` (the schedule, and
:func:`uvms.kernels.loop.controller_tick`: the controllers whose period it is, with the
measurement faults, the tool's compensation, the sensor health, the navigation check, the
contact coordination, and the log row of an arm tick), on the measurements of the plant
record alone (MuJoCo's :func:`uvms.mujoco.plant.measure` fills the fields the internal plant's
:func:`uvms.kernels.plant.measure` fills: q, eta, eta_dot, the sensor's reading, the
kinematics computed from them; the controllers read them through
:func:`uvms.kernels.inject.measure_faults`, as on the internal plant); then the plant steps by
dt under the held outputs (``plant="mujoco"``: :class:`uvms.mujoco.plant.MujocoPlant`;
``plant="kernel"``: the internal plant's :func:`uvms.kernels.plant.plant_step`, which makes
this loop reproduce :func:`uvms.sim.simulate` exactly), then
:func:`uvms.kernels.loop.check_step` checks the state's bounds. The start is the plant's own,
then :func:`uvms.kernels.loop.start_controllers` (the internal loop's).

It is a loop that runs a scenario, as :func:`uvms.sim.simulate` (which calls it for
``plant="mujoco"``), so it lives here, above :mod:`uvms.mujoco` (the model and the plant it
steps); nothing in :mod:`uvms.mujoco` imports :mod:`uvms.sim`.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from uvms.arms.base import Arm
from uvms.arms.select import arm_of_scenario
from uvms.faults import Fault, message
from uvms.frames import Mounting, zenom_mounting
from uvms.kernels import loop
from uvms.kernels.jit import entry
from uvms.kernels.plant import plant_step
from uvms.kernels.records import one
from uvms.scenarios.schema import Scenario
from uvms.signals import SIGNALS
from uvms.sim.engine import resolve_engine
from uvms.sim.params import build_params
from uvms.sim.result import Result

__all__ = [
    "PLANTS", "control_tick", "start_controllers", "kernel_start", "kernel_step", "check",
    "simulate_mujoco",
]

PLANTS = ("mujoco", "kernel")


@entry
def control_tick(st_a, p_a, log, k):
    """Plant tick k's controllers on st_a[0] (:func:`uvms.kernels.loop.control_tick`, the
    compiled loop's own kernel); True when the run is over at k."""
    return loop.control_tick(st_a[0], p_a[0], k, log)


@entry
def check(st_a, p_a, k):
    """After the plant step to tick k: True (the run stopped, DIVERGED) when a checked
    quantity left its bound (:func:`uvms.kernels.loop.check_step`)."""
    return loop.check_step(st_a[0], p_a[0], k)


@entry
def start_controllers(st_a, p_a):
    """The controllers' start on the measured plant
    (:func:`uvms.kernels.loop.start_controllers`)."""
    loop.start_controllers(st_a[0], p_a[0])


@entry
def kernel_start(st_a, p_a, pushes, noise):
    """The internal plant's start (:func:`uvms.kernels.loop.start`)."""
    loop.start(st_a[0], p_a[0], pushes, noise)


@entry
def kernel_step(st_a, p_a, pushes, noise, t_next):
    """One step of the internal plant (:func:`uvms.kernels.plant.plant_step`) under the held
    outputs of st_a[0]'s controllers."""
    st = st_a[0]
    plant_step(st.plant, st.kin, p_a[0], pushes, noise, st.arm.u, st.veh.tau, st.veh.thr_u,
               t_next)  # fmt: skip


def simulate_mujoco(
    scenario: Scenario,
    progress: Callable[[float], None] | None = None,
    arm: Arm | None = None,
    mounting: Mounting | None = None,
    plant: str = "mujoco",
    tool_mass_scale: float = 1.0,
    substeps: int = 1,
    tip_damping_scale: float = 1.0,
) -> Result:
    """Run ``scenario`` with the controllers of :func:`uvms.sim.simulate` on ``plant``:
    "mujoco" (:class:`uvms.mujoco.plant.MujocoPlant`) or "kernel" (the internal plant,
    stepped from this loop). Same arguments and Result as :func:`uvms.sim.simulate` (meta
    also ``plant``, and for MuJoCo ``mujoco_version``); tool_mass_scale, substeps,
    tip_damping_scale: the what-ifs of :class:`~uvms.mujoco.plant.MujocoPlant`. ValueError
    naming ``plant`` for another name."""
    if plant not in PLANTS:
        raise ValueError(f"plant: expected one of {', '.join(PLANTS)}, got {plant!r}")
    resolve_engine("compiled", scenario, arm, mounting)  # the same refusals as the kernels'
    arm = arm_of_scenario(scenario) if arm is None else arm
    mounting = zenom_mounting() if mounting is None else mounting
    k = build_params(scenario, arm, mounting)
    st_a = one(loop.init_sim_state(arm.n, scenario.vehicle.hysteresis))
    p_a = one(k.p)
    d = k.p.d
    log = np.full((k.rows, len(SIGNALS)), np.nan)
    n_ticks, dt = int(d.n_ticks), float(d.dt)
    u = st_a["arm"]["u"][0]  # views: they follow the kernels' writes
    tau = st_a["veh"]["tau"][0]
    pushes, noise = np.asarray(k.pushes), k.noise  # a plain ndarray: quicker to pass
    meta: dict = {"plant": plant}
    wall0 = time.perf_counter()
    if plant == "mujoco":
        import mujoco

        from uvms.mujoco.plant import MujocoPlant, measure

        mj = MujocoPlant(scenario, d, mounting, tool_mass_scale, substeps, tip_damping_scale)
        mj.reset(np.asarray(d.q0), np.asarray(d.eta0), p_a)
        measure(st_a, p_a, pushes, noise, mj.meas, 0.0, True)
        start_controllers(st_a, p_a)
        meta["mujoco_version"] = mujoco.__version__

        def step(k_next: int) -> None:
            t_next = k_next * dt
            mj.step(u, tau, pushes, t_next)
            measure(st_a, p_a, pushes, noise, mj.meas, t_next, False)
    else:
        kernel_start(st_a, p_a, pushes, noise)

        def step(k_next: int) -> None:
            kernel_step(st_a, p_a, pushes, noise, k_next * dt)

    every = max(1, n_ticks // 100)
    for tick in range(n_ticks + 1):
        if control_tick(st_a, p_a, log, tick):
            break
        step(tick + 1)
        if check(st_a, p_a, tick + 1):
            break
        if progress is not None and (tick + 1) % every == 0:
            progress(min(1.0, (tick + 1) / n_ticks))
    wall = time.perf_counter() - wall0
    run = st_a[0]["run"]
    if progress is not None and run["stop"] == 0.0:
        progress(1.0)
    rows = int(run["row"])
    fault = Fault(int(run["fault"]))
    reason = message(
        fault, float(run["t_stop"]), float(run["fault_value"]), scenario.arm, scenario.stability,
        int(run["detail"]),
    )  # fmt: skip
    meta.update({
        "q_star_deg": np.degrees(k.q_star).tolist(),
        "x_e0_w": np.asarray(k.x_e0_w).tolist(),
        "w_star": float(k.w_star),
        "wall_time_s": wall,
        "plant_ticks": n_ticks,
        "dls_ticks": int(run["n_dls"]),
        "joint_limited_ticks": int(run["n_limited"]),
        "sensor_saturated_ticks": int(run["n_saturated"]),
    })  # fmt: skip
    data = log if rows == log.shape[0] else log[:rows].copy()
    return Result(
        scenario, data, tuple(SIGNALS), meta, complete=fault == Fault.NONE,
        stop_reason=reason, fault=fault,
    )  # fmt: skip
