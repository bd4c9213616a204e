"""The thesis's claims measured on synthetic runs whose answers are known analytically.

``synthetic(name, **overrides)`` builds a Result of the built-in case ``name`` from closed-form
signals that meet every claim of that case; an override replaces one signal (a number, an
array, or a function ``f(t, signals)``) to make one claim fail in a known way.
"""

import math

import numpy as np
import pytest

from uvms.report.claims import Measured, evaluate_claims, thesis_claims
from uvms.scenarios.schema import (
    Q_STAR_DEG,
    ArmSpec,
    PushSpec,
    Scenario,
    SurfaceSpec,
    TaskSpec,
    TimingSpec,
    VehicleSpec,
)
from uvms.sim.result import SIGNALS, Result

DT = 0.007
X_E0 = (0.6855, 0.008, 0.03592)  # (7.1b)
CENTRE = (0.9855, 0.008)  # the cylinder's axis of 7.2
PUSH = (-8.0, -6.0, 0.0)  # N in w: facing it needs heading atan2(6, 8) = 36.87 deg
FACING_DEG = math.degrees(math.atan2(6.0, 8.0))
CASES = ("line-contact", "line-approach", "circle", "regulation", "tracking")


def smooth(t, t0, t1):
    """Cycloidal 0 -> 1 between t0 and t1."""
    tau = np.clip((t - t0) / (t1 - t0), 0.0, 1.0)
    return tau - np.sin(2 * np.pi * tau) / (2 * np.pi)


def envelope(t, push):
    """The raised-cosine push profile of uvms.contact.pushes (0 outside, 1 on the top)."""
    tau = t - push.t_start_s
    edge = np.minimum(tau, push.duration_s - tau)
    inside = (tau >= 0) & (tau < push.duration_s)
    ramp = 0.5 * (1 - np.cos(np.pi * np.clip(edge / push.rise_s, 0, 1)))
    return np.where(inside, ramp, 0.0)


def _plane(x):
    return SurfaceSpec("plane", point=(x, 0.0, 0.0), normal=(-1.0, 0.0, 0.0))


def scenario(name):
    line = TaskSpec("line", (0.0, -0.5, 0.0), timing=TimingSpec(0.0, 20.0), force_n=10.0)
    chapter8 = {
        "arm": ArmSpec(frame="world", selection=(0.0, 0.0, 0.0)),
        "vehicle": VehicleSpec(alignment=True),
    }
    if name == "line-contact":
        return Scenario(name, duration_s=25.0, surface=_plane(0.6755), task=line)
    if name == "line-approach":
        return Scenario(name, duration_s=25.0, surface=_plane(0.7055), task=line)
    if name == "circle":
        cylinder = SurfaceSpec("cylinder", point=(*CENTRE, 0.0), axis=(0, 0, 1), radius=0.3)
        task = TaskSpec("circle", timing=TimingSpec(0.0, 40.0), force_n=10.0)
        return Scenario(name, duration_s=50.0, surface=cylinder, task=task)
    if name == "regulation":
        task = TaskSpec("hold", force_n=0.0)
        push = PushSpec(5.0, 20.0, PUSH, 1.0)
        return Scenario(name, duration_s=30.0, task=task, pushes=(push,), **chapter8)
    if name == "tracking":
        task = TaskSpec("line", (0.0, -0.1, 0.0), timing=TimingSpec(2.0, 15.0), force_n=0.0)
        push = PushSpec(3.0, 15.0, PUSH, 1.0)
        return Scenario(name, duration_s=20.0, task=task, pushes=(push,), **chapter8)
    raise AssertionError(name)


def _line(t, s, x_plane, contact_at):
    path = smooth(t, 0.0, 20.0)
    s["ee_ref_y"] = X_E0[1] - 0.5 * path
    s["ee_y"] = s["ee_ref_y"] + 0.001 * np.sin(np.pi * path)  # lags by up to 1 mm
    s["ee_x"] = np.minimum(X_E0[0] + 0.02 * t, x_plane) if contact_at else np.full_like(t, x_plane)
    grow = 1 - np.exp(-np.maximum(t - contact_at, 0) / 0.5)
    s["force_z"] = np.where(t < contact_at, 0.0, -10.0 * grow)
    s["force_ref_z"] = np.full_like(t, -10.0)
    s["ef_z"] = s["force_ref_z"] - s["force_z"]
    s["penetration"] = np.where(t < contact_at, -0.02 * (contact_at - t), 0.0125 * grow + 1e-4)
    s["ep_x"] = s["ee_ref_x"] - s["ee_x"]
    s["veh_ref_y"] = -0.5 * path
    s["veh_y"] = s["veh_ref_y"]
    s["veh_x"] = -0.1 * (1 - np.exp(-t / 2.0))  # 100 mm behind its reference at the end


