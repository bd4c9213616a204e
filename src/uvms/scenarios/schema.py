"""The scenario: every number a run needs, as nested frozen dataclasses (the file's schema).

The scenario file (TOML) has exactly these tables and keys: a table per nested dataclass, an
array of tables ``[[pushes]]``, and the field names below as keys. Units are SI, angles at this
edge in degrees with a ``_deg`` suffix, times with ``_s``. Every default is the thesis's value
(tables 7.1-7.3, 6.1, appendix D) or, where the thesis gives none, a stated assumption.
Constructors validate and raise ``ValueError`` naming the field; :mod:`uvms.scenarios.load`
prefixes the dotted path of the table.

These dataclasses are also the parameters of the NumPy-side functions (the Nomad, the reduced
ROV, the sensor, the pushes: :mod:`uvms.vehicles`, :mod:`uvms.contact`): one declaration.

"None" (no limit, not checked) is written 0, in the file and in these dataclasses alike
(``sensor.saturation``, ``vehicle.tau_max``, ``arm.qdd_max_deg_s2``, ...). The one kernel
argument that takes +inf for none, the sensor's saturation, gets it from
:attr:`SensorSpec.limit`, the only place the 0 becomes inf.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from typing import Any

from uvms import _validate
from uvms.scenarios.fault_checks import check_plant_faults
from uvms.scenarios.force_checks import check_force_set_point

__all__ = [
    "Gains",
    "SurfaceSpec",
    "TimingSpec",
    "TaskSpec",
    "ArmSpec",
    "ContactSpec",
    "VehicleSpec",
    "RovSpec",
    "NomadSpec",
    "ThrusterSpec",
    "SensorSpec",
    "PushSpec",
    "FaultSpec",
    "ToolSpec",
    "StabilitySpec",
    "Scenario",
    "Q_STAR_DEG",
    "TIP_STIFFNESS",
]

Q_STAR_DEG = (0.0, 45.0, -180.0, 180.0, -45.0, 90.0)  # the thesis's preferred posture (6.4)
TIP_STIFFNESS = 800.0  # K of the compliant tip (N/m), appendix D.3: Scenario.tip_stiffness


def _vec(name: str, value: object, n: int) -> tuple[float, ...]:
    return tuple(float(v) for v in _validate.vector(name, value, n))


def _options(*choices: str, default: str | None = None) -> Any:
    """A string field whose value is one of ``choices`` (default: the first), declared on the
    field (``metadata["choices"]``): the validation here and the kernels' integer codes
    (:mod:`uvms.kernels.records`: the index in this tuple) both read it."""
    first = choices[0] if default is None else default
    return field(default=first, metadata={"choices": choices})


def _check_option(obj: object, name: str) -> None:
    options = next(f.metadata["choices"] for f in fields(obj) if f.name == name)  # type: ignore
    value = getattr(obj, name)
    if value not in options:
        raise ValueError(f"{name}: expected one of {', '.join(options)}, got {value!r}")


def _set(obj: object, name: str, value: object) -> None:
    object.__setattr__(obj, name, value)


@dataclass(frozen=True)
class Gains:
    """PID gains of (6.6) for three axes, u = kp [e + kd e_dot + ki int e]."""

    kp: tuple[float, float, float] = (0.0, 0.0, 0.0)
    ki: tuple[float, float, float] = (0.0, 0.0, 0.0)
    kd: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        for name in ("kp", "ki", "kd"):
            _set(self, name, _vec(name, getattr(self, name), 3))


@dataclass(frozen=True)
class SurfaceSpec:
    """The surface the tool presses on, in w (m).

    kind "plane": ``point`` on it and outward ``normal`` (towards the side the tool comes from).
    kind "cylinder": ``point`` on its axis, ``axis`` direction, ``radius`` (m); the tool works
    on its outside. kind "none": no surface (chapter 8: only pushes touch the tool). Keys that
    the kind does not use must be absent.
    """

    kind: str = _options("none", "plane", "cylinder")
    point: tuple[float, float, float] | None = None
    normal: tuple[float, float, float] | None = None
    axis: tuple[float, float, float] | None = None
    radius: float | None = None

    def __post_init__(self) -> None:
        _check_option(self, "kind")
        need, forbid = {
            "none": ((), ("point", "normal", "axis", "radius")),
            "plane": (("point", "normal"), ("axis", "radius")),
            "cylinder": (("point", "axis", "radius"), ("normal",)),
        }[self.kind]
        for name in need:
            if getattr(self, name) is None:
                raise ValueError(f"{name}: required for a {self.kind}")
        for name in forbid:
            if getattr(self, name) is not None:
                raise ValueError(f"{name}: not a key of kind = {self.kind!r}")
        if self.point is not None:
            _set(self, "point", _vec("point", self.point, 3))
        for name in ("normal", "axis"):
            if getattr(self, name) is not None:
                _vec(name, getattr(self, name), 3)
                _set(
                    self,
                    name,
                    tuple(float(v) for v in _validate.unit_vector(name, getattr(self, name))),
                )
        if self.radius is not None:
            _set(self, "radius", _validate.positive("radius", self.radius))


@dataclass(frozen=True)
class TimingSpec:
    """Timing of the path parameter s(t) in [0, 1]: 0 before t_start_s, 1 after t_end_s.

    profile "cycloidal": s = tau - sin(2 pi tau)/(2 pi), velocity and acceleration continuous,
    peak speed 2x the mean; "quintic": minimum jerk 10 tau^3 - 15 tau^4 + 6 tau^5, peak 1.875x;
    "trapezoid": constant speed between raised-cosine ramps of ``ramp_s`` each, peak
    1/(1 - ramp/T) x the mean. Continuous velocity in every case.
    """

    t_start_s: float = 0.0
    t_end_s: float = 20.0
    profile: str = _options("cycloidal", "quintic", "trapezoid", default="trapezoid")
    ramp_s: float = 3.0

    def __post_init__(self) -> None:
        _set(self, "t_start_s", _validate.non_negative("t_start_s", self.t_start_s))
        _set(self, "t_end_s", _validate.finite_scalar("t_end_s", self.t_end_s))
        if self.t_end_s <= self.t_start_s:
            raise ValueError(f"t_end_s: must be > t_start_s ({self.t_start_s}), got {self.t_end_s}")
        _check_option(self, "profile")
        _set(self, "ramp_s", _validate.non_negative("ramp_s", self.ramp_s))
        if self.profile == "trapezoid" and self.ramp_s == 0.0:
            raise ValueError("ramp_s: must be > 0 for a trapezoid (continuous velocity)")
        if self.profile == "trapezoid" and 2 * self.ramp_s > self.t_end_s - self.t_start_s:
            raise ValueError("ramp_s: two ramps must fit between t_start_s and t_end_s")


@dataclass(frozen=True)
class TaskSpec:
    """What the tool does, from its initial pose x_e0, R_we0 (forward kinematics at t = 0).

    kind "hold": stay at x_e0. "line": move by ``displacement_m`` (w, m). "circle": go
    ``turns`` times around the cylinder of ``surface`` (``direction`` "ccw" or "cw" about its
    axis), the tool turning with the surface normal (R_we rotates about the axis).
    force_n: pressing force (N, >= 0) along the tool axis once in contact; 0 = no force
    control. force_ramp_s: the force reference rises from 0 over this time (raised cosine).
    expected_normal: the surface's outward unit normal (w) the operator expects, used only by
    ``arm.coordination = "contact"`` to approach (it may be wrong; the controller estimates
    the real one); omitted, the approach goes along the tool's axis at the start.
    """

    kind: str = _options("hold", "line", "circle")
    displacement_m: tuple[float, float, float] = (0.0, -0.5, 0.0)
    turns: float = 1.0
    direction: str = _options("ccw", "cw")
    timing: TimingSpec = field(default_factory=TimingSpec)
    force_n: float = 0.0
    force_ramp_s: float = 0.0
    expected_normal: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        _check_option(self, "kind")

        if self.expected_normal is not None:
            _vec("expected_normal", self.expected_normal, 3)
            _set(
                self,
                "expected_normal",
                tuple(float(v) for v in _validate.unit_vector("expected_normal",
                                                              self.expected_normal)),
            )
        _set(self, "displacement_m", _vec("displacement_m", self.displacement_m, 3))
        _set(self, "turns", _validate.positive("turns", self.turns))
        _check_option(self, "direction")
        _set(self, "force_n", _validate.non_negative("force_n", self.force_n))
        _set(self, "force_ramp_s", _validate.non_negative("force_ramp_s", self.force_ramp_s))


@dataclass(frozen=True)
class ContactSpec:
    """The contact coordination's parameters (``arm.coordination = "contact"``, docs/contact.md;
    the thesis's chapter 9 asks for it, it gives no numbers: every default is an assumption).

    approach_speed_m_s: the tool's speed along the expected (or last estimated) inward normal
    while approaching. on_threshold_n / off_threshold_n: the measured |f| that starts a
    touch-down / counts as no contact (hysteresis: off < on). touchdown_s: the force
    reference's raised-cosine ramp from the measured force to task.force_n. lost_time_s: |f|
    below off_threshold_n for this long is a lost contact. reapproach_m: the distance a lost
    contact may re-approach along the last normal (and a first approach travel) before the
    run faults. normal_filter_s: the time constant of the normal's filter (force direction);
    tangent_weight: how much of the path tangent's correction one sample applies (0..1);
    tangent_step_m: the path length between tangent samples; tangent_gate_deg: a chord
    further than this out of the estimated tangent plane is not used. curvature_filter_m: the path
    length over which the curvature estimate is averaged; curvature_min_path_m: the path in
    contact before a cylinder (axis, radius) is reported; plane_curvature: |kappa| (1/m) below
    which the surface counts as a plane. orientation_rate_deg_s: the rate limit of the tool's
    orientation reference following the estimated normal. radius_guess_m: the cylinder
    radius a circle task assumes until the estimate is ready.
    """

    approach_speed_m_s: float = 0.03
    on_threshold_n: float = 2.0
    off_threshold_n: float = 0.8
    touchdown_s: float = 0.5
    lost_time_s: float = 0.1
    reapproach_m: float = 0.15
    normal_filter_s: float = 0.3
    tangent_weight: float = 0.3
    tangent_gate_deg: float = 8.0
    tangent_step_m: float = 0.004
    curvature_filter_m: float = 0.05
    curvature_min_path_m: float = 0.05
    plane_curvature: float = 0.5
    orientation_rate_deg_s: float = 20.0
    radius_guess_m: float = 0.5

    def __post_init__(self) -> None:
        for name in (
            "approach_speed_m_s", "on_threshold_n", "off_threshold_n", "touchdown_s",
            "lost_time_s", "reapproach_m", "normal_filter_s", "tangent_step_m",
            "curvature_filter_m", "orientation_rate_deg_s", "radius_guess_m", "tangent_gate_deg",
        ):  # fmt: skip
            _set(self, name, _validate.positive(name, getattr(self, name)))
        for name in ("curvature_min_path_m", "plane_curvature"):
            _set(self, name, _validate.non_negative(name, getattr(self, name)))
        w = _validate.finite_scalar("tangent_weight", self.tangent_weight)
        if not 0.0 <= w <= 1.0:
            raise ValueError(f"tangent_weight: expected a number in [0, 1], got {w!r}")
        _set(self, "tangent_weight", w)
        if self.off_threshold_n >= self.on_threshold_n:
            raise ValueError(
                f"off_threshold_n: must be < on_threshold_n ({self.on_threshold_n}), "
                f"got {self.off_threshold_n!r}"
            )


@dataclass(frozen=True)
class ArmSpec:
    """Arm controller, upper computer (6.4.2, 6.4.4). Defaults: table 7.1.

    period_s: control period (7 ms). law: "decoupled" (4.32 with 4.43, spherical wrist) or
    "coupled" (4.23, any arm, six joints solved together). frame: where position and force
    are controlled, "wrist" (6.1, chapter 7), "world" (table 8.1) or "surface" (5.6, r
    fixed to the surface normal).
    selection: diagonal of Sigma, 1 = force control on that axis of the frame (5.6).
    position, force: PID gains (6.9), (6.8); force gains negative (compression negative).
    velocity_feedforward: add the reference velocity x_dot_e^d of (6.1) to the PID.
    orientation: "open_loop" (6.4.1, wrist IK), "rpy" (4.43, 4.44) or "quaternion" (4.43 with a
    quaternion error). orientation_gains: PID (6.10) of the closed loops (rad -> rad/s).
    dls_sigma_min: below this smallest singular value of the position Jacobian (m/rad) the
    inverse becomes damped least squares, damping up to ``dls_lambda_max`` (m/rad); the
    wrist block J22 (dimensionless) uses ``dls_wrist_sigma_min`` and ``dls_wrist_lambda_max``.
    joint_model "ideal" (q_dot = u, 4.22) or "first_order" (inner loop, time constant
    ``joint_time_constant_s``); qd_max_deg_s: joint speed limits (deg/s; assumed 90).

    Protections (docs/safety.md; none is reached in the thesis's runs):
    force_limit_n: a measured force |f_p| above it (N) is a protective stop: the joints are
    stopped at that tick and the run ends. sensor_max_bad_frames: a non-finite sensor frame is
    replaced by the last good one; more than this many in a row is a fault (stop).
    cond_slow, cond_stop: above the condition number ``cond_slow`` of the inverted Jacobian
    blocks (J11 - S(r) J21 and J22 in open loop, J11 and J22 closed loop, the tool's J for
    the coupled law) the command is scaled down linearly, to 0.1 at ``cond_stop``, where the
    arm stops with a fault. The thesis's runs stay below 15 (q* has 2.5).
    When the measurements lie (docs/safety.md, :mod:`uvms.kernels.health`): a force sample
    older than ``sensor_stale_periods`` periods, frozen (counter stopped, or the noisy
    channels bit-identical for ``sensor_frozen_samples`` ticks; 0: not checked), or saturated
    for more than ``sensor_saturated_samples`` ticks puts the force axes in hold; a hold
    longer than ``sensor_hold_s`` (s) is a protective stop; ``sensor_recover_samples`` new
    good samples in a row end it. qdd_max_deg_s2: the command changes by at most this times
    the period per tick (deg/s^2, one value or one per joint; 0: no limit). max_gap_periods:
    a tick more than this many periods after the last (or not after it) is a fault.

    coordination: "thesis" (the vehicle reference (4.48) from the desired tool pose, the
    surface where the task puts it: the thesis's built-ins) or "contact" (the default of new
    scenarios: approach, touch-down, contact and lost-contact states, the surface estimated
    from the measured force and path, the vehicle reference from the measured contact;
    parameters in ``contact``, :class:`ContactSpec`, docs/contact.md).

    The arm: without ``urdf``, the Zebra-Zero in closed form (appendix D). ``urdf``: the path
    of a URDF file (relative to the scenario file's folder, or absolute; a relative path given
    by ``--set`` is relative to the working directory), with the chain from ``base_link``
    (frame b, mounted as T_vb of D.2) to ``tip_link`` (the tool tip e), both required with
    ``urdf``; ``wrist_link`` the wrist centre p of a spherical wrist (the decoupled law needs
    it), or omitted. The package's own file is ``uvms/data/zebra_zero.urdf`` (links
    ``base_link``, ``wrist_link``, ``tool_link``). mount_xyz_m, mount_rpy_deg: where the arm's
    base b sits on the vehicle, x_b_v (m) and the RPY angles of R_vb (deg, R = Rz Ry Rx, B.1);
    omitted, the ZENOM's mounting (D.2). An arm of fewer than six joints (the Reach Alpha 5)
    controls the tool point only (its first three joints, the others held): the vehicle's
    attitude gives the tool its direction.
    """

    period_s: float = 0.007
    law: str = _options("decoupled", "coupled")
    frame: str = _options("wrist", "world", "surface")
    selection: tuple[float, float, float] = (0.0, 0.0, 1.0)
    position: Gains = field(default_factory=lambda: Gains((15, 15, 0), (0.14142,) * 2 + (0,)))
    force: Gains = field(default_factory=lambda: Gains((0, 0, -0.05), (0, 0, 0.1)))
    velocity_feedforward: bool = True
    orientation: str = _options("open_loop", "rpy", "quaternion")
    orientation_gains: Gains = field(default_factory=lambda: Gains((15, 15, 15)))
    dls_sigma_min: float = 0.02
    dls_lambda_max: float = 0.02
    dls_wrist_sigma_min: float = 0.1
    dls_wrist_lambda_max: float = 0.1
    joint_model: str = _options("ideal", "first_order")
    joint_time_constant_s: float = 0.01
    qd_max_deg_s: tuple[float, ...] = (90.0,) * 6
    force_limit_n: float = 150.0
    sensor_max_bad_frames: int = 3
    cond_slow: float = 100.0
    cond_stop: float = 1000.0
    mount_xyz_m: tuple[float, float, float] | None = None
    mount_rpy_deg: tuple[float, float, float] | None = None
    urdf: str | None = None
    base_link: str | None = None
    tip_link: str | None = None
    wrist_link: str | None = None
    coordination: str = _options("thesis", "contact", default="contact")
    contact: ContactSpec = field(default_factory=ContactSpec)
    sensor_stale_periods: float = 2.0
    sensor_frozen_samples: int = 10
    sensor_saturated_samples: int = 2
    sensor_hold_s: float = 0.5
    sensor_recover_samples: int = 3
    qdd_max_deg_s2: tuple[float, ...] = (0.0,) * 6
    max_gap_periods: float = 3.0

    def __post_init__(self) -> None:
        _set(self, "period_s", _validate.positive("period_s", self.period_s))
        _check_option(self, "coordination")
        if (self.mount_xyz_m is None) != (self.mount_rpy_deg is None):
            raise ValueError("mount_xyz_m: give mount_xyz_m and mount_rpy_deg together")
        if self.mount_xyz_m is not None:
            _set(self, "mount_xyz_m", _vec("mount_xyz_m", self.mount_xyz_m, 3))
            _set(self, "mount_rpy_deg", _vec("mount_rpy_deg", self.mount_rpy_deg, 3))
        for name in ("sensor_stale_periods", "max_gap_periods"):
            v = _validate.positive(name, getattr(self, name))
            if v < 1.0:
                raise ValueError(f"{name}: expected at least 1 period, got {v!r}")
            _set(self, name, v)
        _set(self, "sensor_hold_s", _validate.non_negative("sensor_hold_s", self.sensor_hold_s))
        for name in ("sensor_frozen_samples", "sensor_saturated_samples",
                     "sensor_recover_samples"):  # fmt: skip
            n = getattr(self, name)
            if isinstance(n, bool) or not isinstance(n, int) or n < 0:
                raise ValueError(f"{name}: expected an integer >= 0, got {n!r}")
        qdd = _validate.vector("qdd_max_deg_s2", self.qdd_max_deg_s2, len(self.qdd_max_deg_s2))
        if qdd.size == 0 or any(v < 0 for v in qdd):
            raise ValueError(
                f"qdd_max_deg_s2: expected accelerations >= 0 (0: none), "
                f"got {self.qdd_max_deg_s2!r}"
            )
        _set(self, "qdd_max_deg_s2", tuple(float(v) for v in qdd))
        if self.urdf is not None and (not isinstance(self.urdf, str) or not self.urdf):
            raise ValueError(f"urdf: expected a path to a URDF file, got {self.urdf!r}")
        for name in ("base_link", "tip_link", "wrist_link"):
            value = getattr(self, name)
            if value is not None and (not isinstance(value, str) or not value):
                raise ValueError(f"{name}: expected a link name, got {value!r}")
            if value is not None and self.urdf is None:
                raise ValueError(f"{name}: a link of arm.urdf; set urdf too")
        for name in ("base_link", "tip_link"):
            if self.urdf is not None and getattr(self, name) is None:
                raise ValueError(f"{name}: required with urdf (the chain's first and last link)")
        _set(self, "force_limit_n", _validate.positive("force_limit_n", self.force_limit_n))
        n_bad = self.sensor_max_bad_frames
        if isinstance(n_bad, bool) or not isinstance(n_bad, int) or n_bad < 0:
            raise ValueError(f"sensor_max_bad_frames: expected an integer >= 0, got {n_bad!r}")
        lo = _validate.finite_scalar("cond_slow", self.cond_slow)
        hi = _validate.finite_scalar("cond_stop", self.cond_stop)
        if lo < 1.0:
            raise ValueError(f"cond_slow: a condition number is >= 1, got {lo!r}")
        if hi <= lo:
            raise ValueError(f"cond_stop: must be > cond_slow ({lo}), got {hi!r}")
        _set(self, "cond_slow", lo)
        _set(self, "cond_stop", hi)
        _check_option(self, "law")
        _check_option(self, "frame")
        if self.law == "coupled" and self.orientation == "open_loop":
            raise ValueError('law: "coupled" (4.23) needs orientation = "rpy" or "quaternion"')
        sel = _vec("selection", self.selection, 3)
        if any(s not in (0.0, 1.0) for s in sel):
            raise ValueError(f"selection: each entry must be 0 or 1, got {self.selection!r}")
        _set(self, "selection", sel)
        if not isinstance(self.velocity_feedforward, bool):
            raise ValueError(
                f"velocity_feedforward: expected true or false, got {self.velocity_feedforward!r}"
            )
        _check_option(self, "orientation")
        _set(self, "dls_sigma_min", _validate.non_negative("dls_sigma_min", self.dls_sigma_min))
        for name in ("dls_lambda_max", "dls_wrist_sigma_min", "dls_wrist_lambda_max"):
            _set(self, name, _validate.non_negative(name, getattr(self, name)))
        _check_option(self, "joint_model")
        _set(
            self,
            "joint_time_constant_s",
            _validate.positive("joint_time_constant_s", self.joint_time_constant_s),
        )
        qd = _validate.vector("qd_max_deg_s", self.qd_max_deg_s, len(self.qd_max_deg_s))
        if qd.size == 0 or any(v <= 0 for v in qd):
            raise ValueError(f"qd_max_deg_s: expected speeds > 0, got {self.qd_max_deg_s!r}")
        _set(self, "qd_max_deg_s", tuple(float(v) for v in qd))


@dataclass(frozen=True)
class VehicleSpec:
    """Vehicle controller, lower computer (4.3, 6.4.3, 6.6). Defaults: table 7.1.

    period_s: 0.14 s. gains: PID (6.7) on (x_v, y_v, yaw) of the error in the vehicle frame.
    posture: q* used by the reference (4.48)-(4.50), "thesis" (6.4) or "optimal" (max |det J_p|
    with q1 = 0, wrist as in (6.4)). hysteresis: the variant (6.5), the vehicle moves only once
    w(q) < w_low_ratio w(q*), and stops once w(q) > w_high_ratio w(q*).
    alignment: force alignment of the heading (4.51)-(4.57), on above ``alignment_threshold_n``
    (F of 4.54, N), filtered by H(s) = 1/(1 + T s), T = ``alignment_filter_s`` (6.6).
    tau_max: the thrusters' bound on |tau| per axis (N, N, N m; 0: none), with clamping
    anti-windup. nav_stale_periods: navigation older than this many periods, or not finite,
    is invalid: tau = 0, integrators frozen, NAV_INVALID (docs/safety.md).

    A 6-DOF vehicle (``rov.model = "bluerov2_heavy"``) also controls its depth and attitude:
    ``heave_roll_pitch_gains`` the PID (6.6) on (z_v, roll about the front y_v, pitch about the
    starboard x_v) of the error in v (0 for the planar thesis: those axes do not move); the
    reference attitude is level (roll and pitch 0) at the heading of (4.49).
    ``restoring_feedforward``: add g(R_wv) of (3.1), cancelling weight and buoyancy.
    ``contact_feedforward``: subtract the measured contact wrench tau_E (4.51), so the
    vehicle holds its place against the press.
    """

    period_s: float = 0.14
    gains: Gains = field(default_factory=lambda: Gains((100, 100, 50), (0, 0, 0), (2.5, 2.5, 2.5)))
    posture: str = _options("thesis", "optimal")
    hysteresis: bool = False
    w_low_ratio: float = 0.8
    w_high_ratio: float = 0.95
    alignment: bool = False
    alignment_threshold_n: float = 2.0
    alignment_filter_s: float = 1.0
    tau_max: tuple[float, float, float] = (0.0, 0.0, 0.0)
    nav_stale_periods: float = 3.0
    heave_roll_pitch_gains: Gains = field(default_factory=Gains)
    restoring_feedforward: bool = False
    contact_feedforward: bool = False

    def __post_init__(self) -> None:
        _set(self, "period_s", _validate.positive("period_s", self.period_s))
        for name in ("restoring_feedforward", "contact_feedforward"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name}: expected true or false, got {getattr(self, name)!r}")
        tau_max = _vec("tau_max", self.tau_max, 3)
        if any(v < 0 for v in tau_max):
            raise ValueError(f"tau_max: each entry must be >= 0 (0: no bound), got {tau_max!r}")
        _set(self, "tau_max", tau_max)
        stale = _validate.positive("nav_stale_periods", self.nav_stale_periods)
        if stale < 1.0:
            raise ValueError(f"nav_stale_periods: expected at least 1 period, got {stale!r}")
        _set(self, "nav_stale_periods", stale)
        _check_option(self, "posture")
        for name in ("hysteresis", "alignment"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name}: expected true or false, got {getattr(self, name)!r}")
        lo = _validate.positive("w_low_ratio", self.w_low_ratio)
        hi = _validate.positive("w_high_ratio", self.w_high_ratio)
        if not lo < hi <= 1.0:
            raise ValueError(f"w_high_ratio: need w_low_ratio < w_high_ratio <= 1, got {lo}, {hi}")
        _set(self, "w_low_ratio", lo)
        _set(self, "w_high_ratio", hi)
        _set(
            self,
            "alignment_threshold_n",
            _validate.non_negative("alignment_threshold_n", self.alignment_threshold_n),
        )
        _set(
            self,
            "alignment_filter_s",
            _validate.positive("alignment_filter_s", self.alignment_filter_s),
        )


@dataclass(frozen=True)
class RovSpec:
    """The vehicle's model (3.1) and how it is actuated; defaults: the thesis (table 6.1).

    model: "reduced", the thesis's model (3.12)-(3.14) of surge, sway and yaw, which is (3.1)
    restricted to the plane (diagonal M, no restoring forces): ``m`` masses and inertia with
    added mass (kg, kg, kg m^2), each > 0, ``d_lin`` linear damping, each > 0 (D positive
    definite, 3.5b), ``d_quad`` quadratic damping, each >= 0 (on x_v, y_v and about z_v); or
    "bluerov2_heavy", the full (3.1) with restoring forces of the BlueROV2 Heavy from the
    published set ``parameters``: "vonbenzon2022" (von Benzon et al. 2022) or "wu2018"
    (Wu 2018), :meth:`uvms.vehicles.rov6.Rov6Params.bluerov2_heavy` (m, d_lin, d_quad unused).
    actuation: "nomad" (the thesis: the Nomad XR4000 follows the emulated ROV's velocity,
    fig. 3.5; the reduced model only), "wrench" (the controller's tau acts on the model
    directly) or "thrusters" (tau allocated to the thrusters of ``[thrusters]``, through their
    curve and lag; the BlueROV2 Heavy only).
    current_w: the ocean current in w (m/s), constant and irrotational (3.1 on the relative
    velocity); in the plane (z = 0) for the reduced model.
    The reduced model's ``m`` (m1, m2, m6: kg, kg, kg m^2), ``d_lin`` (N s/m, N s/m,
    N m s/rad) and ``d_quad`` (N s^2/m^2, N s^2/m^2, N m s^2/rad^2), table 6.1's 185 kg ROV of
    Fjellstad & Fossen (1994), are also the parameters of :mod:`uvms.vehicles.rov3` (its
    ``Rov3Params`` is this class, with model = "reduced").
    """

    m: tuple[float, float, float] = (215.0, 265.0, 80.0)
    d_lin: tuple[float, float, float] = (70.0, 100.0, 50.0)
    d_quad: tuple[float, float, float] = (100.0, 200.0, 100.0)
    model: str = _options("reduced", "bluerov2_heavy")
    parameters: str = _options("vonbenzon2022", "wu2018")
    actuation: str = _options("nomad", "wrench", "thrusters")
    current_w: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def __post_init__(self) -> None:
        for name in ("model", "parameters", "actuation"):
            _check_option(self, name)
        _set(self, "current_w", _vec("current_w", self.current_w, 3))
        if self.model == "reduced" and self.current_w[2] != 0.0:
            raise ValueError(
                "current_w: the reduced model moves in the plane; z must be 0, got "
                f"{self.current_w!r}"
            )
        if self.actuation == "nomad" and self.model != "reduced":
            raise ValueError(
                'actuation: "nomad" emulates the planar reduced model; a 6-DOF model takes '
                '"wrench" or "thrusters"'
            )
        if self.actuation == "thrusters" and self.model != "bluerov2_heavy":
            raise ValueError(
                'actuation: "thrusters" are the BlueROV2 Heavy\'s eight T200; set '
                'model = "bluerov2_heavy"'
            )
        for name in ("m", "d_lin", "d_quad"):
            v = _vec(name, getattr(self, name), 3)
            if name != "d_quad" and any(x <= 0 for x in v):
                raise ValueError(f"{name}: each entry must be > 0, got {getattr(self, name)!r}")
            if any(x < 0 for x in v):
                raise ValueError(f"{name}: each entry must be >= 0, got {getattr(self, name)!r}")
            _set(self, name, v)


@dataclass(frozen=True)
class NomadSpec:
    """The Nomad XR4000's velocity loop (fig. 3.4); also the parameters of
    :mod:`uvms.vehicles.nomad` (its ``NomadParams`` is this class).

    tau_s: time constant of the first-order lag (s). The thesis gives no number (fig. 3.4 only
    calls the response fast); 0.08 s is an assumption in the 0.05-0.1 s range of the spec.
    v_max: translational speed limit (m/s); a_max: translational acceleration limit (m/s^2);
    omega_max: yaw-rate limit (rad/s); alpha_max: yaw acceleration limit (rad/s^2); each > 0.
    The defaults (1 m/s, 2 m/s^2, 3 rad/s, 6 rad/s^2) are assumptions of the order of an
    indoor holonomic base of the XR4000's size and class, not manufacturer data; the thesis's
    experiments stay well below them (vehicle speeds of tenths of m/s).
    """

    tau_s: float = 0.08
    v_max: float = 1.0
    omega_max: float = 3.0
    a_max: float = 2.0
    alpha_max: float = 6.0

    def __post_init__(self) -> None:
        for name in ("tau_s", "v_max", "omega_max", "a_max", "alpha_max"):
            _set(self, name, _validate.positive(name, getattr(self, name)))


@dataclass(frozen=True)
class ThrusterSpec:
    """The thrusters of ``rov.actuation = "thrusters"``: ``layout`` "bluerov2_heavy" (its eight
    T200 at 16 V, vectored and vertical, :func:`uvms.vehicles.thrusters.bluerov2_heavy_thrusters`),
    ``time_constant_s`` the thrust's first-order lag (s, >= 0; 0: none; assumed 0.1 s)."""

    layout: str = _options("bluerov2_heavy")
    time_constant_s: float = 0.1

    def __post_init__(self) -> None:
        _check_option(self, "layout")
        _set(self, "time_constant_s",
             _validate.non_negative("time_constant_s", self.time_constant_s))  # fmt: skip


