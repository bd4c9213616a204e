"""Run a scenario on the kernels: :func:`simulate`.

The closed loop is :func:`uvms.kernels.loop.run_ticks` (plant ticks k, t = k dt; the vehicle
controller on its period, then the arm controller on its own, each holding its output; one
log row per arm tick). ``engine="compiled"`` runs it compiled by numba; ``engine="python"``
runs the very same functions as plain Python (:func:`uvms.kernels.jit.jit_disabled`), for
stepping through a law in a debugger; ``"auto"`` is compiled.

The arm is the scenario's (:func:`uvms.arms.select.arm_of_scenario`: the Zebra-Zero in
closed form, or the serial chain of ``[arm] urdf``, run by :mod:`uvms.kernels.chain` in the
same loop) unless ``arm=`` gives one. :func:`uvms.sim.engine.unsupported_option` names what
the kernels do not have: an arm class other than :class:`~uvms.arms.ZebraZero` and
:class:`~uvms.arms.UrdfArm`, or a chain of other than six joints; such a run is refused with
a ValueError naming ``arm``, whatever the engine.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable

import numpy as np

from uvms.arms.base import Arm
from uvms.arms.select import arm_of_scenario
from uvms.faults import Fault, message
from uvms.frames import Mounting, mounting_of
from uvms.kernels import loop
from uvms.kernels.jit import jit_disabled
from uvms.scenarios.schema import Scenario
from uvms.signals import SIGNALS
from uvms.sim.engine import resolve_engine, unsupported_plant
from uvms.sim.params import (
    build_params,
    build_plant,
    build_surface,
    preferred_posture,
    run_start,
    sensor_params,
)
from uvms.sim.result import Result

__all__ = [
    "simulate",
    "build_plant",
    "build_surface",
    "preferred_posture",
    "run_start",
    "sensor_params",
]

def simulate(
    scenario: Scenario | str | os.PathLike[str],
    progress: Callable[[float], None] | None = None,
    arm: Arm | None = None,
    mounting: Mounting | None = None,
    engine: str = "auto",
    plant: str = "internal",
) -> Result:
    """Run ``scenario`` and return its :class:`Result` (one row per arm tick).

    scenario: a :class:`Scenario`, a built-in's name (``"line-contact"``) or the path of a
    scenario file (loaded by :func:`uvms.scenarios.load_scenario`; a bad file raises its
    ``ValueError``); anything else is a ``TypeError`` saying what to pass.
    plant: "internal" (default, the kernels' plant) or "mujoco" (the same controllers on the
    MuJoCo plant, :func:`uvms.sim.mujoco_run.simulate_mujoco`; needs ``pip install
    'uvms[mujoco]'``; ``engine`` is then not used). ValueError naming ``plant`` otherwise.

    engine: "auto"/"compiled" (the kernels compiled) or "python" (the same kernels with the
    JIT off); ValueError naming ``engine`` for another name, naming ``arm`` for an arm the
    kernels lack (:func:`uvms.sim.engine.unsupported_option`).
    progress: called with the fraction done (0..1) about every 1 % of the run.
    arm: default the scenario's (:func:`uvms.arms.select.arm_of_scenario`: ``[arm] urdf``
    or the Zebra-Zero; a ValueError names the ``arm.*`` key it does not accept); a given
    :class:`ZebraZero` or :class:`UrdfArm` takes precedence over ``[arm] urdf``.
    mounting: default the ZENOM's (appendix D). The state is checked
    after every plant step: a non-finite or absurd value (past ``scenario.stability``) stops
    the run (``Fault.DIVERGED``); a fault of the arm controller (force limit, sensor,
    singularity, diverged law) stops it at that arm tick, after logging it with u = 0. A
    stopped run's result is ``complete=False`` with its ``fault`` and ``stop_reason``.
    """
    scenario = _scenario_of(scenario)
    if plant != "internal":
        return _other_plant(plant, scenario, progress, arm, mounting)
    engine = resolve_engine(engine, scenario, arm, mounting)
    if arm is None:
        arm = arm_of_scenario(scenario)
        resolve_engine(engine, scenario, arm, mounting)
    mounting = mounting_of(scenario) if mounting is None else mounting
    if engine == "python":
        with jit_disabled(), np.errstate(all="ignore"):
            return _run(scenario, progress, arm, mounting)
    return _run(scenario, progress, arm, mounting)


def _scenario_of(scenario: object) -> Scenario:
    """The :class:`Scenario` that ``simulate``'s first argument names (see its docstring)."""
    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, str | os.PathLike):
        from uvms.scenarios import load_scenario

        return load_scenario(scenario)
    raise TypeError(
        "scenario: expected a uvms.scenarios.Scenario, a built-in scenario's name "
        f"(e.g. 'line-contact') or the path of a .toml file, got {type(scenario).__name__}"
    )


def _other_plant(plant, scenario, progress, arm, mounting) -> Result:  # noqa: ANN001
    """A run on a plant other than the internal one (see :func:`simulate`)."""
    reason = unsupported_plant(scenario, plant)
    if reason is not None:
        raise ValueError(reason)
    import importlib.util

    if importlib.util.find_spec("mujoco") is None:
        raise ValueError("plant: mujoco needs the mujoco package (pip install 'uvms[mujoco]')")
    from uvms.sim.mujoco_run import simulate_mujoco

    return simulate_mujoco(scenario, progress, arm, mounting, plant="mujoco")


def _one(rec: np.record) -> np.ndarray:
    """The record array of one element holding a copy of ``rec`` (``a[0]`` is an
    ``np.record`` with attribute access, also when the kernels run as Python)."""
    a = np.zeros(1, rec.dtype)
    a[0] = rec
    return a.view(np.recarray)


def _run(
    scenario: Scenario,
    progress: Callable[[float], None] | None,
    arm: Arm,
    mounting: Mounting,
) -> Result:
    k = build_params(scenario, arm, mounting)
    st_a = _one(loop.init_sim_state(arm.n, scenario.vehicle.hysteresis))
    p_a = _one(k.p)
    log = np.full((k.rows, len(SIGNALS)), np.nan)
    n_ticks = int(k.p.d.n_ticks)
    args = (st_a, p_a, k.pushes, k.noise, log)
    run = st_a[0].run  # a view: it follows the kernel's writes
    wall0 = time.perf_counter()
    if progress is None:
        loop.run_ticks(*args, n_ticks + 1)
    else:
        every = max(1, n_ticks // 100)
        k_stop = every
        while not loop.run_ticks(*args, k_stop):
            progress(min(1.0, float(run.k) / n_ticks))
            k_stop += every
        if not run.stop:
            progress(1.0)
    wall = time.perf_counter() - wall0
    rows = int(run.row)
    fault = Fault(int(run.fault))
    reason = message(
        fault, float(run.t_stop), float(run.fault_value), scenario.arm, scenario.stability,
        int(run.detail),
    )  # fmt: skip
    meta = {
        "plant": "internal",
        "q_star_deg": np.degrees(k.q_star).tolist(),
        "x_e0_w": np.asarray(k.x_e0_w).tolist(),
        "w_star": float(k.w_star),
        "wall_time_s": wall,
        "plant_ticks": n_ticks,
        "dls_ticks": int(run.n_dls),
        "joint_limited_ticks": int(run.n_limited),
        "sensor_saturated_ticks": int(run.n_saturated),
    }
    data = log if rows == log.shape[0] else log[:rows].copy()
    return Result(
        scenario, data, tuple(SIGNALS), meta, complete=fault == Fault.NONE,
        stop_reason=reason, fault=fault,
    )  # fmt: skip
