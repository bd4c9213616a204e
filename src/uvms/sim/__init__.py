"""Simulation: the plant, the multi-rate scheduler on integer ticks, the log and its result."""

from uvms.sim.plant import Plant, PlantState
from uvms.sim.result import CONTRACT_COLUMNS, SIGNALS, Log, Result
from uvms.sim.simulate import build_surface, preferred_posture, simulate

__all__ = [
    "simulate",
    "Result",
    "Log",
    "SIGNALS",
    "CONTRACT_COLUMNS",
    "Plant",
    "PlantState",
    "build_surface",
    "preferred_posture",
]