def _circle(t, s):
    theta = 2 * np.pi * smooth(t, 0.0, 40.0)
    normal = np.column_stack([-np.cos(theta), -np.sin(theta)])  # outward, at the tool
    tangent = np.column_stack([np.sin(theta), -np.cos(theta)])
    tool = np.array(CENTRE) + 0.3 * normal
    ref = tool + 0.001 * tangent - 0.010 * normal  # 1 mm along the path, 10 mm into it
    s["ee_x"], s["ee_y"] = tool.T
    s["ee_ref_x"], s["ee_ref_y"] = ref.T
    s["force_z"] = -10.0 * (1 - np.exp(-t / 0.3))  # 9 N at 0.3 ln 10 = 0.691 s
    s["force_ref_z"] = np.full_like(t, -10.0)
    s["force_x"] = 0.2 * np.sin(2 * theta)
    s["penetration"] = 0.0125 * (1 - np.exp(-t / 0.3)) + 1e-6
    veh_ref = np.array(CENTRE) + 0.9855 * normal
    s["veh_ref_x"], s["veh_ref_y"] = veh_ref.T
    s["veh_x"] = s["veh_ref_x"] + 0.1 * np.exp(-(((t - 7.0) / 2.0) ** 2))  # 100 mm at 7 s
    s["veh_y"] = s["veh_ref_y"]
    s["veh_yaw"] = s["veh_ref_yaw"] = theta


def _pushed(t, s, push, path):
    env = envelope(t, push)
    s["push_x"], s["push_y"] = PUSH[0] * env, PUSH[1] * env
    s["veh_force_x"], s["veh_force_y"] = -PUSH[0] * env, -PUSH[1] * env
    s["ee_ref_y"] = X_E0[1] + path
    for c, k in (("x", 0), ("y", 1)):
        s[f"ee_rigid_{c}"] = s[f"ee_ref_{c}"] + 0.001 * env * PUSH[k] / 10.0  # 1 mm
        s[f"ee_{c}"] = s[f"ee_rigid_{c}"]
    turn = 1 - np.exp(-np.maximum(t - push.t_start_s, 0) / 1.5)
    s["veh_yaw"] = np.radians(FACING_DEG) * turn * (env > 0)
    s["veh_ref_yaw"] = s["veh_yaw"]
    s["q1"] = -s["veh_yaw"]
    s["veh_x"] = -0.15 * env  # the vehicle gives way by 150 mm
    s["veh_ref_y"] = path


def _base(name, sc, t):
    s = {n: np.zeros_like(t) for n in SIGNALS}
    s["t"] = t
    for k, q in enumerate(np.radians(Q_STAR_DEG), start=1):
        s[f"q{k}"] = np.full_like(t, q)
    for c, x in zip("xyz", X_E0, strict=True):
        s[f"ee_{c}"] = np.full_like(t, x)
        s[f"ee_ref_{c}"] = np.full_like(t, x)
        s[f"ee_rigid_{c}"] = np.full_like(t, x)
    if name == "line-contact":
        _line(t, s, 0.6755, 0.0)
    elif name == "line-approach":
        _line(t, s, 0.7055, 1.0)
        for k, d in ((2, 2.0), (3, 1.0), (5, 0.5)):  # more stretched than line-contact
            s[f"q{k}"] = s[f"q{k}"] + np.radians(d)
    elif name == "circle":
        _circle(t, s)
    elif name == "regulation":
        _pushed(t, s, sc.pushes[0], 0.0 * t)
    elif name == "tracking":
        _pushed(t, s, sc.pushes[0], -0.1 * smooth(t, 2.0, 15.0))
    return s


def synthetic(name, **overrides):
    """A Result of built-in case ``name`` meeting all its claims, with signals overridden."""
    sc = scenario(name)
    t = np.arange(0.0, sc.duration_s + DT / 2, DT)
    s = _base(name, sc, t)
    for key, value in overrides.items():
        assert key in SIGNALS, key
        v = value(t, dict(s)) if callable(value) else value
        s[key] = np.broadcast_to(np.asarray(v, dtype=float), t.shape).copy()
    data = np.column_stack([s[n] for n in SIGNALS])
    return Result(sc, data, tuple(SIGNALS), meta={"q_star_deg": list(Q_STAR_DEG)})


