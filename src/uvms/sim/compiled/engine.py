"""The compiled engine from Python: which scenarios it runs, packing them, running, the Result.

:func:`resolve_engine` decides between the engines (``"auto"``, ``"compiled"``, ``"python"``);
:func:`simulate_compiled` packs a scenario into the flat arrays of
:mod:`uvms.sim.compiled.layout`, draws the sensor's noise with the same NumPy generator the
Python sensor uses (so both engines see the same noise), runs :func:`loop.run_ticks` and
returns the same :class:`uvms.sim.Result` as :func:`uvms.sim.simulate`.
"""

from __future__ import annotations

import inspect
import math
import time
from collections.abc import Callable

import numpy as np

from uvms.arms.base import Arm
from uvms.arms.zebra_zero import ZebraZero
from uvms.frames import Mounting, zenom_mounting
from uvms.scenarios.schema import Scenario
from uvms.sim.compiled import layout as L
from uvms.sim.result import SIGNALS, Result

__all__ = ["ENGINES", "unsupported_option", "resolve_engine", "simulate_compiled", "pack"]

ENGINES = ("auto", "compiled", "python")


def unsupported_option(s: Scenario, arm: Arm | None, mounting: Mounting | None) -> str | None:
    """The first option of this run the compiled engine does not have, or None.

    Compiled: the Zebra-Zero (any :class:`ZebraZeroParams`) on any :class:`Mounting`; the
    decoupled law with the open-loop wrist; the wrist or world control frame; velocity
    feed-forward on or off; ideal or first-order joints; every surface, task, timing profile,
    force ramp, push and sensor option; hysteresis, alignment, either posture. Not compiled
    (Python only): another arm, ``arm.law = "coupled"``, ``arm.orientation`` "rpy" or
    "quaternion", ``arm.frame = "surface"``.
    """
    if arm is not None and type(arm) is not ZebraZero:
        return f"arm: {type(arm).__name__} (the compiled engine has the Zebra-Zero only)"
    if mounting is not None and type(mounting) is not Mounting:
        return f"mounting: {type(mounting).__name__} (expected a uvms.frames.Mounting)"
    if s.arm.law != "decoupled":
        return f"arm.law = {s.arm.law!r}"
    if s.arm.orientation != "open_loop":
        return f"arm.orientation = {s.arm.orientation!r}"
    if s.arm.frame not in ("wrist", "world"):
        return f"arm.frame = {s.arm.frame!r}"
    return None


def resolve_engine(
    engine: str, s: Scenario, arm: Arm | None = None, mounting: Mounting | None = None
) -> str:
    """ "compiled" or "python" for ``engine`` ("auto" picks compiled when it can).

    Raises ValueError naming ``engine`` for an unknown name, or naming the option when
    ``engine="compiled"`` and the run needs something only the Python engine has.
    """
    if engine not in ENGINES:
        raise ValueError(f"engine: expected one of {', '.join(ENGINES)}, got {engine!r}")
    if engine == "python":
        return "python"
    reason = unsupported_option(s, arm, mounting)
    if reason is None:
        return "compiled"
    if engine == "compiled":
        raise ValueError(f'engine: "compiled" does not support {reason}; use engine="python"')
    return "python"


def _put(a: np.ndarray, at: int, values: object) -> None:
    v = np.ravel(np.asarray(values, dtype=float))
    a[at : at + v.size] = v


