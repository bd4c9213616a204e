"""uvms.kernels.records: dtypes derived from the scenario's dataclasses, values carried."""

import math

import numpy as np
import pytest

from uvms.kernels import records
from uvms.scenarios.schema import ArmSpec, PushSpec, SurfaceSpec, TaskSpec, TimingSpec


def test_choices_become_indices_tuples_arrays_nested_records():
    a = ArmSpec(frame="world", orientation="quaternion", qd_max_deg_s=(10.0,) * 6)
    r = records.record(a)
    assert r.frame == 1 and r.orientation == 2 and r.law == 0
    assert r.dtype["qd_max_deg_s"].shape == (6,)
    assert np.array_equal(r.qd_max_deg_s, np.full(6, 10.0))
    assert r.position.kp[0] == a.position.kp[0] and r.force.ki[2] == a.force.ki[2]
    assert r.sensor_max_bad_frames == a.sensor_max_bad_frames
    assert r.velocity_feedforward == 1
    # a free-text string (a file path) is no number: left out
    assert "urdf" not in r.dtype.names


def test_nested_timing_and_optional_vectors():
    t = TaskSpec(kind="line", timing=TimingSpec(profile="quintic", t_end_s=5.0, ramp_s=0.0))
    r = records.record(t)
    assert r.kind == 1 and r.timing.profile == 1 and r.timing.t_end_s == 5.0
    s = records.record(SurfaceSpec())  # kind none: point, normal, axis, radius are None
    assert s.kind == 0 and s.point.shape == (3,) and np.all(np.isnan(s.point))
    assert math.isnan(s.radius)


def test_unknown_choice_is_refused_naming_the_field():
    with pytest.raises(ValueError, match="profile"):
        records.choice_index(TimingSpec, "profile", "bang-bang")


def test_array_of_pushes_and_compose():
    pushes = (PushSpec(1.0, 4.0, (1.0, 2.0, 3.0), 0.5), PushSpec(2.0, 2.0, (0.0, -1.0, 0.0), 0.0))
    arr = records.array_of(pushes, PushSpec())
    assert arr.shape == (2,) and arr[1].t_start_s == 2.0
    assert np.array_equal(arr[0].force_n, [1.0, 2.0, 3.0])
    assert records.array_of((), PushSpec()).shape == (0,)
    p = records.compose({"arm": ArmSpec(period_s=0.01), "task": TaskSpec(force_n=3.0)})
    assert p.arm.period_s == 0.01 and p.task.force_n == 3.0
    p.arm.period_s = 0.02  # records are writable views
    assert p.arm.period_s == 0.02