@dataclass(frozen=True)
class SensorSpec:
    """The wrist force/torque sensor (6.2): the run's, and the parameters of
    :func:`uvms.contact.sensor_step`. Wrench order [f; m] in the wrist frame p (N, N m).

    bias: (6,) constant offset added to the true wrench (N, N m). noise_std: (6,) standard
    deviation of the Gaussian white noise added per sample, each >= 0. time_constant_s:
    T >= 0 of the first-order low-pass (s); 0 switches the filter off. saturation: (6,)
    symmetric limits (N, N m), each >= 0; 0 means no limit on that axis (:attr:`limit`: the
    kernels' form, +inf there). sample_rate_hz: > 0, the rate of new samples (Hz); the JR3
    samples up to 8 kHz. seed: integer >= 0 for the noise generator (numpy PCG64). The thesis
    gives no noise or filter figures: the defaults are an ideal sensor, and the built-in
    scenarios state theirs.
    """

    bias: tuple[float, ...] = (0.0,) * 6
    noise_std: tuple[float, ...] = (0.0,) * 6
    time_constant_s: float = 0.0
    saturation: tuple[float, ...] = (0.0,) * 6
    sample_rate_hz: float = 8000.0
    seed: int = 0

    def __post_init__(self) -> None:
        for name in ("bias", "noise_std", "saturation"):
            v = _vec(name, getattr(self, name), 6)
            if name != "bias" and any(x < 0 for x in v):
                raise ValueError(f"{name}: each entry must be >= 0, got {getattr(self, name)!r}")
            _set(self, name, v)
        _set(
            self, "time_constant_s", _validate.non_negative("time_constant_s", self.time_constant_s)
        )
        _set(self, "sample_rate_hz", _validate.positive("sample_rate_hz", self.sample_rate_hz))
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"seed: expected an integer >= 0, got {self.seed!r}")
        if self.seed >= 2**63:
            raise ValueError(f"seed: must be < 2**63, got {self.seed!r}")

    @property
    def limit(self) -> tuple[float, ...]:
        """(6,) the saturation as the kernels take it (N, N m): ``saturation`` with +inf where
        it is 0 (no limit). The one place where the file's 0 becomes inf."""
        return tuple(math.inf if v == 0.0 else v for v in self.saturation)