def pack(s: Scenario, arm: ZebraZero | None = None, mounting: Mounting | None = None) -> dict:
    """The kernel's arrays and the Python-side numbers (q*, x_e0, w*) for scenario ``s``."""
    from uvms.control.arm import condition_scale
    from uvms.control.vehicle import VehicleController
    from uvms.sim.simulate import _sensor_params, _state_bounds, build_surface, run_start

    arm = ZebraZero() if arm is None else arm
    mounting = zenom_mounting() if mounting is None else mounting
    dt = s.plant_dt_s
    n_arm, n_veh = round(s.arm.period_s / dt), round(s.vehicle.period_s / dt)
    n_ticks = round(s.duration_s / dt)
    q0, eta0, T_we0, _, q_star = run_start(s, arm, mounting)  # validates as Python does
    veh = VehicleController(arm, mounting, s.vehicle, q_star)
    sensor = _sensor_params(s)
    surface = build_surface(s.surface)

    fp = np.zeros(L.N_FLOAT)
    _put(fp, L.P_DT, dt)
    P = arm.params
    _put(fp, L.P_L1, P.L1)
    _put(fp, L.P_L2, P.L2)
    _put(fp, L.P_L3, P.L3)
    _put(fp, L.P_QMIN, arm.q_min)
    _put(fp, L.P_QMAX, arm.q_max)
    _put(fp, L.P_RVB, mounting.R_vb)
    _put(fp, L.P_XBV, mounting.x_b_v)
    _put(fp, L.P_K, s.tip_stiffness)
    if surface is not None:
        _put(fp, L.P_SPT, surface.point)
        if s.surface.kind == "plane":
            _put(fp, L.P_SN, surface.normal_w)
        else:
            _put(fp, L.P_SN, surface.axis)
            _put(fp, L.P_SRAD, surface.radius)
            _put(fp, L.P_SFB, surface.fallback_normal)
    _put(fp, L.P_BIAS, sensor.bias)
    _put(fp, L.P_STD, sensor.noise_std)
    _put(fp, L.P_STC, sensor.time_constant)
    _put(fp, L.P_SLIM, sensor.saturation)
    _put(fp, L.P_SRATE, sensor.sample_rate_hz)
    _put(fp, L.P_M, s.rov.m)
    _put(fp, L.P_DLIN, s.rov.d_lin)
    _put(fp, L.P_DQUAD, s.rov.d_quad)
    n = s.nomad
    for at, v in ((L.P_NTAU, n.tau_s), (L.P_VMAX, n.v_max), (L.P_OMAX, n.omega_max),
                  (L.P_AMAX, n.a_max), (L.P_ALMAX, n.alpha_max)):  # fmt: skip
        _put(fp, at, v)
    _put(fp, L.P_NEXP, math.exp(-dt / n.tau_s))
    _put(fp, L.P_NEXPM1, math.expm1(-dt / n.tau_s))
    if sensor.time_constant > 0.0:
        _put(fp, L.P_SA, math.exp(-1.0 / (sensor.sample_rate_hz * sensor.time_constant)))
    _put(fp, L.P_TJ, s.arm.joint_time_constant_s)
    _put(fp, L.P_X0, T_we0[:3, 3])
    _put(fp, L.P_R0, T_we0[:3, :3])
    t = s.task
    _put(fp, L.P_DISP, t.displacement_m)
    if s.surface.kind == "cylinder":
        _put(fp, L.P_CPT, surface.point)
        _put(fp, L.P_CAX, surface.axis)
    _put(fp, L.P_CANG, (1.0 if t.direction == "ccw" else -1.0) * 2 * math.pi * t.turns)
    _put(fp, L.P_TT0, t.timing.t_start_s)
    _put(fp, L.P_TT1, t.timing.t_end_s)
    _put(fp, L.P_TRAMP, t.timing.ramp_s)
    _put(fp, L.P_FN, t.force_n)
    _put(fp, L.P_FRAMP, t.force_ramp_s)
    a = s.arm
    _put(fp, L.P_AT, a.period_s)
    _put(fp, L.P_SEL, a.selection)
    _put(fp, L.P_KPX, a.position.kp)
    _put(fp, L.P_KIX, a.position.ki)
    _put(fp, L.P_KPF, a.force.kp)
    _put(fp, L.P_KIF, a.force.ki)
    _put(fp, L.P_KDX, a.position.kd)
    _put(fp, L.P_KDF, a.force.kd)
    _put(fp, L.P_DLS_S, a.dls_sigma_min)
    _put(fp, L.P_DLS_L, a.dls_lambda_max)
    _put(fp, L.P_DLSW_S, a.dls_wrist_sigma_min)
    _put(fp, L.P_DLSW_L, a.dls_wrist_lambda_max)
    _put(fp, L.P_QDMAX, np.radians(np.resize(np.array(a.qd_max_deg_s), 6)))
    v = s.vehicle
    _put(fp, L.P_VT, v.period_s)
    _put(fp, L.P_KPV, v.gains.kp)
    _put(fp, L.P_KIV, v.gains.ki)
    _put(fp, L.P_KDV, v.gains.kd)
    _put(fp, L.P_WLO, v.w_low_ratio)
    _put(fp, L.P_WHI, v.w_high_ratio)
    _put(fp, L.P_ATHR, v.alignment_threshold_n)
    _put(fp, L.P_AFILT, veh.a_filter)
    _put(fp, L.P_WSTAR, veh.w_star)
    _put(fp, L.P_RBES, veh.R_be_star)
    _put(fp, L.P_XEBS, veh.x_e_b_star)
    _put(fp, L.P_ETA0, eta0)
    _put(fp, L.P_Q0, q0)
    _put(fp, L.P_FLIM, a.force_limit_n)
    _put(fp, L.P_CSLOW, a.cond_slow)
    _put(fp, L.P_CSTOP, a.cond_stop)
    _put(fp, L.P_MAXBAD, a.sensor_max_bad_frames)
    _put(fp, L.P_CMIN, inspect.signature(condition_scale).parameters["min_scale"].default)
    _put(fp, L.P_BOUNDS, _state_bounds(s.stability))

    ip = np.zeros(L.N_INT, dtype=np.int64)
    ip[L.I_NARM], ip[L.I_NVEH], ip[L.I_NTICKS] = n_arm, n_veh, n_ticks
    ip[L.I_SURF] = ("none", "plane", "cylinder").index(s.surface.kind)
    ip[L.I_TASK] = ("hold", "line", "circle").index(t.kind)
    ip[L.I_PROF] = ("cycloidal", "quintic", "trapezoid").index(t.timing.profile)
    ip[L.I_FRAME] = ("wrist", "world").index(a.frame)
    ip[L.I_VFF] = a.velocity_feedforward
    ip[L.I_HYST] = v.hysteresis
    ip[L.I_ALIGN] = v.alignment
    ip[L.I_JFO] = a.joint_model == "first_order"

    pushes = np.array(
        [(p.t_start_s, p.duration_s, p.rise_s, *p.force_n) for p in s.pushes], dtype=float
    ).reshape(-1, 6)
    # the Python sensor draws 6 standard normals per sample from PCG64(seed), in sequence;
    # there is at most one sample per plant step, plus the one at t = 0
    gen = np.random.Generator(np.random.PCG64(sensor.seed))
    noise = gen.standard_normal((n_ticks + 2, 6))
    return {
        "fp": fp, "ip": ip, "pushes": pushes, "noise": noise,
        "rows": n_ticks // n_arm + 1, "n_ticks": n_ticks,
        "q_star": q_star, "x_e0_w": T_we0[:3, 3], "w_star": veh.w_star,
    }  # fmt: skip


