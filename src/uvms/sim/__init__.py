"""Simulation: the run's parameters, the kernel loop, the log and its result."""

from uvms.sim.engine import ENGINES, resolve_engine, unsupported_option
from uvms.sim.plant import Plant, PlantState
from uvms.sim.result import CONTRACT_COLUMNS, SIGNALS, Log, Result
from uvms.sim.simulate import (
    build_plant,
    build_surface,
    preferred_posture,
    run_start,
    sensor_params,
    simulate,
)

__all__ = [
    "simulate",
    "Result",
    "Log",
    "SIGNALS",
    "CONTRACT_COLUMNS",
    "Plant",
    "PlantState",
    "ENGINES",
    "resolve_engine",
    "unsupported_option",
    "build_plant",
    "build_surface",
    "preferred_posture",
    "run_start",
    "sensor_params",
]
