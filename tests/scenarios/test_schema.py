"""The scenario schema: defaults from the thesis's tables, each bad value names its field."""

import dataclasses

import pytest

from uvms.scenarios.schema import (
    Q_STAR_DEG,
    ArmSpec,
    Gains,
    NomadSpec,
    PushSpec,
    RovSpec,
    Scenario,
    SensorSpec,
    SurfaceSpec,
    TaskSpec,
    TimingSpec,
    VehicleSpec,
)

PLANE = {"kind": "plane", "point": (0.6755, 0.008, 0.03592), "normal": (-1, 0, 0)}

BAD = [
    # (constructor, keyword arguments, the field the message must start with)
    (Gains, {"kp": (1, 2)}, "kp"),
    (Gains, {"ki": ("a", 0, 0)}, "ki"),
    (Gains, {"kd": (0, float("inf"), 0)}, "kd"),
    (SurfaceSpec, {"kind": "sphere"}, "kind"),
    (SurfaceSpec, {"kind": "plane", "point": (0, 0, 0)}, "normal"),
    (SurfaceSpec, {**PLANE, "radius": 0.3}, "radius"),
    (SurfaceSpec, {**PLANE, "normal": (0, 0, 0)}, "normal"),
    (SurfaceSpec, {**PLANE, "point": (0, 0)}, "point"),
    (SurfaceSpec, {"kind": "cylinder", "point": (0, 0, 0), "axis": (0, 0, 1)}, "radius"),
    (
        SurfaceSpec,
        {"kind": "cylinder", "point": (0, 0, 0), "axis": (0, 0, 1), "radius": -1},
        "radius",
    ),
    (SurfaceSpec, {"kind": "none", "point": (0, 0, 0)}, "point"),
    (TimingSpec, {"t_start_s": 5, "t_end_s": 5}, "t_end_s"),
    (TimingSpec, {"t_start_s": -1}, "t_start_s"),
    (TimingSpec, {"profile": "linear"}, "profile"),
    (TimingSpec, {"t_start_s": 0, "t_end_s": 5, "ramp_s": 3}, "ramp_s"),
    (TimingSpec, {"ramp_s": -1}, "ramp_s"),
    (TaskSpec, {"kind": "spiral"}, "kind"),
    (TaskSpec, {"displacement_m": (0, 1)}, "displacement_m"),
    (TaskSpec, {"turns": 0}, "turns"),
    (TaskSpec, {"direction": "left"}, "direction"),
    (TaskSpec, {"force_n": -10}, "force_n"),
    (TaskSpec, {"force_ramp_s": -1}, "force_ramp_s"),
    (ArmSpec, {"period_s": 0}, "period_s"),
    (ArmSpec, {"law": "magic"}, "law"),
    (ArmSpec, {"law": "coupled"}, "law"),  # the coupled law (4.23) needs a closed orientation loop
    (ArmSpec, {"frame": "tool"}, "frame"),
    (ArmSpec, {"selection": (0, 0.5, 1)}, "selection"),
    (ArmSpec, {"velocity_feedforward": 1}, "velocity_feedforward"),
    (ArmSpec, {"orientation": "euler"}, "orientation"),
    (ArmSpec, {"dls_sigma_min": -0.1}, "dls_sigma_min"),
    (ArmSpec, {"dls_wrist_lambda_max": -0.1}, "dls_wrist_lambda_max"),
    (ArmSpec, {"joint_model": "second_order"}, "joint_model"),
    (ArmSpec, {"joint_time_constant_s": 0}, "joint_time_constant_s"),
    (ArmSpec, {"qd_max_deg_s": (90, 0, 90, 90, 90, 90)}, "qd_max_deg_s"),
    (ArmSpec, {"qd_max_deg_s": ()}, "qd_max_deg_s"),
    (VehicleSpec, {"period_s": -0.14}, "period_s"),
    (VehicleSpec, {"posture": "best"}, "posture"),
    (VehicleSpec, {"hysteresis": "no"}, "hysteresis"),
    (VehicleSpec, {"alignment": 0}, "alignment"),
    (VehicleSpec, {"w_low_ratio": 0.9, "w_high_ratio": 0.8}, "w_high_ratio"),
    (VehicleSpec, {"w_high_ratio": 1.2}, "w_high_ratio"),
    (VehicleSpec, {"alignment_threshold_n": -2}, "alignment_threshold_n"),
    (VehicleSpec, {"alignment_filter_s": 0}, "alignment_filter_s"),
    (RovSpec, {"m": (215, 265)}, "m"),
    (RovSpec, {"d_quad": (1, 2, "x")}, "d_quad"),
    (NomadSpec, {"tau_s": 0}, "tau_s"),
    (NomadSpec, {"alpha_max": -6}, "alpha_max"),
    (SensorSpec, {"noise_std": (0.5,) * 5 + (-0.02,)}, "noise_std"),
    (SensorSpec, {"bias": (0,) * 5}, "bias"),
    (SensorSpec, {"saturation": (-1,) * 6}, "saturation"),
    (SensorSpec, {"time_constant_s": -0.002}, "time_constant_s"),
    (SensorSpec, {"sample_rate_hz": 0}, "sample_rate_hz"),
    (SensorSpec, {"seed": 1.5}, "seed"),
    (SensorSpec, {"seed": True}, "seed"),
    (SensorSpec, {"seed": -1}, "seed"),
    (PushSpec, {"duration_s": 0}, "duration_s"),
    (PushSpec, {"t_start_s": -1}, "t_start_s"),
    (PushSpec, {"force_n": (1, 2)}, "force_n"),
    (PushSpec, {"duration_s": 3, "rise_s": 2}, "rise_s"),
    (Scenario, {"name": ""}, "name"),
    (Scenario, {"description": 3}, "description"),
    (Scenario, {"duration_s": 0}, "duration_s"),
    (Scenario, {"plant_dt_s": 0.002}, "arm.period_s"),  # 7 ms is not a whole number of 2 ms
    (Scenario, {"arm": ArmSpec(period_s=0.0075)}, "arm.period_s"),
    (Scenario, {"vehicle": VehicleSpec(period_s=0.1405)}, "vehicle.period_s"),
    (Scenario, {"vehicle0": (0, 0)}, "vehicle0"),
    (Scenario, {"q0_deg": ("a",) * 6}, "q0_deg"),
    (Scenario, {"tip_stiffness": 0}, "tip_stiffness"),
    (Scenario, {"task": TaskSpec(kind="circle"), "surface": SurfaceSpec(**PLANE)}, "task.kind"),
    (Scenario, {"task": TaskSpec(force_n=10)}, "task.force_n"),  # force control, no surface
]