def simulate_compiled(
    scenario: Scenario,
    progress: Callable[[float], None] | None = None,
    arm: ZebraZero | None = None,
    mounting: Mounting | None = None,
) -> Result:
    """Run ``scenario`` on the compiled engine; the same :class:`Result` as the Python one.

    progress: called with the fraction done about every 1 % (the run then goes in 100 calls
    of the kernel instead of one).
    """
    from uvms.sim.compiled.loop import run_ticks

    k = pack(scenario, arm, mounting)
    s = np.zeros(L.N_STATE)
    log = np.full((k["rows"], L.N_COLUMNS), np.nan)
    n_ticks = k["n_ticks"]
    args = (s, k["fp"], k["ip"], k["pushes"], k["noise"], log)
    wall0 = time.perf_counter()
    if progress is None:
        run_ticks(*args, n_ticks + 1)
    else:
        every = max(1, n_ticks // 100)
        k_stop = every
        while not run_ticks(*args, k_stop):
            progress(min(1.0, s[L.S_K] / n_ticks))
            k_stop += every
        if not s[L.S_STOP]:
            progress(1.0)
    wall = time.perf_counter() - wall0
    rows = int(s[L.S_ROW])
    names = tuple(SIGNALS)
    data = np.full((rows, len(names)), np.nan)
    index = {name: i for i, name in enumerate(names)}
    for j, name in enumerate(L.COLUMNS):
        data[:, index[name]] = log[:rows, j]
    stop_reason = _stop_reason(scenario, s)
    meta = {
        "q_star_deg": np.degrees(k["q_star"]).tolist(),
        "x_e0_w": k["x_e0_w"].tolist(),
        "w_star": k["w_star"],
        "wall_time_s": wall,
        "plant_ticks": n_ticks,
        "dls_ticks": int(s[L.S_CNT]),
        "joint_limited_ticks": int(s[L.S_CNT + 1]),
        "sensor_saturated_ticks": int(s[L.S_CNT + 2]),
    }
    return Result(scenario, data, names, meta, complete=not stop_reason, stop_reason=stop_reason)


def _stop_reason(sc: Scenario, s: np.ndarray) -> str:
    """The Python engine's ``stop_reason`` for the stop recorded in the state (or "")."""
    from uvms.sim.simulate import _CHECKED, _state_bounds

    t = s[L.S_T_STOP]
    if s[L.S_STOP] == 2.0:
        i, peak = int(s[L.S_DIV_I]), float(s[L.S_DIV_PEAK])
        what, unit, key = _CHECKED[i]
        bound = _state_bounds(sc.stability)[i]
        if not math.isfinite(peak):
            return f"unstable at t = {t:.3f} s: {what} is not finite ({peak})"
        limit = f"stability.{key}" if isinstance(key, str) else "the bound"
        return f"unstable at t = {t:.3f} s: {what} reached {peak:.3g} {unit} > {limit} = {bound:g}"
    if s[L.S_STOP] != 1.0:
        return ""
    code, value, a = int(s[L.S_FAULT]), float(s[L.S_FAULT_VAL]), sc.arm
    if code == 1:
        what = f"measured force {value:.1f} N > arm.force_limit_n = {a.force_limit_n:g} N"
        return f"protective stop at t = {t:.3f} s: {what}"
    if code == 2:
        what = (
            f"{int(value)} non-finite force/torque frames in a row "
            f"(arm.sensor_max_bad_frames = {a.sensor_max_bad_frames})"
        )
        return f"sensor fault at t = {t:.3f} s: {what}"
    if code == 3:
        what = f"condition number {value:.3g} of the arm's Jacobian >= arm.cond_stop = "
        return f"singularity at t = {t:.3f} s: {what}{a.cond_stop:g}"
    if code == 6:
        return f"singularity at t = {t:.3f} s: the arm's Jacobian is singular"
    if code == 4:
        what = "the arm's task velocity is not finite (the control law diverged)"
        return f"unstable at t = {t:.3f} s: {what}"
    return f"unstable at t = {t:.3f} s: the joint command u is not finite"
