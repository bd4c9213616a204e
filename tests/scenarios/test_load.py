"""Scenario files: strict loading with dotted keys in errors, overrides, the five built-ins."""

import math
import tomllib

import pytest

from uvms.scenarios import (
    ArmSpec,
    Gains,
    PushSpec,
    Scenario,
    SurfaceSpec,
    TaskSpec,
    apply_overrides,
    builtin_names,
    builtin_path,
    load_scenario,
    load_scenario_with_overrides,
    scenario_from_dict,
    scenario_to_dict,
    scenario_to_toml,
)

X_E0_W = (0.6855, 0.008, 0.03592)  # the tool at q*, vehicle at the origin (7.1b)
PLANE = {"kind": "plane", "point": [0.6755, 0.008, 0.03592], "normal": [-1, 0, 0]}


def _error(d, source="line.toml"):
    with pytest.raises(ValueError) as exc:
        scenario_from_dict(d, source)
    return str(exc.value)


# --- the built-ins ---------------------------------------------------------------------------


def test_builtin_names_in_thesis_order():
    assert builtin_names() == ("line-contact", "line-approach", "circle", "regulation", "tracking")


@pytest.mark.parametrize("name", builtin_names())
def test_builtin_round_trips_exactly(name):
    s = load_scenario(name)
    assert s.name == name and s.description
    assert scenario_from_dict(tomllib.loads(scenario_to_toml(s))) == s
    assert builtin_path(name).name == f"{name}.toml"
    text = builtin_path(name).read_text("utf-8")
    assert text.startswith(f"# {name}: thesis section")  # the comment block comes first


def test_line_cases_take_tables_7_1_and_7_2_literally():
    contact, approach = load_scenario("line-contact"), load_scenario("line-approach")
    for s in (contact, approach):
        assert s.duration_s == 25.0 and s.q0_deg == (0.0, 45.0, -180.0, 180.0, -45.0, 90.0)
        assert s.task.kind == "line" and s.task.displacement_m == (0.0, -0.5, 0.0)  # 500 mm, -y
        assert s.task.force_n == 10.0
        assert (s.task.timing.t_start_s, s.task.timing.t_end_s) == (1.0, 21.0)
        assert s.surface.normal == (-1.0, 0.0, 0.0)
        assert s.vehicle.gains == Gains((100, 100, 50), (0, 0, 0), (2.5, 2.5, 2.5))
        assert s.arm.position == Gains((15, 15, 0), (0.14142, 0.14142, 0))
        assert s.arm.frame == "wrist" and s.arm.selection == (0.0, 0.0, 1.0)
        assert not s.vehicle.alignment and s.pushes == ()
    # 7.1.1: the plane x = 0.6755 is 10 mm behind the start; 7.1.2: x = 0.7055, 20 mm ahead
    assert contact.surface.point[0] == pytest.approx(X_E0_W[0] - 0.010, abs=1e-12)
    assert approach.surface.point[0] == pytest.approx(X_E0_W[0] + 0.020, abs=1e-12)
    assert contact.arm.force == Gains((0, 0, -0.05), (0, 0, 0.1))  # table 7.1
    assert approach.arm.force == Gains((0, 0, -0.005), (0, 0, 0.01))  # table 7.2


def test_circle_takes_table_7_3_and_starts_on_the_cylinder():
    s = load_scenario("circle")
    assert s.surface.kind == "cylinder" and s.surface.axis == (0.0, 0.0, 1.0)
    assert s.surface.radius == 0.3
    # (x - 0.9855)^2 + (y - 0.008)^2 = 0.3^2 passes through w_x_e0 (7.2)
    cx, cy, _ = s.surface.point
    assert math.hypot(X_E0_W[0] - cx, X_E0_W[1] - cy) == pytest.approx(0.3, abs=1e-12)
    assert (s.task.kind, s.task.turns, s.task.direction) == ("circle", 1.0, "ccw")
    assert s.vehicle.gains == Gains((100, 100, 90), (0.2, 0.2, 0.2), (2.5, 2.5, 2.5))
    assert s.arm.force == Gains((0, 0, -0.05), (0, 0, 0.2))
    assert s.duration_s > s.task.timing.t_end_s == 51.0