@dataclass(frozen=True)
class PushSpec:
    """An external push on the tool (a person with a board, chapter 8), in the world frame w;
    also the parameters of :func:`uvms.contact.push_force`.

    t_start_s: start time (s), >= 0. duration_s: > 0, total length of the push, ramps
    included (s). force_n: (3,) force on the tool on the flat top, in w (N). rise_s: length of
    each raised-cosine ramp, ``0 <= 2 rise_s <= duration_s`` (s); 0 gives a rectangular push
    on ``[t_start_s, t_start_s + duration_s)``. The thesis gives no profile (8.1.1, 8.1.2).
    """

    t_start_s: float = 5.0
    duration_s: float = 10.0
    force_n: tuple[float, float, float] = (-10.0, 0.0, 0.0)
    rise_s: float = 1.0

    def __post_init__(self) -> None:
        _set(self, "t_start_s", _validate.non_negative("t_start_s", self.t_start_s))
        _set(self, "duration_s", _validate.positive("duration_s", self.duration_s))
        _set(self, "force_n", _vec("force_n", self.force_n, 3))
        rise = _validate.non_negative("rise_s", self.rise_s)
        if 2 * rise > self.duration_s:
            raise ValueError(f"rise_s: 2 * rise_s must be <= duration_s ({self.duration_s})")
        _set(self, "rise_s", rise)