def all_results(**replaced):
    results = {name: synthetic(name) for name in CASES}
    results.update(replaced)
    return results


def measured(results, cid):
    return {c.id: m for c, m in evaluate_claims(results)}[cid]


# --- the claim list ---------------------------------------------------------------------------


def test_twenty_claims_with_their_cases_and_tolerances():
    claims = thesis_claims()
    assert [c.id for c in claims] == [f"C{k}" for k in range(1, 21)]
    per_case = {name: sum(c.case == name for c in claims) for name in CASES}
    assert per_case == {
        "line-contact": 5,
        "line-approach": 4,
        "circle": 5,
        "regulation": 4,
        "tracking": 2,
    }
    assert all(c.tolerance and c.thesis_value and c.text for c in claims)
    assert {c.id: c.needs for c in claims}["C9"] == ("line-approach", "line-contact")


def test_every_claim_passes_on_runs_that_meet_it():
    results = all_results()
    evaluated = evaluate_claims(results)
    assert [m.status for _, m in evaluated] == ["PASS"] * 20
    for claim, m in evaluated:
        assert m.tolerance_text == claim.tolerance


# analytic values of the synthetic runs: (claim, value, absolute tolerance)
KNOWN_VALUES = [
    ("C1", 10.0, 1e-6),  # 10 (1 - e^{-t/0.5}) averaged over 20..25 s
    ("C2", 10.0, 1e-9),  # 0.6855 - 0.6755, in mm
    ("C3", 0.0, 1e-9),  # the tool is on the plane, mm
    ("C4", 100.0 * (1 - 2 * (math.exp(-10) - math.exp(-12.5)) / 5), 0.05),  # mm
    ("C5", -500.0, 1e-6),  # mm
    ("C6", 1.0, DT),  # s
    ("C8", -20.0, 1e-9),  # mm
    ("C9", 0.5, 1e-9),  # min(2, 1, 0.5) deg
    ("C10", 1.0, 1e-6),  # mm: the 10 mm along the normal is not tangential
    ("C11", 10.0, 1e-3),  # N
    ("C12", 0.2, 0.002),  # N, the amplitude of 0.2 sin(2 theta), averaged over 0.25 s
    ("C13", 0.0, 1e-6),  # ratio end / max
    ("C14", 0.0, 1e-9),  # deg
    ("C15", 1.0, 1e-6),  # mm
    ("C16", 150.0, 1e-3),  # 150 mm / 1 mm
    ("C17", 0.0, 1e-3),  # deg from facing the push
    ("C18", 0.0, 1e-9),  # deg
    ("C19", -100.0, 1e-6),  # mm
]


@pytest.mark.parametrize(("cid", "value", "atol"), KNOWN_VALUES)
def test_measured_values_match_the_analytic_answers(cid, value, atol):
    assert measured(all_results(), cid).value == pytest.approx(value, abs=atol)


def test_time_to_reach_9_newtons_on_the_circle():
    text = measured(all_results(), "C11").value_text
    reach = float(text.split("reached ")[1].split(" s")[0])
    assert reach == pytest.approx(0.3 * math.log(10), abs=DT)


# --- failures ---------------------------------------------------------------------------------