def test_chapter_8_cases_take_table_8_1_in_the_world_frame_with_alignment():
    reg, trk = load_scenario("regulation"), load_scenario("tracking")
    for s in (reg, trk):
        assert s.surface == SurfaceSpec(kind="none") and s.task.force_n == 0.0
        assert s.arm.frame == "world" and s.arm.selection == (0.0, 0.0, 0.0)
        assert s.arm.position == Gains((15, 15, 15), (0.14142,) * 3)
        assert s.arm.force == Gains()
        assert s.vehicle.gains == Gains((100, 100, 50), (0, 0, 0), (2.5, 2.5, 2.5))
        assert s.vehicle.alignment and s.vehicle.alignment_filter_s == 1.0  # H(s) = 1/(1+s)
        assert len(s.pushes) == 1 and s.pushes[0].force_n == (-8.0, 6.0, 0.0)
    assert reg.task.kind == "hold" and reg.duration_s == 30.0
    assert reg.pushes[0] == PushSpec(5.0, 20.0, (-8.0, 6.0, 0.0), 2.0)
    assert trk.task.kind == "line" and trk.task.displacement_m == (0.0, -0.1, 0.0)  # 100 mm
    assert trk.duration_s == 20.0 and trk.pushes[0] == PushSpec(3.0, 14.0, (-8.0, 6.0, 0.0), 2.0)


def test_builtin_sensor_is_the_stated_assumption():
    for name in builtin_names():
        sensor = load_scenario(name).sensor
        assert sensor.noise_std == (0.5, 0.5, 0.5, 0.02, 0.02, 0.02)
        assert (sensor.time_constant_s, sensor.sample_rate_hz, sensor.seed) == (0.002, 8000, 1)


# --- dict -> Scenario ------------------------------------------------------------------------


def test_missing_keys_take_the_defaults_and_lists_become_tuples():
    s = scenario_from_dict({"surface": PLANE, "arm": {"frame": "world"}})
    assert s == Scenario(surface=SurfaceSpec(**PLANE), arm=ArmSpec(frame="world"))
    assert s.arm.position == Gains((15, 15, 0), (0.14142, 0.14142, 0))  # default kept
    assert type(s.surface.point) is tuple and type(s.q0_deg) is tuple


def test_integers_are_accepted_as_floats():
    s = scenario_from_dict({"surface": PLANE, "duration_s": 10, "task": {"force_n": 12}})
    assert s.duration_s == 10.0 and type(s.duration_s) is float
    assert type(s.task.force_n) is float


def test_pushes_are_an_array_of_tables():
    d = {"surface": PLANE, "pushes": [{"t_start_s": 1}, {"t_start_s": 8, "force_n": [0, 5, 0]}]}
    s = scenario_from_dict(d)
    assert s.pushes == (PushSpec(t_start_s=1.0), PushSpec(t_start_s=8.0, force_n=(0, 5, 0)))


@pytest.mark.parametrize(
    ("d", "expected"),
    [
        ({"surface": {"kind": "plane", "nromal": [1, 0, 0]}}, "line.toml: surface.nromal: unknown"),
        ({"durations": 3}, "line.toml: durations: unknown key"),
        ({"arm": {"position": {"kq": [1, 2, 3]}}}, "line.toml: arm.position.kq: unknown key"),
        ({"pushes": [{}, {"rise": 1}]}, "line.toml: pushes.1.rise: unknown key"),
    ],
)
def test_unknown_key_names_the_dotted_path_and_the_known_keys(d, expected):
    msg = _error(d)
    assert msg.startswith(expected)
    if "nromal" in msg:
        assert "(known: kind, point, normal, axis, radius)" in msg


