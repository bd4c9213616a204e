"""The kernels' option codes are the indices of the schema's declared choices."""

import dataclasses

import pytest

from uvms.kernels import contact, frames, orientation, tasks
from uvms.kernels.records import choice_index, codes, record
from uvms.scenarios.schema import ArmSpec, SurfaceSpec, TaskSpec, TimingSpec


@pytest.mark.parametrize(
    ("cls", "name", "constants"),
    [
        (ArmSpec, "frame", {"wrist": frames.FRAME_WRIST, "world": frames.FRAME_WORLD,
                            "surface": frames.FRAME_SURFACE}),
        (ArmSpec, "orientation", {"open_loop": orientation.ORIENTATION_OPEN_LOOP,
                                  "rpy": orientation.ORIENTATION_RPY,
                                  "quaternion": orientation.ORIENTATION_QUATERNION}),
        (TaskSpec, "kind", {"hold": tasks.HOLD, "line": tasks.LINE, "circle": tasks.CIRCLE}),
        (TimingSpec, "profile", {"cycloidal": tasks.CYCLOIDAL, "quintic": tasks.QUINTIC,
                                 "trapezoid": tasks.TRAPEZOID}),
        (SurfaceSpec, "kind", {"none": contact.NONE, "plane": contact.PLANE,
                               "cylinder": contact.CYLINDER}),
    ],
)  # fmt: skip
def test_each_choice_has_its_own_code_and_the_record_holds_it(cls, name, constants):
    assert sorted(constants.values()) == list(range(len(constants)))
    for value, code in constants.items():
        assert choice_index(cls, name, value) == code
    spec = ArmSpec(frame="surface", orientation="rpy") if cls is ArmSpec else cls()
    value = getattr(spec, name)
    assert getattr(record(spec), name) == constants[value]


def test_codes_must_name_every_declared_choice():
    with pytest.raises(ValueError, match="ArmSpec.frame"):
        codes(ArmSpec, "frame", "wrist", "world")


def test_the_schema_rejects_a_value_outside_its_declared_choices():
    with pytest.raises(ValueError, match="frame: expected one of wrist, world, surface"):
        dataclasses.replace(ArmSpec(), frame="tool")