def _one_row_off_plane(t, s):
    p = s["penetration"].copy()
    p[len(t) // 2] = 0.0
    return p


def _noise(t, s):
    return np.random.default_rng(1).normal(0.0, 0.03, t.size)  # noise alone, no real f_x


FAILING = [
    ("C1", "line-contact", {"force_z": -8.0}, 8.0),
    ("C2", "line-contact", {"ee_x": 0.6735}, 12.0),
    ("C3", "line-contact", {"ee_x": 0.6775}, 2.0),
    ("C3", "line-contact", {"penetration": _one_row_off_plane}, 0.0),
    ("C4", "line-contact", {"veh_x": -0.01}, 10.0),
    ("C5", "line-contact", {"ee_y": lambda t, s: X_E0[1] - 0.45 * smooth(t, 0, 20)}, -450.0),
    ("C5", "line-contact", {"ee_y": lambda t, s: s["ee_y"] + 0.006 * (t > 10)}, -494.0),
    ("C6", "line-approach", {"penetration": lambda t, s: t - 2.9995}, 3.003),
    ("C6", "line-approach", {"penetration": -1.0}, math.inf),
    ("C7", "line-approach", {"force_z": -9.0}, 9.0),
    ("C8", "line-approach", {"ee_x": X_E0[0] + 0.018}, -18.0),
    ("C9", "line-approach", {"q5": math.radians(Q_STAR_DEG[4])}, 0.0),
    ("C10", "circle", {"ee_ref_x": lambda t, s: s["ee_ref_x"] + 0.008 * (t > 5)}, None),
    ("C11", "circle", {"force_z": lambda t, s: -10.0 * (1 - np.exp(-t / 2.0))}, None),
    ("C11", "circle", {"force_z": -9.0}, 9.0),
    ("C12", "circle", {"force_x": 0.0}, 0.0),
    ("C12", "circle", {"force_x": _noise}, None),
    ("C13", "circle", {"veh_x": lambda t, s: s["veh_ref_x"] + 0.2 * t / 50}, None),
    ("C14", "circle", {"q2": math.radians(Q_STAR_DEG[1] + 10.0)}, 10.0),
    ("C15", "regulation", {"ee_rigid_x": lambda t, s: s["ee_rigid_x"] - 0.002 * (t > 10)}, None),
    ("C16", "regulation", {"veh_x": 0.0, "veh_y": 0.0}, 0.0),
    ("C17", "regulation", {"veh_yaw": 0.0}, -FACING_DEG),
    ("C17", "regulation", {"veh_yaw": lambda t, s: -s["veh_yaw"]}, -2 * FACING_DEG),
    ("C18", "regulation", {"q1": 0.0}, FACING_DEG),
    ("C19", "tracking", {"ee_rigid_y": lambda t, s: s["ee_rigid_y"] + 0.003 * (t > 8)}, None),
    ("C20", "tracking", {"veh_yaw": 0.0}, -FACING_DEG),
]


@pytest.mark.parametrize(("cid", "case", "overrides", "value"), FAILING)
def test_claims_fail_on_runs_that_miss_them(cid, case, overrides, value):
    m = measured(all_results(**{case: synthetic(case, **overrides)}), cid)
    assert m.status == "FAIL"
    assert m.passed is False
    if value is not None:
        assert m.value == pytest.approx(value, abs=1e-3)


def test_noise_alone_would_pass_an_unsmoothed_px_check():
    # the reason C12 averages force_x: the raw noise of the failing case above exceeds 0.05 N
    r = synthetic("circle", force_x=_noise)
    assert np.abs(r["force_x"]).max() > 0.05
    assert measured(all_results(circle=r), "C12").value < 0.05


def test_slow_force_fails_on_time_not_on_the_mean():
    m = measured(
        all_results(circle=synthetic("circle", force_z=lambda t, s: -10 * (1 - np.exp(-t / 2)))),
        "C11",
    )
    assert m.value == pytest.approx(10.0, abs=0.5)  # the mean alone would pass
    assert m.status == "FAIL"


def test_vehicle_error_largest_after_the_motion_fails_recovery():
    r = synthetic("circle", veh_x=lambda t, s: s["veh_ref_x"] + 0.2 * t / 50)
    m = measured(all_results(circle=r), "C13")
    assert f"max 200.0 mm at t = {r.t[-1]:.2f} s" in m.value_text


# --- not run ----------------------------------------------------------------------------------


def test_claims_of_missing_cases_are_not_run():
    evaluated = evaluate_claims({"line-contact": synthetic("line-contact")})
    status = {c.id: m.status for c, m in evaluated}
    assert [status[f"C{k}"] for k in range(1, 6)] == ["PASS"] * 5
    assert all(status[f"C{k}"] == "NOT RUN" for k in range(6, 21))
    m = next(m for c, m in evaluated if c.id == "C6")
    assert m.passed is None and math.isnan(m.value) and m.value_text == "not run"


def test_cross_case_claim_needs_both_cases():
    status = {
        c.id: m.status for c, m in evaluate_claims({"line-approach": synthetic("line-approach")})
    }
    assert status["C9"] == "NOT RUN"
    assert status["C6"] == status["C7"] == status["C8"] == "PASS"


def test_status_words():
    assert Measured("", 1.0, "", True).status == "PASS"
    assert Measured("", 1.0, "", False).status == "FAIL"
    assert Measured("", math.nan, "", None).status == "NOT RUN"


def test_a_run_without_rows_fails_its_claims():
    r = synthetic("circle")
    empty = Result(r.scenario, r.data[:0], r.names)
    status = {c.id: m.status for c, m in evaluate_claims(all_results(circle=empty))}
    assert [status[f"C{k}"] for k in range(10, 15)] == ["FAIL"] * 5
    assert status["C1"] == "PASS"
