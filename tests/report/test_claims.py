"""The thesis's claims measured on synthetic runs whose answers are known analytically.

``synthetic(name, **overrides)`` builds a Result of the built-in case ``name`` from closed-form
signals that meet every claim of that case; an override replaces one signal (a number, an
array, or a function ``f(t, signals)``) to make one claim fail in a known way.
"""

import dataclasses
import functools
import math

import numpy as np
import pytest
from scipy.optimize import least_squares

import uvms
from uvms.arms import zebra_zero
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
K = 800.0  # N/m, the tip's stiffness (D.3), the scenarios' default
PRESS = 10.0 / K  # m: the depth of the rigid tool point that gives 10 N
# table 7.2's force gain sampled every 7 ms tick: e falls by 1 - K |Kp_f| T per tick
RATE_7_2 = -math.log(1.0 - K * 0.005 * DT) / DT  # 1/s, 4.057 (K |Kp_f| = 4)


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
    """Plane x = x_plane, material at x > x_plane. line-contact (contact_at = 0): the rigid
    point starts 1 mm short of PRESS and goes to it with time constant 0.1 s; line-approach: it
    moves at 20 mm/s, touches at contact_at and presses in as 1 - exp(-RATE_7_2 (t - contact_at)).
    """
    path = smooth(t, 0.0, 20.0)
    s["ee_ref_y"] = X_E0[1] - 0.5 * path
    s["ee_y"] = s["ee_ref_y"] + 0.001 * np.sin(np.pi * path)  # lags by up to 1 mm
    if contact_at:
        depth = np.where(
            t < contact_at,
            -0.02 * (contact_at - t),
            PRESS * (1 - np.exp(-RATE_7_2 * np.maximum(t - contact_at, 0))),
        )
    else:
        depth = PRESS - 0.001 * np.exp(-t / 0.1)
    s["penetration"] = depth
    s["ee_rigid_x"] = x_plane + depth
    s["ee_x"] = np.minimum(s["ee_rigid_x"], x_plane)
    s["force_z"] = -K * np.maximum(depth, 0.0)
    s["force_ref_z"] = np.full_like(t, -10.0)
    s["ef_z"] = s["force_ref_z"] - s["force_z"]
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


def _rotation_error(R_target, R):
    """Rotation vector (3,) taking R to R_target, from scipy."""
    from scipy.spatial.transform import Rotation

    return Rotation.from_matrix(R_target @ R.T).as_rotvec()


@functools.cache
def pressed_posture_deg(depth_m=PRESS):
    """(6,) deg: q* with the tool point moved depth_m along its axis, orientation kept; found
    by scipy's least squares on the forward kinematics (independent of the claim's Newton)."""
    arm = zebra_zero()
    q_star = np.radians(Q_STAR_DEG)
    T0 = arm.fk(q_star)
    target = T0[:3, 3] + depth_m * T0[:3, 2]

    def residual(q):
        T = arm.fk(q)
        return np.concatenate([T[:3, 3] - target, _rotation_error(T0[:3, :3], T[:3, :3])])

    sol = least_squares(residual, q_star, xtol=1e-15, ftol=1e-15, gtol=1e-15)
    assert np.max(np.abs(residual(sol.x))) < 1e-12
    return tuple(np.degrees(sol.x))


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
        for k, q in enumerate(np.radians(pressed_posture_deg()), start=1):
            s[f"q{k}"] = np.full_like(t, q)  # the vehicle at its reference, the tip pressed in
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
    ("C2", 10.0 - 1e3 * PRESS, 1e-6),  # 0.6855 - 0.6755 - 0.0125, in mm
    ("C3", 1.0, 1e-9),  # mm: the initial 1 mm short of the press, at t = t_start = 0
    ("C4", 100.0 * (1 - 2 * (math.exp(-10) - math.exp(-12.5)) / 5), 0.05),  # mm
    ("C5", -500.0, 1e-6),  # mm
    ("C6", 1.0, DT),  # s
    ("C8", RATE_7_2, 1e-6),  # 1/s: the exponential the run's depth follows
    ("C9", 0.5, 1e-9),  # min(2, 1, 0.5) deg
    ("C10", 1.0, 1e-6),  # mm: the 10 mm along the normal is not tangential
    ("C11", 10.0, 1e-3),  # N
    ("C12", 0.2, 0.002),  # N, the amplitude of 0.2 sin(2 theta), averaged over 0.25 s
    ("C13", 0.0, 1e-6),  # ratio end / max
    ("C14", 0.0, 1e-6),  # deg: q is the pressed posture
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


