"""The compiled engine against the Python engine (the reference), and the engine choice.

Agreement: every logged signal over the whole run, the meta numbers and the stop state. Both
engines do the same arithmetic in the same order up to the summation order of NumPy's small
matrix products and LAPACK's 3x3 solves, and draw the same sensor noise (the compiled engine
is handed the Python sensor's own PCG64 sequence), so the runs differ only by rounding carried
round a stable loop: measured 1e-12 or less on every signal (m, N, rad, rad/s). The tolerance
is 1e-9 in those units, with one exception: ``ori_err`` = acos((trace - 1) / 2) near zero
angle turns a rounding of the trace (1e-16) into sqrt(2e-16) ~ 1e-8 rad, so it is compared
to 1e-7 rad. line-contact is compared over its full 25 s, the other built-ins over their
first seconds (4-6.5 s: contact, motion and push onsets included; the Python engine takes
~0.7 s per simulated second). Timing is never asserted here (see benchmarks/).
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from uvms.arms import zebra_zero
from uvms.arms.zebra_zero import ZebraZero, ZebraZeroParams, wrist_ik
from uvms.control.kinematic import dls_solve, quaternion_error
from uvms.frames import Mounting
from uvms.scenarios import builtin_names, load_scenario
from uvms.sim import SIGNALS, simulate
from uvms.sim.compiled import resolve_engine, unsupported_option
from uvms.sim.compiled.layout import COLUMNS

TOL = 1e-9
TOL_ORI = 1e-7


def _assert_agree(a, b) -> None:
    assert a.names == b.names
    assert a.data.shape == b.data.shape
    assert (a.complete, a.stop_reason) == (b.complete, b.stop_reason)
    for k in a.meta:
        if k != "wall_time_s":
            assert np.allclose(a.meta[k], b.meta[k], rtol=0, atol=TOL), k
    assert set(a.meta) == set(b.meta)
    for i, name in enumerate(a.names):
        x, y = a.data[:, i], b.data[:, i]
        assert np.array_equal(np.isnan(x), np.isnan(y)), name
        tol = TOL_ORI if name == "ori_err" else TOL
        err = np.nanmax(np.abs(x - y), initial=0.0)
        assert err <= tol, f"{name}: {err:.3g} > {tol:g}"


def _both(s, **kw):
    return simulate(s, engine="python", **kw), simulate(s, engine="compiled", **kw)


def _short(name: str, duration: float):
    s = load_scenario(name)
    return dataclasses.replace(s, duration_s=min(duration, s.duration_s))


def test_columns_are_every_signal():
    assert sorted(COLUMNS) == sorted(SIGNALS)


# seconds compared per built-in: past the contact (line-approach touches at 0.9 s), the
# motion's start and the push onsets (tracking 3 s, regulation 5 s, 2 s rises)
SHORT = {"line-approach": 4.0, "circle": 4.0, "regulation": 6.5, "tracking": 4.5}


@pytest.mark.parametrize("name", sorted(SHORT))
def test_builtins_agree_short(name):
    _assert_agree(*_both(_short(name, SHORT[name])))


def test_line_contact_agrees_full_length():
    a, b = _both(load_scenario("line-contact"))
    assert b.t[-1] > 25.0 - 0.007
    _assert_agree(a, b)


def test_options_no_builtin_uses_agree():
    """Hysteresis, first-order joints, feed-forward, a quintic path, force ramp, bias and a
    sensor that saturates, a slowed command near cond_slow, a moved mounting, other links and
    the optimal q* (which drives the arm far from q0: DLS and joint limits are reached)."""
    s = _short("line-contact", 2.5)
    task = dataclasses.replace(
        s.task, force_ramp_s=0.5,
        timing=dataclasses.replace(s.task.timing, profile="quintic", t_start_s=0.2, t_end_s=2.2),
    )  # fmt: skip
    s = dataclasses.replace(
        s,
        task=task,
        arm=dataclasses.replace(
            s.arm, joint_model="first_order", velocity_feedforward=True,
            cond_slow=4.5, cond_stop=60.0,
        ),
        vehicle=dataclasses.replace(s.vehicle, hysteresis=True, w_low_ratio=0.9,
                                    w_high_ratio=0.95, posture="optimal"),
        sensor=dataclasses.replace(s.sensor, bias=(0.1, -0.2, 0.3, 0.0, 0.01, 0.0),
                                   saturation=(0.0, 0.0, 8.0, 0.0, 0.0, 0.0)),
    )  # fmt: skip
    arm = ZebraZero(ZebraZeroParams(L1=0.28, L2=0.23, L3=0.18))
    mounting = Mounting(x_b_v=np.array([0.0, 0.16, 0.01]))
    a, b = _both(s, arm=arm, mounting=mounting)
    assert b.meta["sensor_saturated_ticks"] > 0
    assert b.meta["dls_ticks"] > 0 and b.meta["joint_limited_ticks"] > 0
    assert np.nanmin(b["speed_scale"]) < 1.0
    assert np.any(b["vehicle_moving"] == 0.0) and np.any(b["vehicle_moving"] == 1.0)
    _assert_agree(a, b)


def test_cycloidal_circle_with_pushes_agrees():
    s = _short("circle", 3.0)
    timing = dataclasses.replace(s.task.timing, profile="cycloidal", t_end_s=20.0)
    push = dataclasses.replace(load_scenario("regulation").pushes[0], t_start_s=0.5, rise_s=0.5)
    s = dataclasses.replace(s, task=dataclasses.replace(s.task, timing=timing), pushes=(push,))
    _assert_agree(*_both(s))


@pytest.mark.parametrize(
    "change",
    [
        {"arm": {"force_limit_n": 5.0}},  # protective stop at the first tick in contact
        {"arm": {"cond_slow": 1.0, "cond_stop": 1.5}},  # singularity fault
        {"stability": {"max_distance_m": 0.5}},  # the tool counts as diverged
    ],
)
def test_stops_agree(change):
    s = _short("line-contact", 1.0)
    for table, values in change.items():
        s = dataclasses.replace(s, **{table: dataclasses.replace(getattr(s, table), **values)})
    a, b = _both(s)
    assert not b.complete and b.stop_reason
    _assert_agree(a, b)


def test_progress_is_reported_and_changes_nothing():
    s = _short("tracking", 1.0)
    seen: list[float] = []
    a = simulate(s, engine="compiled")
    b = simulate(s, engine="compiled", progress=seen.append)
    assert np.array_equal(a.data, b.data, equal_nan=True)
    assert seen == sorted(seen) and seen[-1] == 1.0 and len(seen) >= 50


def test_auto_picks_compiled_for_builtins_and_python_otherwise():
    for name in builtin_names():
        assert resolve_engine("auto", load_scenario(name)) == "compiled"
    s = load_scenario("tracking")
    other = {
        "coupled": dataclasses.replace(s.arm, law="coupled", orientation="rpy"),
        "rpy": dataclasses.replace(s.arm, orientation="rpy"),
        "quaternion": dataclasses.replace(s.arm, orientation="quaternion"),
        "surface": dataclasses.replace(s.arm, frame="surface"),
    }
    for key, arm_spec in other.items():
        s2 = dataclasses.replace(s, arm=arm_spec)
        assert resolve_engine("auto", s2) == "python", key
        with pytest.raises(ValueError, match="arm\\.(law|orientation|frame)"):
            resolve_engine("compiled", s2)

    class MyArm(ZebraZero):
        pass

    assert "arm" in unsupported_option(s, MyArm(), None)
    assert resolve_engine("auto", s, arm=MyArm()) == "python"
    with pytest.raises(ValueError, match="arm: MyArm"):
        simulate(s, arm=MyArm(), engine="compiled")
    with pytest.raises(ValueError, match="engine"):
        simulate(s, engine="fast")
    assert resolve_engine("python", s) == "python"


def test_fallback_runs_the_python_engine():
    s = dataclasses.replace(
        _short("tracking", 0.3), arm=dataclasses.replace(load_scenario("tracking").arm,
                                                         orientation="quaternion")
    )  # fmt: skip
    r = simulate(s)  # auto: falls back, still runs
    assert r.complete and r.data.shape[0] == 300 // 7 + 1


def test_bad_q0_is_refused_like_python():
    s = dataclasses.replace(load_scenario("tracking"), q0_deg=(0, 45, -180, 180, -45, 270))
    with pytest.raises(ValueError, match="q0_deg"):
        simulate(s, engine="compiled")


def test_kernels_match_the_library():
    from uvms.sim.compiled import linalg, zebra

    arm = zebra_zero()
    P = arm.params
    rng = np.random.default_rng(3)
    n_ik = 0
    for _ in range(100):
        q = rng.uniform(arm.q_min, arm.q_max)
        R, x = zebra.fk_wrist(q, P.L1, P.L2)
        T = arm.fk_wrist(q)
        assert np.allclose(np.reshape(R, (3, 3)), T[:3, :3], atol=1e-14)
        assert np.allclose(x, T[:3, 3], atol=1e-14)
        J = arm.jacobian(q, point="wrist")
        J11, J21, J22 = zebra.jacobian_wrist(q, P.L1, P.L2)
        assert np.allclose(np.reshape(J11, (3, 3)), J[:3, :3], atol=1e-14)
        assert np.allclose(np.reshape(J21, (3, 3)), J[3:, :3], atol=1e-14)
        assert np.allclose(np.reshape(J22, (3, 3)), J[3:, 3:], atol=1e-14)
        R_d = arm.fk_wrist(rng.uniform(arm.q_min, arm.q_max))[:3, :3]
        lo, hi = P.q_min[3:], P.q_max[3:]
        ok, *q_o = zebra.wrist_ik(tuple(R_d.ravel()), *q[:3], *q[3:], *lo, *hi)
        try:
            want = wrist_ik(R_d, q[:3], q[3:])
        except ValueError:
            want = None
        assert ok == (want is not None)
        if ok:
            n_ik += 1
            assert np.allclose(q_o, want, atol=1e-12)
        got = zebra.quaternion_error(tuple(T[:3, :3].ravel()), tuple(R_d.ravel()))
        assert np.allclose(got, quaternion_error(T[:3, :3], R_d), atol=1e-14)
        A = rng.normal(size=(3, 3)) * 0.1
        b = rng.normal(size=3)
        assert linalg.sigma_min3(tuple(A.ravel())) == pytest.approx(
            np.linalg.svd(A, compute_uv=False)[-1], abs=1e-13
        )
        for sigma_min in (0.0, 0.02, 0.5):  # plain, either, surely damped
            x_py, d_py = dls_solve(A, b, sigma_min, 0.05)
            x_c, d_c = linalg.dls3(tuple(A.ravel()), tuple(b), sigma_min, 0.05)
            assert d_c == d_py
            assert np.allclose(x_c, x_py, rtol=1e-9, atol=1e-12)
    assert n_ik > 20  # the comparison saw real solutions, not only refusals


def test_bench_command_is_wired(capsys):
    from uvms.cli import build_parser, main

    args = build_parser().parse_args(["bench", "--quick", "--out", "b.json"])
    assert args.quick and args.out == "b.json" and callable(args.func)
    assert main(["bench", "--out", "table.txt"]) == 2  # refused before anything runs
    assert "--out" in capsys.readouterr().err
