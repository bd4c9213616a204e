"""Scenarios: the schema (nested frozen dataclasses), the TOML loader and the built-in files.

The five built-ins reproduce the thesis's experiments: ``line-contact`` (7.1.1),
``line-approach`` (7.1.2), ``circle`` (7.2), ``regulation`` (8.1.1), ``tracking`` (8.1.2).
``hull-cleaning`` and ``pipe-inspection`` run the same loop on a BlueROV2 Heavy with a Reach
Alpha 5 (:data:`BLUEROV_BUILTINS`).
"""

from uvms.scenarios.load import (
    BLUEROV_BUILTINS,
    BUILTIN_SECTIONS,
    apply_overrides,
    builtin_names,
    builtin_path,
    load_scenario,
    load_scenario_dict,
    load_scenario_with_overrides,
    scenario_from_dict,
    scenario_to_dict,
    scenario_to_toml,
)
from uvms.scenarios.schema import (
    Q_STAR_DEG,
    ArmSpec,
    FaultSpec,
    Gains,
    NomadSpec,
    PushSpec,
    RovSpec,
    Scenario,
    SensorSpec,
    StabilitySpec,
    SurfaceSpec,
    TaskSpec,
    ThrusterSpec,
    TimingSpec,
    ToolSpec,
    VehicleSpec,
)

__all__ = [
    "BLUEROV_BUILTINS",
    "BUILTIN_SECTIONS",
    "Q_STAR_DEG",
    "ArmSpec",
    "FaultSpec",
    "Gains",
    "NomadSpec",
    "PushSpec",
    "RovSpec",
    "Scenario",
    "SensorSpec",
    "StabilitySpec",
    "SurfaceSpec",
    "TaskSpec",
    "ThrusterSpec",
    "TimingSpec",
    "ToolSpec",
    "VehicleSpec",
    "apply_overrides",
    "builtin_names",
    "builtin_path",
    "load_scenario",
    "load_scenario_dict",
    "load_scenario_with_overrides",
    "scenario_from_dict",
    "scenario_to_dict",
    "scenario_to_toml",
]