@pytest.mark.parametrize(
    ("d", "expected"),
    [
        ({"duration_s": {"a": 1}}, "duration_s: expected a number, got a table"),
        ({"duration_s": "25"}, "duration_s: expected a number, got a string"),
        ({"tip_stiffness": True}, "tip_stiffness: expected a number, got a boolean"),
        ({"arm": 3}, "arm: expected a table, got an integer"),
        ({"vehicle": {"alignment": 1}}, "vehicle.alignment: expected true or false"),
        ({"sensor": {"seed": 1.5}}, "sensor.seed: expected an integer, got a float"),
        ({"name": ["a"]}, "name: expected a string, got an array"),
        ({"surface": {"kind": "plane", "point": 0.6}}, "surface.point: expected an array"),
        ({"surface": {**PLANE, "point": [0, "y", 0]}}, "surface.point.1: expected a number"),
        ({"surface": {**PLANE, "point": [0, 0]}}, "surface.point: expected 3 values, got 2"),
        ({"pushes": {"t_start_s": 1}}, "pushes: expected an array, got a table"),
        ({"pushes": [3]}, "pushes.0: expected a table, got an integer"),
        ({"task": {"timing": {"profile": 2}}}, "task.timing.profile: expected a string"),
    ],
)
def test_wrong_type_names_the_dotted_key(d, expected):
    assert _error(d).startswith(f"line.toml: {expected}")


@pytest.mark.parametrize(
    ("d", "expected"),
    [
        ({"surface": PLANE, "arm": {"selection": [0, 2, 1]}}, "arm.selection: each entry must be"),
        ({"surface": PLANE, "arm": {"position": {"kp": [1, 2, 3, 4]}}}, "arm.position.kp:"),
        ({"surface": {**PLANE, "radius": 1}}, "surface.radius: not a key of kind = 'plane'"),
        ({"task": {"timing": {"t_start_s": 5, "t_end_s": 2}}}, "task.timing.t_end_s: must be >"),
        ({"surface": PLANE, "pushes": [{}, {"duration_s": 1}]}, "pushes.1.rise_s:"),
        ({"task": {"force_n": 10}}, "task.force_n: force control needs a [surface]"),
        ({"surface": PLANE, "arm": {"period_s": 0.0075}}, "arm.period_s: 0.0075 s is not"),
    ],
)
def test_dataclass_validation_gets_the_dotted_prefix(d, expected):
    assert _error(d).startswith(f"line.toml: {expected}")


def test_scenario_to_dict_omits_none_and_round_trips_a_custom_scenario():
    s = Scenario(
        name="custom case",
        description='a "quoted"\nmulti-line [text]',
        surface=SurfaceSpec(kind="cylinder", point=(1, 0, 0), axis=(0, 0, 1), radius=0.5),
        task=TaskSpec(kind="circle", turns=0.25, direction="cw"),
        pushes=(PushSpec(), PushSpec(t_start_s=12, force_n=(1, 2, 3), rise_s=0)),
    )
    d = scenario_to_dict(s)
    assert "normal" not in d["surface"] and d["surface"]["radius"] == 0.5
    assert d["pushes"][1] == {
        "t_start_s": 12.0,
        "duration_s": 10.0,
        "force_n": [1, 2, 3],
        "rise_s": 0,
    }
    assert scenario_from_dict(tomllib.loads(scenario_to_toml(s))) == s
    assert scenario_to_dict(load_scenario("regulation"))["surface"] == {"kind": "none"}


# --- files -----------------------------------------------------------------------------------


def test_load_file_takes_its_stem_as_default_name(tmp_path):
    path = tmp_path / "my-case.toml"
    path.write_text('[surface]\nkind = "none"\n[task]\nkind = "hold"\nforce_n = 0\n')
    s = load_scenario(path)
    assert s.name == "my-case" and s.task.kind == "hold"
    assert load_scenario(str(path)) == s
    (tmp_path / "run").mkdir()
    (tmp_path / "run" / "scenario.toml").write_text(scenario_to_toml(s))
    assert load_scenario(tmp_path / "run") == s  # the output directory of `uvms run`


def test_missing_file_or_unknown_name_lists_the_builtins(tmp_path):
    for what in ("line-contakt", tmp_path / "nope.toml"):
        with pytest.raises(ValueError) as exc:
            load_scenario(what)
        assert str(exc.value).startswith(str(what))
        assert "line-contact, line-approach, circle, regulation, tracking" in str(exc.value)
    with pytest.raises(ValueError, match="line-contakt"):
        builtin_path("line-contakt")