@dataclass(frozen=True)
class ToolSpec:
    """The tool beyond the force/torque sensor, for the tool's gravity and buoyancy
    (docs/safety.md, :mod:`uvms.kernels.tool`): mass_kg (kg), com_m (3,) its centre of mass,
    where buoyancy is taken to act too (an assumption), in the wrist frame p from the wrist
    centre (m), volume_m3 the water it displaces (m^3), water_density (kg/m^3; sea water).
    The plant's sensor feels the tool's weight and buoyancy; the controllers remove them for
    the current wrist orientation. tare_at_start: tare the sensor at t = 0 (the reading there
    minus the tool's wrench is taken as the sensor's offset). Defaults: no tool load, no tare
    (the thesis's runs)."""

    mass_kg: float = 0.0
    com_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    volume_m3: float = 0.0
    water_density: float = 1025.0
    tare_at_start: bool = False

    def __post_init__(self) -> None:
        _set(self, "mass_kg", _validate.non_negative("mass_kg", self.mass_kg))
        _set(self, "com_m", _vec("com_m", self.com_m, 3))
        _set(self, "volume_m3", _validate.non_negative("volume_m3", self.volume_m3))
        _set(self, "water_density", _validate.non_negative("water_density", self.water_density))
        if not isinstance(self.tare_at_start, bool):
            raise ValueError(f"tare_at_start: expected true or false, got {self.tare_at_start!r}")


