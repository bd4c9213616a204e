"""The hull-cleaning task on the BlueROV2 Heavy with the Reach Alpha 5, in 6 DOF.

The tool presses ``force_n`` (20 N) on a vertical wall and sweeps ``sweep_m`` (1 m) across it,
the vehicle starting ``approach_m`` (0.5 m) back from where it will work, in an ocean current.
Each control period T calls the coordination kernels of :mod:`uvms.kernels.coord6` and the
plant kernel :mod:`uvms.kernels.plant6` (this module only sequences them and logs):

1. the task: the tip's reference on the wall, a line along x_w (``uvms.kernels.tasks``,
   trapezoid timing), the force reference's raised-cosine rise (``force_reference``);
2. the vehicle's reference from the task and q* (4.48)-(4.50), levelled; its PID with
   restoring and contact feed-forward; the allocation to the 8 thrusters (saturation kept in
   direction and flagged);
3. the arm's hybrid step in the wall's frame r (x_r along the sweep, z_r into the wall):
   position on x_r, y_r, force on z_r;
4. ``T / dt`` plant steps under the held commands.

The wall: the plane y_w = ``wall_y`` with outward normal -y_w; the vehicle faces it (front
+y_v along +y_w). With ``surface = "pipe"`` (the pipe-inspection task, "along it") the
surface is instead a horizontal cylinder of radius ``pipe_radius_m`` with its axis along x_w
at ``(y, z) = (wall_y + pipe_radius_m, depth_z)``: the tool presses the pipe's side that faces
the vehicle and moves along the pipe; the contact force follows the cylinder's normal at the
deformed tip (D.3), so a vertical slip of the tip tilts it. :func:`claims` checks the run
against stated bands.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from uvms import _validate
from uvms.arms.reach_alpha5 import Alpha5Tooling, reach_alpha5, reach_alpha5_posture
from uvms.kernels import chain as chain_kernels
from uvms.kernels import coord6, records
from uvms.kernels import tasks as task_kernels
from uvms.kernels.arm import init_arm_state
from uvms.kernels.contact import contact
from uvms.kernels.linalg import add, mm, mv
from uvms.kernels.reaction import tau_e
from uvms.scenarios.schema import (
    MAX_FAULTS,
    N_THRUSTERS,
    ArmSpec,
    FaultSpec,
    Gains,
    SurfaceSpec,
    TaskSpec,
    TimingSpec,
)
from uvms.sim.plant6 import Plant6, Plant6Env
from uvms.sim.signals6 import COLUMNS6
from uvms.spatial import rot_to_rpy
from uvms.vehicles.rov6 import Rov6Params
from uvms.vehicles.thrusters import allocation_pinv, bluerov2_heavy_thrusters

__all__ = [
    "VehicleGains6",
    "HullCleaning",
    "HullRun",
    "simulate_hull_cleaning",
    "claims",
    "figure",
    "sweep",
    "sweep_figure",
    "SWEEP_CURRENTS",
    "surface_spec",
    "thrusters_alive",
]


@dataclass(frozen=True)
class VehicleGains6:
    """The vehicle's PID (6.6) per axis: ``lin`` on the position error in v (N/m, s, 1/s),
    ``ang`` on the attitude error in v (N m/rad, s, 1/s); ``contact_feedforward``: subtract
    the measured contact wrench tau_E (4.51). Defaults: chosen for the BlueROV2 Heavy of
    von Benzon et al. (about 20 kg with added mass in surge): surge natural frequency
    1.7 rad/s, damping ratio about 1, integral time 10 s (assumed, not from a publication;
    an integral time of 2.5 s was tried and lost contact in 7 of 8 runs)."""

    lin: Gains = field(default_factory=lambda: Gains((60.0,) * 3, (0.1,) * 3, (1.0,) * 3))
    ang: Gains = field(default_factory=lambda: Gains((8.0,) * 3, (0.05,) * 3, (0.5,) * 3))
    contact_feedforward: bool = True


@dataclass(frozen=True)
class HullCleaning:
    """The task's numbers. source: the vehicle's parameter set
    (:data:`uvms.vehicles.rov6.BLUEROV2_SOURCES`); current_w (3,) m/s in w; times in s.
    approach_s: the vehicle's reference comes the approach_m to the wall along a quintic path
    over this time (s); 0: a step (the reference on the wall from t = 0).
    faults: the ``[[faults]]`` tables, each a :class:`FaultSpec` of kind ``thruster_fail``:
    thruster ``thruster`` (1..8, the column thr_N) gives no thrust for
    ``start_s <= t < start_s + duration_s`` and the allocation is recomputed over the others
    (several at once: over those left); after the window it is commanded again. At most
    MAX_FAULTS; the thrusters failed together must still produce every wrench."""

    source: str = "von_benzon2022"
    current_w: tuple[float, float, float] = (0.0, 0.0, 0.0)
    force_n: float = 20.0
    sweep_m: float = 1.0
    approach_m: float = 0.5
    approach_s: float = 6.0
    wall_y: float = 1.0
    surface: str = "wall"
    pipe_radius_m: float = 0.15
    depth_z: float = -2.0
    t_press_s: float = 8.0
    force_ramp_s: float = 2.0
    t_sweep_s: float = 11.0
    t_sweep_end_s: float = 29.0
    duration_s: float = 32.0
    period_s: float = 0.01
    plant_dt_s: float = 0.001
    faults: tuple[FaultSpec, ...] = ()
    gains: VehicleGains6 = field(default_factory=VehicleGains6)
    arm: ArmSpec = field(
        default_factory=lambda: ArmSpec(
            position=Gains((15.0, 15.0, 0.0), (0.14, 0.14, 0.0)),
            force=Gains((0.0, 0.0, -0.02), (0.0, 0.0, 0.1)),
            selection=(0.0, 0.0, 1.0),
        )
    )

    def __post_init__(self) -> None:
        _validate.vector("current_w", self.current_w, 3)
        for name in ("force_n", "sweep_m", "approach_m", "period_s", "plant_dt_s", "duration_s"):
            _validate.positive(name, getattr(self, name))
        if self.surface not in ("wall", "pipe"):
            raise ValueError(f"surface: must be 'wall' or 'pipe', got {self.surface!r}")
        _validate.positive("pipe_radius_m", self.pipe_radius_m)
        _check_faults(self.faults)
        n = self.period_s / self.plant_dt_s
        if abs(n - round(n)) > 1e-9:
            raise ValueError("period_s: must be a whole number of plant_dt_s")


def _check_faults(faults: object) -> None:
    """Refuse, naming ``faults`` or ``faults.I.KEY``, what the 6-DOF loop cannot apply: not a
    tuple of FaultSpec, a kind other than thruster_fail (no measurement faults here), more
    than MAX_FAULTS, or thrusters failed together that leave a wrench unreachable."""
    if not isinstance(faults, tuple) or not all(isinstance(f, FaultSpec) for f in faults):
        raise ValueError(f"faults: expected a tuple of FaultSpec, got {faults!r}")
    if len(faults) > MAX_FAULTS:
        raise ValueError(f"faults: at most {MAX_FAULTS} [[faults]] tables, got {len(faults)}")
    for i, f in enumerate(faults):
        if f.kind != "thruster_fail":
            raise ValueError(
                f"faults.{i}.kind: the BlueROV2 cases take only 'thruster_fail', got {f.kind!r}"
            )
    thr = bluerov2_heavy_thrusters() if faults else None
    for f in faults:  # the set failed together is largest at some fault's start
        alive = thrusters_alive(faults, f.start_s)
        try:
            allocation_pinv(thr, alive)
        except ValueError:
            dead = ", ".join(str(i + 1) for i in np.flatnonzero(alive == 0.0))
            raise ValueError(
                f"faults: thrusters {dead} failed together (at {f.start_s:g} s) leave a wrench "
                "the others cannot produce"
            ) from None


def thrusters_alive(faults: tuple[FaultSpec, ...], t: float) -> np.ndarray:
    """(N_THRUSTERS,) 1/0 per thruster at time t (s): 0 for a thruster of a ``thruster_fail``
    fault active at t (``start_s <= t < start_s + duration_s``, as :mod:`uvms.kernels.inject`)."""
    alive = np.ones(N_THRUSTERS)
    for f in faults:
        if f.kind == "thruster_fail" and f.start_s <= t < f.start_s + f.duration_s:
            alive[f.thruster - 1] = 0.0
    return alive


@dataclass
class HullRun:
    """The logged signals, one row per control period: t (s); force_n the press (N, the
    wall's push on the tool along its outward normal); path_err_m (2,) the rigid tip's
    error along x_r, y_r (m); veh_roll, veh_pitch (rad) of the vehicle; veh_z (m); saturated
    (0/1); thr (8,) the normalised commands thr_1..thr_8 in [-1, 1]; q (4,) rad; columns:
    every signal of :data:`uvms.sim.signals6.COLUMNS6` by name, (rows,) each."""

    t: np.ndarray
    force_n: np.ndarray
    path_err_m: np.ndarray
    veh_roll: np.ndarray
    veh_pitch: np.ndarray
    veh_z: np.ndarray
    saturated: np.ndarray
    thr: np.ndarray
    q: np.ndarray
    spec: HullCleaning
    q_star: np.ndarray
    columns: dict[str, np.ndarray] = field(default_factory=dict)

    def signals(self) -> tuple[tuple[str, ...], np.ndarray]:
        """(names, data): the columns of :data:`uvms.sim.signals6.COLUMNS6` and the
        (rows, columns) array of their values, one row per control period."""
        names = tuple(self.columns)
        return names, np.column_stack([self.columns[n] for n in names])


def _surface_env(spec: HullCleaning) -> dict:
    """The task's surface as :class:`Plant6Env` fields (module docstring): the wall y_w =
    wall_y with outward normal -y_w, or the pipe along x_w (its axis in ``surface_normal``)."""
    if spec.surface == "wall":
        return {"surface": "plane", "surface_point": (0.0, spec.wall_y, 0.0),
                "surface_normal": (0.0, -1.0, 0.0)}  # fmt: skip
    return {
        "surface": "cylinder", "surface_normal": (1.0, 0.0, 0.0),
        "surface_point": (0.0, spec.wall_y + spec.pipe_radius_m, spec.depth_z),
        "surface_radius": spec.pipe_radius_m, "surface_fallback": (0.0, -1.0, 0.0),
    }  # fmt: skip


def surface_spec(spec: HullCleaning) -> SurfaceSpec:
    """The task's surface in w as a scenario's :class:`SurfaceSpec` (m): the plane of the
    wall, or the pipe's cylinder; the same surface the plant presses on (``_surface_env``)."""
    env = _surface_env(spec)
    if env["surface"] == "plane":
        return SurfaceSpec("plane", point=env["surface_point"], normal=env["surface_normal"])
    return SurfaceSpec(
        "cylinder", point=env["surface_point"], axis=env["surface_normal"],
        radius=env["surface_radius"],
    )  # fmt: skip


def simulate_hull_cleaning(spec: HullCleaning | None = None) -> HullRun:
    """Run the task (module docstring); returns the logged :class:`HullRun`."""
    spec = HullCleaning() if spec is None else spec
    veh = Rov6Params.bluerov2_heavy(source=spec.source)
    thr = bluerov2_heavy_thrusters()
    arm = reach_alpha5()
    q_star, _ = reach_alpha5_posture(arm)
    surface = _surface_env(spec)
    env = Plant6Env(
        q_min=arm.q_min, q_max=arm.q_max, v_c_w=spec.current_w,
        tip_stiffness=Alpha5Tooling().tip_stiffness, **surface,
    )  # fmt: skip
    plant = Plant6(vehicle=veh, thrusters=thr, arm=arm, env=env)
    chain = plant.chain.kernel_args()
    R_vb = tuple(env.R_vb)
    x_b_v = env.x_b_v

    # q*: the tool in v, and the task's rotation that a level vehicle facing the wall gives it
    J_e = np.zeros((6, 4))
    J_p = np.zeros((6, 4))
    _, _, R_be_s, x_e_b_s = chain_kernels.chain_jacobian(q_star, *chain, J_p, J_e)
    R_ve_s = mm(R_vb, R_be_s)
    x_e_v_s = add(x_b_v, mv(R_vb, x_e_b_s))
    R_we_d = R_ve_s  # with R_wv* = I: front +y_v = +y_w, towards the wall
    x0 = (-0.5 * spec.sweep_m, spec.wall_y, spec.depth_z)  # the tip's first point on the wall
    task = records.record(
        TaskSpec(
            kind="line", displacement_m=(spec.sweep_m, 0.0, 0.0),
            timing=TimingSpec(spec.t_sweep_s, spec.t_sweep_end_s, "trapezoid", 3.0),
        )
    )  # fmt: skip
    approach = records.record(
        TimingSpec(0.0, max(spec.approach_s, 1e-3), "quintic", 0.0)
    )  # fmt: skip
    R_wr = (1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0)  # x_r = x_w, y_r = -z_w, z_r = y_w

    x_v0, _ = coord6.vehicle_reference6(x0, R_we_d, R_ve_s, x_e_v_s, True)
    st = plant.init_state(
        x_w=(x_v0[0], x_v0[1] - spec.approach_m, x_v0[2]), rpy=(0.0, 0.0, 0.0), q=q_star
    )
    vst = coord6.init_vehicle_state6()
    g = records.record(spec.gains)
    ast = init_arm_state(4)
    arm_rec = records.record(spec.arm)
    thr_rec = thr.record
    pinv = allocation_pinv(thr)
    f = np.zeros(8)
    u = np.zeros(8)
    q_dot = np.zeros(4)
    qd_max = np.full(4, 0.5)  # rad/s, the URDF's velocity limits
    K = env.tip_stiffness
    T = spec.period_s
    n_sub = round(T / spec.plant_dt_s)
    n = round(spec.duration_s / T)
    log = {k: [] for k in ("t", "force", "err", "roll", "pitch", "z", "sat", "thr", "q")}
    rows = []
    surf = (env.surface_kind, tuple(env.surface_point), tuple(env.surface_normal),
            env.surface_radius, tuple(env.surface_fallback), K)  # fmt: skip
    for k in range(n):
        t = k * T
        if spec.faults:
            alive = thrusters_alive(spec.faults, t)
            if not np.array_equal(alive, st.alive):  # a thruster fails, or is back
                st.alive[:] = alive  # the plant: no thrust from a failed one
                pinv = allocation_pinv(thr, alive)  # the controller: re-allocate over the rest
        x_w, R_wv = tuple(st.x_w), tuple(st.R_wv)
        x_e_d, xd_e_d, _, _ = task_kernels.task_reference(
            task, x0, R_we_d, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.0, t
        )
        f_d, f_d_dot = (0.0, 0.0)
        if t >= spec.t_press_s:
            f_d, f_d_dot = task_kernels.force_reference(
                spec.force_n, spec.force_ramp_s, t - spec.t_press_s
            )
        # the vehicle
        if spec.approach_s > 0.0:  # the approach as a path: the reference comes to the wall
            s_a, _ = task_kernels.timing(approach, t)
            x_e_d_v = (x_e_d[0], x_e_d[1] - (1.0 - s_a) * spec.approach_m, x_e_d[2])
        else:
            x_e_d_v = x_e_d
        x_d, R_d = coord6.vehicle_reference6(x_e_d_v, R_we_d, R_ve_s, x_e_v_s, True)
        R_bp, x_p_b, R_be, x_e_b = chain_kernels.chain_jacobian(st.q, *chain, J_p, J_e)
        R_vp = mm(R_vb, R_bp)
        x_p_v = add(x_b_v, mv(R_vb, x_p_b))
        f_v, m_v = tau_e(R_vp, x_p_v, tuple(st.w_p))
        tau = coord6.vehicle_control6(vst, g, veh.record, x_w, R_wv, x_d, R_d, (*f_v, *m_v), T)
        s = coord6.thrust_commands(thr_rec, pinv, tau, f, u)
        # the arm
        R_wb = mm(R_wv, R_vb)
        R_wp = mm(R_wv, R_vp)
        x_e_v = add(x_b_v, mv(R_vb, x_e_b))
        x_e_w = add(x_w, mv(R_wv, x_e_v))
        v_veh = coord6.vehicle_velocity_at(R_wv, tuple(st.nu), x_e_v)
        e_x_r, e_f_r, limited = coord6.arm_step6(
            ast, arm_rec, R_wr, R_wp, x_e_w, x_e_d, xd_e_d, tuple(st.w_p), f_d, f_d_dot, K, T,
            J_e, R_wb, v_veh, st.q, qd_max, arm.q_min, arm.q_max, q_dot,
        )  # fmt: skip
        f_w = mv(R_wp, tuple(st.w_p[:3]))
        rpy = rot_to_rpy(np.reshape(R_wv, (3, 3)))
        log["t"].append(t)
        log["force"].append(-f_w[1])  # the wall pushes along -y_w
        log["err"].append((e_x_r[0], e_x_r[1]))
        log["roll"].append(rpy[1])  # about the front y_v (thesis frame: x_v starboard)
        log["pitch"].append(rpy[0])  # about x_v
        log["z"].append(x_w[2])
        log["sat"].append(1.0 if s < 1.0 else 0.0)
        log["thr"].append(u.copy())
        log["q"].append(np.array(st.q))
        # the tool tip at this row's pose and joints (Eq. 2.14), its penetration and deformed
        # tip (D.3): the plant's own st.x_e_w, st.delta are those its last sub-step started
        # from (dt earlier; zeros before the first step); the force is the sensor's, as measured
        delta_t, x_tip, _ = contact(*surf, x_e_w)
        # veh_yaw, veh_ref_yaw: the heading phi of (D.1), as every run's signals.csv:
        # R_wv = R_wv,D1(phi) Ry(roll) Rx(pitch) = Rz(phi - pi/2) Ry Rx, so phi = yaw + pi/2
        yaw_d = rot_to_rpy(np.reshape(R_d, (3, 3)))[2] + 0.5 * np.pi
        rows.append(
            (t, *x_tip, *x_e_d, *st.w_p[:3], x_w[0], x_w[1], rpy[2] + 0.5 * np.pi, x_d[0],
             x_d[1], yaw_d,
             *st.q, f_v[0], f_v[1], *st.w_p[3:], -f_d, *e_x_r, e_f_r[2], *x_e_w, delta_t,
             *q_dot, st.nu[0], st.nu[1], st.nu[5], tau[0], tau[1], tau[5],
             1.0 if limited else 0.0, x_w[2], rpy[1], rpy[0], *u, 1.0 if s < 1.0 else 0.0,
             float(np.sum(st.alive)), st.nu[2], st.nu[3], st.nu[4])
        )  # fmt: skip
        plant.run(st, u, q_dot, spec.plant_dt_s, n_sub)
    return HullRun(
        t=np.array(log["t"]), force_n=np.array(log["force"]), path_err_m=np.array(log["err"]),
        veh_roll=np.array(log["roll"]), veh_pitch=np.array(log["pitch"]), veh_z=np.array(log["z"]),
        saturated=np.array(log["sat"]), thr=np.array(log["thr"]), q=np.array(log["q"]),
        spec=spec, q_star=q_star,
        columns=dict(zip(COLUMNS6, np.array(rows, dtype=float).reshape(-1, len(COLUMNS6)).T,
                         strict=True)),
    )  # fmt: skip


def claims(run: HullRun) -> dict[str, tuple[bool, float, float]]:
    """The task's claims: name -> (passes, measured, bound).

    - force_band: during the sweep (from the force ramp's end + 1 s to the sweep's end) the
      press stays within 10 % of force_n (max |f - f_d|, N).
    - path_error: the rigid tip's largest tangential error (along x_r, y_r) in that window
      is at most 10 mm.
    - attitude: roll and pitch stay within 3 deg over the whole run (deg).
    - saturation: thrusters saturated at most 5 % of the run (fraction).
    """
    sp = run.spec
    w = (run.t >= sp.t_press_s + sp.force_ramp_s + 1.0) & (run.t <= sp.t_sweep_end_s)
    f_err = float(np.max(np.abs(run.force_n[w] - sp.force_n)))
    p_err = float(np.max(np.hypot(run.path_err_m[w, 0], run.path_err_m[w, 1])))
    att = float(np.rad2deg(max(np.max(np.abs(run.veh_roll)), np.max(np.abs(run.veh_pitch)))))
    sat = float(np.mean(run.saturated))
    return {
        "force_band": (f_err <= 0.1 * sp.force_n, f_err, 0.1 * sp.force_n),
        "path_error": (p_err <= 0.010, p_err, 0.010),
        "attitude": (att <= 3.0, att, 3.0),
        "saturation": (sat <= 0.05, sat, 0.05),
    }


def figure(run: HullRun):
    """A matplotlib Figure (object API, nothing shown) of one run: the press against its
    reference band, the tip's tangential error, the vehicle's roll and pitch, and the
    normalised thruster commands (saturated periods shaded)."""
    from matplotlib.figure import Figure

    sp = run.spec
    fig = Figure(figsize=(8.0, 8.0), layout="constrained")
    ax = fig.subplots(4, 1, sharex=True)
    ax[0].plot(run.t, run.force_n, label="press (N)")
    ax[0].axhspan(0.9 * sp.force_n, 1.1 * sp.force_n, alpha=0.15, label="20 N +- 10 %")
    ax[0].set_ylabel("force (N)")
    ax[0].legend(loc="lower right")
    ax[1].plot(run.t, 1e3 * run.path_err_m[:, 0], label="along the sweep x_r")
    ax[1].plot(run.t, 1e3 * run.path_err_m[:, 1], label="vertical y_r")
    ax[1].set_ylabel("tip error (mm)")
    ax[1].legend(loc="upper right")
    ax[2].plot(run.t, np.rad2deg(run.veh_roll), label="roll")
    ax[2].plot(run.t, np.rad2deg(run.veh_pitch), label="pitch")
    ax[2].set_ylabel("attitude (deg)")
    ax[2].legend(loc="upper right")
    ax[3].plot(run.t, run.thr, linewidth=0.8)
    ax[3].fill_between(run.t, -1, 1, where=run.saturated > 0, alpha=0.2, step="mid")
    ax[3].set_ylim(-1.05, 1.05)
    ax[3].set_ylabel("thr_1..thr_8")
    ax[3].set_xlabel("t (s)")
    fig.suptitle(f"hull cleaning, {sp.source}, current {tuple(sp.current_w)} m/s")
    return fig


#: The sweep preset of issue 15: both parameter sets against the current (m/s in w): none,
#: 0.2 along the wall, 0.2 towards it, 0.2 away from it.
SWEEP_CURRENTS = ((0.0, 0.0, 0.0), (0.2, 0.0, 0.0), (0.0, 0.2, 0.0), (0.0, -0.2, 0.0))


def sweep(
    base: HullCleaning | None = None,
    sources: tuple[str, ...] = ("von_benzon2022", "wu2018"),
    currents: tuple[tuple[float, float, float], ...] = SWEEP_CURRENTS,
) -> list[dict]:
    """One run per (source, current) on ``base`` (default :class:`HullCleaning`); a list of
    rows ``{"source", "current_w", **{claim: (passes, measured, bound)}}`` in that order."""
    import dataclasses

    base = HullCleaning() if base is None else base
    rows = []
    for src in sources:
        for cur in currents:
            spec = dataclasses.replace(base, source=src, current_w=tuple(cur))
            rows.append(
                {"source": src, "current_w": tuple(cur), **claims(simulate_hull_cleaning(spec))}
            )
    return rows


def sweep_figure(rows: list[dict]):
    """A matplotlib Figure of :func:`sweep`'s rows: per parameter set, the largest force error
    (N) and the largest roll or pitch (deg) against the current, each with its claim's bound."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 4.0), layout="constrained")
    ax = fig.subplots(1, 2)
    labels = []
    for r in rows:
        label = str(tuple(float(c) for c in r["current_w"]))
        if label not in labels:
            labels.append(label)
    x = np.arange(len(labels))
    sources = list(dict.fromkeys(r["source"] for r in rows))
    width = 0.8 / max(1, len(sources))
    for k, src in enumerate(sources):
        mine = {str(tuple(float(c) for c in r["current_w"])): r for r in rows if r["source"] == src}
        f = [mine[lb]["force_band"][1] if lb in mine else np.nan for lb in labels]
        a = [mine[lb]["attitude"][1] if lb in mine else np.nan for lb in labels]
        ax[0].bar(x + k * width, f, width, label=src)
        ax[1].bar(x + k * width, a, width, label=src)
    ax[0].axhline(rows[0]["force_band"][2], color="k", linestyle="--", linewidth=0.8)
    ax[1].axhline(rows[0]["attitude"][2], color="k", linestyle="--", linewidth=0.8)
    for a_, title in zip(ax, ("max force error (N)", "max roll or pitch (deg)"), strict=True):
        a_.set_xticks(x + 0.4 - width / 2, labels, rotation=20, fontsize=7)
        a_.set_xlabel("current in w (m/s)")
        a_.set_title(title)
        a_.legend(fontsize=7)
    return fig