@pytest.mark.parametrize(
    ("cls", "kwargs", "field"),
    BAD,
    ids=[f"{c.__name__}.{f}-{i}" for i, (c, _, f) in enumerate(BAD)],
)
def test_bad_value_names_the_field(cls, kwargs, field):
    with pytest.raises(ValueError) as exc:
        cls(**kwargs)
    assert str(exc.value).startswith(f"{field}:"), str(exc.value)


def test_too_many_plant_steps_names_duration():
    arm = ArmSpec(period_s=0.001)
    vehicle = VehicleSpec(period_s=0.001)
    with pytest.raises(ValueError, match=r"^duration_s:"):
        Scenario(
            duration_s=1e6, plant_dt_s=1e-3, arm=arm, vehicle=vehicle, task=TaskSpec(force_n=0)
        )


def test_defaults_are_the_thesis_values():
    s = Scenario(surface=SurfaceSpec(**PLANE))
    assert s.q0_deg == Q_STAR_DEG == (0.0, 45.0, -180.0, 180.0, -45.0, 90.0)  # (6.4)
    # table 7.1: vehicle 100/0/2.5 (yaw 50), position 15/0.14142/0, force -0.05/0.1/0 on p_z
    assert s.vehicle.gains == Gains((100, 100, 50), (0, 0, 0), (2.5, 2.5, 2.5))
    assert s.arm.position == Gains((15, 15, 0), (0.14142, 0.14142, 0), (0, 0, 0))
    assert s.arm.force == Gains((0, 0, -0.05), (0, 0, 0.1), (0, 0, 0))
    assert s.arm.selection == (0.0, 0.0, 1.0)  # Sigma = diag(0, 0, 1) (6.1)
    assert (s.arm.period_s, s.vehicle.period_s) == (0.007, 0.14)  # 7 ms, 140 ms
    assert s.rov == RovSpec((215, 265, 80), (70, 100, 50), (100, 200, 100))  # table 6.1
    assert s.tip_stiffness == 800.0  # D.3


def test_values_are_stored_as_float_tuples_and_unit_vectors():
    surface = SurfaceSpec(kind="cylinder", point=(1, 0, 0), axis=(0, 0, 2), radius=1)
    assert surface.axis == (0.0, 0.0, 1.0)
    assert all(type(v) is float for v in surface.point)
    plane = SurfaceSpec(kind="plane", point=[0, 0, 0], normal=[3, 4, 0])
    assert plane.normal == pytest.approx((0.6, 0.8, 0.0), abs=1e-15)
    assert type(plane.point) is tuple and type(Gains(kp=[1, 2, 3]).kp) is tuple
    assert type(ArmSpec(qd_max_deg_s=[10, 20]).qd_max_deg_s) is tuple


def test_specs_are_frozen_and_compare_by_value():
    a, b = (Scenario(name="x", surface=SurfaceSpec(**PLANE)) for _ in range(2))
    assert a == b and a is not b
    assert a != dataclasses.replace(a, duration_s=10)
    with pytest.raises(dataclasses.FrozenInstanceError):
        a.duration_s = 1.0  # type: ignore[misc]