MAX_FAULTS = 16  # [[faults]] tables in one scenario
FAULT_KINDS = (
    "sensor_freeze", "sensor_nan", "sensor_saturate", "sensor_slow", "nav_nan", "nav_freeze",
    "joint_read_nan", "thruster_fail",
)  # fmt: skip
_FAULT_KEYS = {"sensor_saturate": ("level_n",), "sensor_slow": ("rate_hz",),
               "joint_read_nan": ("joint",), "thruster_fail": ("thruster",)}  # fmt: skip
#: thrusters a ``thruster_fail`` fault may name (the BlueROV2 Heavy's, thr_1..thr_8)
N_THRUSTERS = 8


@dataclass(frozen=True)
class FaultSpec:
    """An injected measurement fault (``[[faults]]``, docs/safety.md), active from start_s
    for duration_s (s), applied by the plant to what the controllers read
    (:mod:`uvms.kernels.inject`); the plant's physics is unchanged.

    kind: "sensor_freeze" (the reading repeats bit for bit, counter and timestamp go on),
    "sensor_nan" (every channel NaN), "sensor_saturate" (the force channels clipped at
    ``level_n`` N, flagged saturated), "sensor_slow" (samples delivered at ``rate_hz``),
    "nav_nan" (pose and velocity NaN), "nav_freeze" (the odometry repeats, its timestamp
    too), "joint_read_nan" (joint ``joint``, 1-based, reads NaN). Keys of another kind must
    be absent.

    "thruster_fail" is not a measurement fault but the plant's: thruster ``thruster`` (1..8,
    the column thr_N) gives no thrust from start_s for duration_s, and the allocation is
    recomputed over the others; afterwards it is commanded again. A duration past the run's
    end (e.g. ``duration_s = 1e9``) keeps it failed until the end. Only a vehicle with
    thrusters (``rov.actuation = "thrusters"``) takes it (:mod:`uvms.scenarios.fault_checks`).
    """

    kind: str = field(default="", metadata={"choices": FAULT_KINDS})  # required
    start_s: float = 1.0
    duration_s: float = 1.0
    level_n: float | None = None
    rate_hz: float | None = None
    joint: int | None = None
    thruster: int | None = None

    def __post_init__(self) -> None:
        if self.kind == "":
            raise ValueError(f"kind: required, one of {', '.join(FAULT_KINDS)}")
        _check_option(self, "kind")
        _set(self, "start_s", _validate.non_negative("start_s", self.start_s))
        _set(self, "duration_s", _validate.positive("duration_s", self.duration_s))
        own = _FAULT_KEYS.get(self.kind, ())
        for name in ("level_n", "rate_hz", "joint", "thruster"):
            if name not in own and getattr(self, name) is not None:
                raise ValueError(f"{name}: not a key of kind = {self.kind!r}")
            if name in own and getattr(self, name) is None:
                raise ValueError(f"{name}: required for kind = {self.kind!r}")
        if self.level_n is not None:
            _set(self, "level_n", _validate.positive("level_n", self.level_n))
        if self.rate_hz is not None:
            _set(self, "rate_hz", _validate.positive("rate_hz", self.rate_hz))
        j = self.joint
        if j is not None and (isinstance(j, bool) or not isinstance(j, int) or not 1 <= j <= 6):
            raise ValueError(f"joint: expected a joint number 1..6, got {j!r}")
        n = self.thruster
        if n is not None and (
            isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= N_THRUSTERS
        ):
            raise ValueError(f"thruster: expected a thruster number 1..{N_THRUSTERS}, got {n!r}")