def _slower_press(t, s):
    """line-approach's press at half the rate of table 7.2."""
    return np.where(t < 1.0, s["penetration"], PRESS * (1 - np.exp(-RATE_7_2 / 2 * (t - 1.0))))


def _stuck_press(t, s):
    """line-approach's tip touching and staying 1 mm deep: the force error never decays."""
    return np.where(t < 1.0, s["penetration"], 0.001)


def _noise(t, s):
    return np.random.default_rng(1).normal(0.0, 0.03, t.size)  # noise alone, no real f_x


FAILING = [
    ("C1", "line-contact", {"force_z": -8.0}, 8.0),
    ("C2", "line-contact", {"ee_rigid_x": lambda t, s: s["ee_rigid_x"] + 0.001}, -3.5),
    ("C2", "line-contact", {"ee_rigid_x": X_E0[0]}, 0.0),  # the tip never pressed in
    ("C3", "line-contact", {"penetration": lambda t, s: s["penetration"] - 0.002 * (t > 10)}, 2.0),
    ("C3", "line-contact", {"penetration": _one_row_off_plane}, None),
    ("C4", "line-contact", {"veh_x": -0.01}, 10.0),
    ("C5", "line-contact", {"ee_y": lambda t, s: X_E0[1] - 0.45 * smooth(t, 0, 20)}, -450.0),
    ("C5", "line-contact", {"ee_y": lambda t, s: s["ee_y"] + 0.006 * (t > 10)}, -494.0),
    ("C6", "line-approach", {"penetration": lambda t, s: t - 2.9995}, 3.003),
    ("C6", "line-approach", {"penetration": -1.0}, math.inf),
    ("C7", "line-approach", {"force_z": -9.0}, 9.0),
    ("C8", "line-approach", {"penetration": _slower_press}, RATE_7_2 / 2),
    ("C8", "line-approach", {"penetration": _stuck_press}, 0.0),
    ("C9", "line-approach", {"q5": math.radians(Q_STAR_DEG[4])}, 0.0),
    ("C10", "circle", {"ee_ref_x": lambda t, s: s["ee_ref_x"] + 0.008 * (t > 5)}, None),
    ("C11", "circle", {"force_z": lambda t, s: -10.0 * (1 - np.exp(-t / 2.0))}, None),
    ("C11", "circle", {"force_z": -9.0}, 9.0),
    ("C12", "circle", {"force_x": 0.0}, 0.0),
    ("C12", "circle", {"force_x": _noise}, None),
    ("C13", "circle", {"veh_x": lambda t, s: s["veh_ref_x"] + 0.2 * t / 50}, None),
    (
        "C14",
        "circle",
        {"q2": math.radians(Q_STAR_DEG[1] + 10.0)},
        10.0 + Q_STAR_DEG[1] - pressed_posture_deg()[1],
    ),
    ("C14", "circle", {"q3": math.radians(pressed_posture_deg()[2] - 6.0)}, 6.0),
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


# --- margins ----------------------------------------------------------------------------------


def test_margin_is_the_distance_inside_the_tolerance():
    m = measured(all_results(), "C1")  # 10 N exactly against 10 +- 0.5 N
    assert m.margin == pytest.approx(1.0, abs=1e-6)
    assert m.margin_text == "0.5 N"
    assert m.value_text.endswith("; margin 0.5 N")
    bad = measured(all_results(**{"line-contact": synthetic("line-contact", force_z=-8.0)}), "C1")
    assert bad.margin == pytest.approx((0.5 - 2.0) / 0.5)  # 1.5 N outside
    assert bad.margin_text == "-1.5 N"


def test_margin_of_a_two_condition_rule_is_the_tighter_one():
    # C11: mean 10 N (margin 0.5 N of 0.5) and 9 N reached at 0.3 ln 10 s (margin ~1.3 s of 2)
    m = measured(all_results(), "C11")
    reach = 0.3 * math.log(10)
    assert m.margin == pytest.approx((2.0 - reach) / 2.0, abs=DT / 2.0)


def test_every_passing_claim_has_a_positive_margin_and_every_failing_one_not():
    for _, m in evaluate_claims(all_results()):
        assert m.margin > 0.0 and m.margin_text
    for cid, case, overrides, _ in FAILING:
        m = measured(all_results(**{case: synthetic(case, **overrides)}), cid)
        assert not m.margin > 0.0, cid


# --- the replaced claims on real runs: they fail when the controller is wrong ------------------


@functools.cache
def run(case, tip_stiffness=None, force_kp=None, vehicle_ki=None):
    """A simulated built-in case, with the tip's stiffness, the force loop's Kp (force_kp;
    Ki sits inside the bracket of (6.6), so the whole law scales) or the vehicle's Ki replaced."""
    sc = uvms.load_scenario(case)
    if tip_stiffness is not None:
        sc = dataclasses.replace(sc, tip_stiffness=tip_stiffness)
    if force_kp is not None:
        force = dataclasses.replace(sc.arm.force, kp=(0.0, 0.0, force_kp))
        sc = dataclasses.replace(sc, arm=dataclasses.replace(sc.arm, force=force))
    if vehicle_ki is not None:
        gains = dataclasses.replace(sc.vehicle.gains, ki=(vehicle_ki,) * 3)
        sc = dataclasses.replace(sc, vehicle=dataclasses.replace(sc.vehicle, gains=gains))
    return uvms.simulate(sc)


def on_run(cid, case, **changes):
    claim = next(c for c in thesis_claims() if c.id == cid)
    return evaluate_claims({case: run(case, **changes)}, [claim])[0][1]


def q_end_deg(r):
    return np.degrees([r[f"q{k}"][-1] for k in range(1, 7)])


@pytest.mark.parametrize("tip_stiffness", [None, 720.0])
def test_replaced_claims_pass_on_the_thesis_cases(tip_stiffness):
    # the thesis's tip (800 N/m) and one 10 % softer: every new rule predicts from K
    for cid, case in (("C2", "line-contact"), ("C3", "line-contact"), ("C8", "line-approach")):
        m = on_run(cid, case, tip_stiffness=tip_stiffness)
        assert m.status == "PASS" and m.margin > 0.5, (cid, m.value_text)
    assert on_run("C14", "circle", tip_stiffness=tip_stiffness).margin > 0.5


def test_rigid_point_depth_is_the_force_over_k():
    k = 720.0
    m = on_run("C2", "line-contact", tip_stiffness=k)
    assert m.value == pytest.approx(10.0 - 1e3 * 10.0 / k, abs=0.1)  # 10 - 13.89 mm


def test_without_force_control_the_tip_stays_where_it_started():
    # zero force gains: the rigid point stays 10 mm deep (8 N), 2.5 mm short of the press
    for cid in ("C2", "C3"):
        m = on_run(cid, "line-contact", force_kp=0.0)
        assert m.status == "FAIL", cid
    r = run("line-contact", force_kp=0.0)
    assert on_run("C2", "line-contact", force_kp=0.0).value == pytest.approx(0.0, abs=0.1)
    # the deformed tip's x error, the old C2, is 10 mm all the same: it could not fail
    deformed = 1e3 * np.mean((r["ee_ref_x"] - r["ee_x"])[r.t > r.t[-1] - 5.0])
    assert deformed == pytest.approx(10.0, abs=0.05)
    assert on_run("C8", "line-approach", force_kp=0.0).status == "FAIL"


def test_a_force_gain_k_times_too_small_fails_the_press():
    # the force error decaying at |Kp_f| as (5.10c) is printed, not at K |Kp_f|
    m = on_run("C3", "line-contact", force_kp=-0.05 / K)
    assert m.status == "FAIL" and m.value > 2.0  # mm: still about 2.4 mm short during the motion


@pytest.mark.parametrize("factor", [0.5, 2.0])
def test_force_decay_fails_with_a_force_gain_of_the_wrong_magnitude(factor):
    m = on_run("C8", "line-approach", force_kp=-0.005 * factor)
    assert m.status == "FAIL"
    assert (m.value > RATE_7_2) == (factor > 1.0)  # it measures the gain used
    assert on_run("C7", "line-approach", force_kp=-0.005 * factor).status == "PASS"  # C7 can't


def test_c14_softer_tip_fails_only_the_old_rule():
    # the old rule, max |q - q*| over q1..q3 < 5 deg, fails at 720 N/m: the press's own
    # deflection grows as 1/K (4.10 -> 4.57 deg on q3) while the vehicle's share stays 0.83 deg
    r = run("circle", tip_stiffness=720.0)
    old = np.abs(q_end_deg(r) - Q_STAR_DEG)[:3].max()
    assert old > 5.0
    m = on_run("C14", "circle", tip_stiffness=720.0)
    assert m.status == "PASS"
    assert m.value == pytest.approx(on_run("C14", "circle").value, abs=0.05)


def test_c14_fails_when_the_vehicle_does_not_come_back():
    # a quarter of table 7.3's vehicle Ki: the vehicle ends 54 mm off its reference; its error
    # happens to cancel the press's deflection, so the old rule (|q - q*| < 5 deg) passes it
    r = run("circle", vehicle_ki=0.05)
    assert np.abs(q_end_deg(r) - Q_STAR_DEG)[:3].max() < 5.0
    assert on_run("C14", "circle", vehicle_ki=0.05).status == "FAIL"
