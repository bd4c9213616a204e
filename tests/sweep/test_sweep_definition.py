"""Sweep definitions: --param parsing, grid expansion, Monte-Carlo draws, the digest."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uvms.scenarios import (
    apply_overrides,
    load_scenario,
    scenario_from_dict,
    scenario_to_toml,
)
from uvms.sweep import Spreads, SweepDefinition, draw, parse_param
from uvms.sweep.montecarlo import parse_spread, perturbation_columns


@pytest.fixture(scope="module")
def base_toml():
    return scenario_to_toml(load_scenario("line-contact"))


def _scenario(base_toml, overrides):
    import tomllib

    return scenario_from_dict(apply_overrides(tomllib.loads(base_toml), overrides))


# --- --param ---------------------------------------------------------------------------------


def test_parse_param_gives_linspace_and_integer_ranges():
    p = parse_param("arm.force.kp.2=-0.02:-0.1:5")
    assert p.key == "arm.force.kp.2"
    np.testing.assert_allclose(p.values(), [-0.02, -0.04, -0.06, -0.08, -0.1])  # descending
    s = parse_param("sensor.seed=0:9:10")
    assert s.values() == tuple(range(10)) and all(type(v) is int for v in s.values())
    # integer ends but a fractional step: floats
    assert parse_param("tip_stiffness=400:1000:4").values() == (400.0, 600.0, 800.0, 1000.0)
    assert parse_param("tip_stiffness=400:500:3").values() == (400.0, 450.0, 500.0)
    assert parse_param("duration_s=2:2:1").values() == (2,)


@pytest.mark.parametrize(
    "text, needle",
    [
        ("tip_stiffness=a:2:3", "LO and HI must be finite numbers"),
        ("tip_stiffness=1:2:0", "N must be an integer >= 1"),
        ("tip_stiffness=1:2:x", "N must be an integer >= 1"),
        ("tip_stiffness=1:2", "expected KEY=LO:HI:N"),
        ("tip_stiffness", "expected KEY=LO:HI:N"),
        ("tip_stiffness=1:2:1", "N = 1 needs LO == HI"),
        ("tip_stiffness=1:inf:3", "LO and HI must be finite numbers"),
    ],
)
def test_parse_param_rejects_bad_ranges_naming_the_parameter(text, needle):
    with pytest.raises(ValueError, match=needle) as exc:
        parse_param(text)
    assert "tip_stiffness" in str(exc.value)


def test_check_names_a_parameter_the_scenario_rejects(base_toml):
    for text, needle in (
        ("arm.force.kq=1:2:2", "arm.force.kq"),  # unknown key
        ("tip_stiffness=-5:5:3", "tip_stiffness"),  # the schema rejects K <= 0
        ("arm.force.kp=1:2:2", "expected an array"),  # a vector field set to a number
    ):
        definition = SweepDefinition(base_toml, (parse_param(text),))
        with pytest.raises(ValueError, match=needle) as exc:
            definition.check()
        assert str(exc.value).startswith(f"--param {text.split('=')[0]}")


def test_definition_rejects_duplicates_and_empty_sweeps(base_toml):
    p = parse_param("tip_stiffness=400:800:2")
    with pytest.raises(ValueError, match="tip_stiffness: given more than once"):
        SweepDefinition(base_toml, (p, p))
    with pytest.raises(ValueError, match="nothing to sweep"):
        SweepDefinition(base_toml)
    with pytest.raises(ValueError, match="--monte-carlo"):
        SweepDefinition(base_toml, monte_carlo=-1)


# --- grid expansion --------------------------------------------------------------------------


def test_grid_is_the_full_product_first_parameter_outermost(base_toml):
    a = parse_param("tip_stiffness=400:1200:3")
    b = parse_param("arm.force.kp.2=-0.05:-0.1:2")
    definition = SweepDefinition(base_toml, (a, b))
    runs = list(definition.runs())
    assert definition.n_runs == len(runs) == 6
    assert [r.run_id for r in runs] == [f"{i:04d}" for i in range(6)]
    expected = [(k, kp) for k in (400.0, 800.0, 1200.0) for kp in (-0.05, -0.1)]
    assert [(r.values["tip_stiffness"], r.values["arm.force.kp.2"]) for r in runs] == expected
    for run, (k, kp) in zip(runs, expected, strict=True):
        s = _scenario(base_toml, run.overrides)
        assert s.tip_stiffness == k
        assert s.arm.force.kp == (0.0, 0.0, kp)  # the other entries untouched
        assert s.rov.m == (215.0, 265.0, 80.0)


def test_digest_is_stable_and_changes_with_the_definition(base_toml):
    p = parse_param("tip_stiffness=400:800:2")
    d1 = SweepDefinition(base_toml, (p,))
    assert (
        d1.digest()
        == SweepDefinition(base_toml, (parse_param("tip_stiffness=400:800:2"),)).digest()
    )
    others = [
        SweepDefinition(base_toml, (parse_param("tip_stiffness=400:800:3"),)),
        SweepDefinition(base_toml.replace("duration_s = 25.0", "duration_s = 5.0"), (p,)),
        SweepDefinition(base_toml, (p,), monte_carlo=2),
        SweepDefinition(base_toml, (p,), monte_carlo=2, seed=1),
        SweepDefinition(base_toml, (p,), monte_carlo=2, spreads=Spreads(rov_m=0.3)),
    ]
    digests = {d.digest() for d in [d1, *others]}
    assert len(digests) == 6


# --- Monte-Carlo -----------------------------------------------------------------------------


def test_draws_are_seeded_reproducible_and_independent_of_their_number(base_toml):
    d5 = SweepDefinition(base_toml, monte_carlo=5, seed=7)
    d3 = SweepDefinition(base_toml, monte_carlo=3, seed=7)
    again = list(SweepDefinition(base_toml, monte_carlo=5, seed=7).runs())
    r5, r3 = list(d5.runs()), list(d3.runs())
    assert [r.overrides for r in r5] == [r.overrides for r in again]
    assert [r.overrides for r in r5[:3]] == [r.overrides for r in r3]
    other = list(SweepDefinition(base_toml, monte_carlo=5, seed=8).runs())
    assert all(a.values["rov.m.0"] != b.values["rov.m.0"] for a, b in zip(r5, other, strict=True))
    assert len({r.values["sensor.seed"] for r in r5}) == 5  # a fresh noise seed per draw


def test_draws_respect_the_spreads_and_apply_as_recorded(base_toml):
    base = load_scenario("line-contact")
    spreads = Spreads(
        rov_m=0.1,
        rov_d_lin=0.2,
        rov_d_quad=0.3,
        tip_stiffness=0.25,
        sensor_noise_std=0.5,
        surface_point_m=0.004,
        surface_tilt_deg=3.0,
    )
    n = np.array(base.surface.normal)
    for i in range(150):
        values, overrides = draw(base, spreads, 3, i)
        for name, spread in (("m", 0.1), ("d_lin", 0.2), ("d_quad", 0.3)):
            nominal = np.array(getattr(base.rov, name))
            v = np.array([values[f"rov.{name}.{j}"] for j in range(3)])
            assert np.all(np.abs(v / nominal - 1) <= spread)
        assert abs(values["tip_stiffness"] / base.tip_stiffness - 1) <= 0.25
        noise = np.array([values[f"sensor.noise_std.{j}"] for j in range(6)])
        assert np.all(np.abs(noise / np.array(base.sensor.noise_std) - 1) <= 0.5)
        point = np.array([values[f"surface.point.{j}"] for j in range(3)])
        assert np.all(np.abs(point - np.array(base.surface.point)) <= 0.004)
        normal = np.array([values[f"surface.normal.{j}"] for j in range(3)])
        angle = math.degrees(math.acos(min(1.0, float(n @ normal))))
        assert 0 <= values["surface.tilt_deg"] <= 3.0
        assert angle == pytest.approx(values["surface.tilt_deg"], abs=1e-6)
        s = _scenario(base_toml, overrides)  # what the worker runs is what the table says
        assert s.rov.d_quad == pytest.approx([values[f"rov.d_quad.{j}"] for j in range(3)])
        assert s.tip_stiffness == pytest.approx(values["tip_stiffness"])
        assert s.surface.normal == pytest.approx(normal)
        assert s.sensor.seed == values["sensor.seed"]
    assert set(values) == set(perturbation_columns({"surface": {"kind": "plane"}}))


def test_the_draws_fill_their_spreads():
    """Uniform draws: over 400 draws the extreme relative changes come near the spread."""
    base = load_scenario("line-contact")
    k = np.array([draw(base, Spreads(), 0, i)[0]["tip_stiffness"] for i in range(400)])
    rel = k / base.tip_stiffness - 1
    assert rel.min() < -0.19 and rel.max() > 0.19  # default spread 0.20
    assert abs(rel.mean()) < 0.03  # centred: std of the mean 0.2/sqrt(3 * 400) = 0.006


def test_a_zero_spread_leaves_its_quantity_and_the_others_draws_alone():
    base = load_scenario("line-contact")
    a, _ = draw(base, Spreads(), 5, 2)
    b, _ = draw(base, Spreads(rov_m=0.0, surface_tilt_deg=0.0), 5, 2)
    assert [b[f"rov.m.{j}"] for j in range(3)] == list(base.rov.m)
    assert b["surface.tilt_deg"] == 0.0
    assert [b[f"surface.normal.{j}"] for j in range(3)] == pytest.approx(base.surface.normal)
    for key in ("tip_stiffness", "rov.d_lin.1", "surface.point.0", "sensor.seed"):
        assert a[key] == b[key]


def test_grid_and_monte_carlo_combine(base_toml):
    p = parse_param("tip_stiffness=400:800:2")
    definition = SweepDefinition(base_toml, (p,), monte_carlo=3, seed=1)
    runs = list(definition.runs())
    assert len(runs) == 6
    assert [r.values["tip_stiffness"] for r in runs] == [400.0] * 3 + [800.0] * 3
    # the same draws at each grid point, perturbing around that point's value
    for i in range(3):
        lo, hi = (
            _scenario(base_toml, runs[i].overrides),
            _scenario(base_toml, runs[3 + i].overrides),
        )
        assert lo.rov.m == hi.rov.m
        assert hi.tip_stiffness == pytest.approx(2 * lo.tip_stiffness)
    assert "tip_stiffness" in definition.param_columns()
    assert definition.param_columns().count("tip_stiffness") == 1


@pytest.mark.parametrize(
    "text, needle",
    [
        ("rov.m=1.5", r"must be in \[0, 1\)"),
        ("rov.m=-0.1", r"must be in \[0, 1\)"),
        ("surface.tilt_deg=95", "must be in"),
        ("surface.point=x", "expected a number"),
        ("rov.mass=0.1", "expected NAME=VALUE"),
    ],
)
def test_bad_spreads_are_refused_naming_them(text, needle):
    with pytest.raises(ValueError, match=needle):
        Spreads().replace(dict([parse_spread(text)]))