@dataclass(frozen=True)
class StabilitySpec:
    """Magnitudes past which the simulated state counts as diverged (checked every plant step).

    max_speed: joint rates (rad/s) and vehicle velocities nu, eta_dot (m/s, rad/s).
    max_force_n: contact, push and measured forces, and the vehicle's control tau (N, N m).
    max_distance_m: vehicle and tool positions from the world origin (m). Far above anything a
    sound run of the ZENOM reaches (0.1 m/s, 0.1 kN, 1 m), far below float overflow.
    """

    max_speed: float = 100.0
    max_force_n: float = 1.0e5
    max_distance_m: float = 1.0e3

    def __post_init__(self) -> None:
        for name in ("max_speed", "max_force_n", "max_distance_m"):
            _set(self, name, _validate.positive(name, getattr(self, name)))


@dataclass(frozen=True)
class Scenario:
    """One run. duration_s > 0; plant_dt_s > 0 (default 1 ms) must divide both control
    periods into whole ticks. q0_deg: initial joints (deg), default q* (6.4); vehicle0: initial
    (x m, y m, yaw deg) of D.1, level, at height vehicle0_z (m, z up). tip_stiffness: K of the
    compliant tip (N/m, D.3).
    stability: when the run counts as diverged (:class:`StabilitySpec`)."""

    name: str = "custom"
    description: str = ""
    duration_s: float = 25.0
    plant_dt_s: float = 0.001
    q0_deg: tuple[float, ...] = Q_STAR_DEG
    vehicle0: tuple[float, float, float] = (0.0, 0.0, 0.0)
    vehicle0_z: float = 0.0
    tip_stiffness: float = TIP_STIFFNESS
    surface: SurfaceSpec = field(default_factory=SurfaceSpec)
    task: TaskSpec = field(default_factory=TaskSpec)
    arm: ArmSpec = field(default_factory=ArmSpec)
    vehicle: VehicleSpec = field(default_factory=VehicleSpec)
    rov: RovSpec = field(default_factory=RovSpec)
    nomad: NomadSpec = field(default_factory=NomadSpec)
    thrusters: ThrusterSpec = field(default_factory=ThrusterSpec)
    sensor: SensorSpec = field(default_factory=SensorSpec)
    pushes: tuple[PushSpec, ...] = ()
    stability: StabilitySpec = field(default_factory=StabilitySpec)
    faults: tuple[FaultSpec, ...] = ()
    tool: ToolSpec = field(default_factory=ToolSpec)

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise ValueError(f"name: expected a non-empty string, got {self.name!r}")
        if not isinstance(self.description, str):
            raise ValueError(f"description: expected a string, got {self.description!r}")
        _set(self, "duration_s", _validate.positive("duration_s", self.duration_s))
        dt = _validate.positive("plant_dt_s", self.plant_dt_s)
        _set(self, "plant_dt_s", dt)
        for name, period in (
            ("arm.period_s", self.arm.period_s),
            ("vehicle.period_s", self.vehicle.period_s),
        ):
            ticks = period / dt
            if not math.isfinite(ticks) or ticks > 1e9:
                raise ValueError(f"plant_dt_s: {dt} s is too small for {name} ({period} s)")
            if abs(ticks - round(ticks)) > 1e-6 * ticks or round(ticks) < 1:
                raise ValueError(f"{name}: {period} s is not a whole number of plant_dt_s ({dt} s)")
        _set(
            self,
            "q0_deg",
            tuple(float(v) for v in _validate.vector("q0_deg", self.q0_deg, len(self.q0_deg))),
        )
        _set(self, "vehicle0", _vec("vehicle0", self.vehicle0, 3))
        _set(self, "vehicle0_z", _validate.finite_scalar("vehicle0_z", self.vehicle0_z))
        if self.rov.model == "reduced" and self.vehicle0_z != 0.0:
            raise ValueError("vehicle0_z: the reduced model moves in the plane z = 0")
        _set(self, "tip_stiffness", _validate.positive("tip_stiffness", self.tip_stiffness))
        if self.task.kind == "circle" and self.surface.kind != "cylinder":
            raise ValueError(
                "task.kind: a circle follows the cylinder of [surface]; "
                'set surface.kind = "cylinder"'
            )
        if len(self.faults) > MAX_FAULTS:
            n = len(self.faults)
            raise ValueError(f"faults: at most {MAX_FAULTS} [[faults]] tables, got {n}")
        if self.task.force_n > 0 and self.surface.kind == "none":
            raise ValueError("task.force_n: force control needs a [surface]")
        if not math.isfinite(self.duration_s / dt) or self.duration_s / dt > 1e8:
            raise ValueError(f"duration_s: {self.duration_s / dt:.3g} plant steps is too many")
        check_force_set_point(self)  # below the force limit and the sensor's range
        check_plant_faults(self)  # thruster_fail needs thrusters