def test_toml_syntax_error_names_the_file_and_line(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text('name = "x"\n\n[task\nforce_n = 1\n')
    with pytest.raises(ValueError) as exc:
        load_scenario(path)
    assert str(exc.value).startswith(f"{path}: invalid TOML") and "line 3" in str(exc.value)


def test_errors_in_a_file_name_the_file(tmp_path):
    path = tmp_path / "typo.toml"
    path.write_text('[surface]\nkind = "plane"\nnromal = [1, 0, 0]\n')
    with pytest.raises(ValueError, match=r"typo\.toml: surface\.nromal: unknown key"):
        load_scenario(path)


# --- overrides -------------------------------------------------------------------------------


def test_overrides_parse_toml_json_and_bare_strings():
    d = {"surface": dict(PLANE), "arm": {"frame": "wrist"}, "pushes": [{"t_start_s": 1}]}
    out = apply_overrides(
        d,
        [
            "surface.normal=[-1,0,0.5]",
            "task.force_n=12",
            "arm.orientation=quaternion",
            'arm.frame="world"',
            "arm.velocity_feedforward=false",
            "arm.position={kp = [1, 2, 3]}",
            'arm.force={"kp": [0, 0, -1]}',
            "pushes.0.t_start_s=3",
            "pushes.1.force_n=[0, 9, 0]",
            "description=a=b",
            "duration_s=1e1",
        ],
    )
    assert out["surface"]["normal"] == [-1, 0, 0.5]
    assert out["task"] == {"force_n": 12}  # a missing table is created
    assert out["arm"]["orientation"] == "quaternion" and out["arm"]["frame"] == "world"
    assert out["arm"]["velocity_feedforward"] is False
    assert out["arm"]["position"] == {"kp": [1, 2, 3]} and out["arm"]["force"] == {"kp": [0, 0, -1]}
    assert out["pushes"] == [{"t_start_s": 3}, {"force_n": [0, 9, 0]}]  # index == len appends
    assert out["description"] == "a=b" and out["duration_s"] == 10.0
    # the input is unchanged, nested tables and arrays included
    assert d == {"surface": PLANE, "arm": {"frame": "wrist"}, "pushes": [{"t_start_s": 1}]}


def test_override_indexes_a_vector():
    out = apply_overrides({"surface": dict(PLANE)}, ["surface.point.0=0.7"])
    assert out["surface"]["point"] == [0.7, 0.008, 0.03592]
    assert PLANE["point"][0] == 0.6755


def test_override_null_restores_the_default():
    d = {"surface": dict(PLANE), "duration_s": 3}
    out = apply_overrides(d, ["duration_s=null", "surface.kind=cylinder", "surface.normal=null"])
    assert out == {"surface": {"kind": "cylinder", "point": PLANE["point"]}}


@pytest.mark.parametrize(
    ("assignment", "expected"),
    [
        ("task.force_n", "expected KEY=VALUE"),
        ("=3", "expected KEY=VALUE"),
        ("task..force_n=3", "expected KEY=VALUE"),
        ("pushes.x.t_start_s=1", "pushes is an array"),
        ("pushes.5.t_start_s=1", "index 5 of pushes is out of range"),
        ("duration_s.x=1", "duration_s is a float"),
    ],
)
def test_malformed_override_is_named(assignment, expected):
    with pytest.raises(ValueError) as exc:
        apply_overrides({"duration_s": 2.0, "pushes": [{}]}, [assignment])
    assert str(exc.value).startswith(f"override {assignment!r}: {expected}")


def test_load_with_overrides_validates_the_result():
    s = load_scenario_with_overrides("line-contact", ["task.force_n=12", "pushes.0.t_start_s=4"])
    assert s.task.force_n == 12.0 and s.pushes == (PushSpec(t_start_s=4.0),)
    assert s.arm == load_scenario("line-contact").arm
    with pytest.raises(ValueError, match=r"^line-contact\.toml with overrides: arm\.selection:"):
        load_scenario_with_overrides("line-contact", ["arm.selection=[0,0,2]"])
    with pytest.raises(ValueError, match=r"with overrides: surface\.nromal: unknown key"):
        load_scenario_with_overrides("line-contact", ["surface.nromal=[1,0,0]"])
