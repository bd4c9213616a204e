"""Fuzzing the scenario loader (hypothesis): whatever the input, a Scenario or a ValueError.

Three doors: a parsed table (random edits of a built-in), the file's text (truncated, bytes
flipped or inserted), and ``--set`` overrides. Deterministic (derandomize) and bounded.
"""

import datetime
import tomllib

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from uvms.scenarios import (
    Scenario,
    builtin_names,
    builtin_path,
    load_scenario,
    load_scenario_with_overrides,
    scenario_from_dict,
)

FUZZ = settings(
    derandomize=True,
    max_examples=200,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture],
)

BUILTINS = {name: tomllib.loads(builtin_path(name).read_text("utf-8")) for name in builtin_names()}

# every value a TOML file can hold, the awkward ones included
scalars = st.one_of(
    st.integers(),
    st.integers(min_value=-(2**1100), max_value=2**1100),  # past float range
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, -1, 0.0, -0.0, 1e-320, 1e308, 5e-324, float("nan"), float("inf")]),
    st.booleans(),
    st.text(max_size=12),
    st.sampled_from(["plane", "cylinder", "none", "line", "circle", "hold", "rpy", "ccw"]),
    st.datetimes(),
    st.dates(),
    st.times(),
)
nasty = st.sampled_from(
    [2**1100, -(2**64), 10**400, float("nan"), float("-inf"), 1e308, 5e-324, -1e-300, 0, -7.5,
     "", "\x00", [], [[]], {}, [1.0, 2.0], [0, 0, 0], [float("nan")] * 3, [1e308] * 6,
     {"kind": "plane"}, [{}], datetime.time(1, 2)]
)  # fmt: skip
values = st.recursive(
    nasty | scalars,
    lambda inner: st.lists(inner, max_size=7) | st.dictionaries(st.text(max_size=8), inner),
    max_leaves=12,
)


def _paths(d, prefix=()):
    """Every dotted path of a parsed scenario (tables, arrays and leaves)."""
    for key, value in d.items():
        yield (*prefix, key)
        if isinstance(value, dict):
            yield from _paths(value, (*prefix, key))
        elif isinstance(value, list):
            for i, item in enumerate(value):
                if isinstance(item, dict):
                    yield from _paths(item, (*prefix, key, i))


def _edit(d, path, value):
    node = d
    for key in path[:-1]:
        node = node[key]
    if value is _DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value


_DELETE = object()


@st.composite
def edited_scenarios(draw):
    import copy

    name = draw(st.sampled_from(builtin_names()))
    d = copy.deepcopy(BUILTINS[name])
    for _ in range(draw(st.integers(1, 4))):
        paths = list(_paths(d))
        if not paths:
            break
        path = draw(st.sampled_from(paths))
        choice = draw(st.integers(0, 9))
        if choice == 0:
            _edit(d, path, _DELETE)
        elif choice == 1:  # an unknown key beside a known one
            _edit(d, (*path[:-1], draw(st.text(min_size=1, max_size=8))), draw(values))
        else:
            _edit(d, path, draw(values))
    return d


def _only_value_error(call, *args):
    try:
        result = call(*args)
    except ValueError as exc:
        message = str(exc)
        assert message and "\n" not in message  # one line, for the command line
        return None
    assert isinstance(result, Scenario)
    return result


@FUZZ
@given(edited_scenarios())
def test_edited_tables_give_a_scenario_or_a_value_error(d):
    _only_value_error(scenario_from_dict, d, "fuzz.toml")


@st.composite
def damaged_texts(draw):
    text = builtin_path(draw(st.sampled_from(builtin_names()))).read_text("utf-8").encode()
    how = draw(st.integers(0, 3))
    if how == 0:  # truncated
        return text[: draw(st.integers(0, len(text)))]
    data = bytearray(text)
    for _ in range(draw(st.integers(1, 8))):
        i = draw(st.integers(0, len(data) - 1))
        b = draw(st.integers(0, 255))
        if how == 1:
            data[i] = b
        elif how == 2:
            data.insert(i, b)
        else:
            del data[i]
    return bytes(data)


@FUZZ
@given(damaged_texts())
def test_damaged_files_give_a_scenario_or_a_value_error(tmp_path, data):
    path = tmp_path / "damaged.toml"
    path.write_bytes(data)
    _only_value_error(load_scenario, path)


assignment = st.one_of(
    st.text(max_size=40),
    st.builds(
        lambda key, value: f"{key}={value}",
        st.sampled_from(
            "duration_s plant_dt_s task.force_n surface.normal arm.position.kp pushes.0.t_start_s "
            "pushes.3.x rov.m arm.qd_max_deg_s sensor.seed surface arm q0_deg.7 nomad.tau_s.0 "
            "stability.max_speed arm.force_limit_n arm.cond_stop . a..b".split()
            + [""]
        ),
        st.one_of(
            st.text(max_size=20),
            st.sampled_from(
                "nan inf -inf 1e999 [] [1,2] {} null true 0 -0.0 1e-320 [nan,0,0] 'x'".split()
                + [str(2**1100)]
            ),
        ),
    ),
)


@FUZZ
@given(st.sampled_from(builtin_names()), st.lists(assignment, max_size=3))
def test_overrides_give_a_scenario_or_a_value_error(name, assignments):
    _only_value_error(load_scenario_with_overrides, name, assignments)


def test_the_fuzzed_inputs_include_awkward_toml_types():
    """datetimes and huge integers reach the loader and are refused by name."""
    d = dict(BUILTINS["regulation"], duration_s=datetime.datetime(2020, 1, 1))
    assert "duration_s: expected a number" in _message(d)
    d = dict(BUILTINS["regulation"], duration_s=2**1100)
    assert "duration_s:" in _message(d)


def _message(d):
    try:
        scenario_from_dict(d, "x.toml")
    except ValueError as exc:
        return str(exc)
    raise AssertionError("accepted")
