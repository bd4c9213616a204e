"""The faults that stop a run: one enumeration, each message rendered by one function.

Kernels carry a fault as its integer value (``int(Fault.FORCE_LIMIT)``) together with the one
number its message quotes (the force in N, the condition number, the count of bad frames, the
peak of a diverged quantity); :func:`message` renders the text that ``Result.stop_reason`` and
the runtime show. Nothing is parsed back from strings.

The run is also checked after every plant step: :data:`CHECKED` names each quantity of the
state that must stay finite and within its bound (:func:`state_bounds`), in the order the
kernels check them (``uvms.kernels.loop.diverged``); a :attr:`Fault.DIVERGED` carries the index
of the quantity as its ``detail``.
"""

from __future__ import annotations

import math
from enum import IntEnum

from uvms.scenarios.schema import ArmSpec, StabilitySpec

__all__ = ["Fault", "CHECKED", "state_bounds", "message"]


class Fault(IntEnum):
    """Why a run stopped (0: it did not). Values are what the kernels store."""

    NONE = 0
    FORCE_LIMIT = 1  # |f_p| > arm.force_limit_n (protective stop); value: |f_p| (N)
    SENSOR = 2  # too many non-finite sensor frames in a row; value: the count
    COND_STOP = 3  # condition number >= arm.cond_stop; value: the condition number
    TASK_VELOCITY = 4  # the arm's task velocity v_e_b is not finite (the law diverged)
    COMMAND = 5  # the joint command u is not finite
    SINGULAR = 6  # an exactly singular Jacobian solved without damping
    DIVERGED = 7  # a checked quantity of the state left its bound; value: its peak
    # the measurements lie (docs/safety.md): a hold escalated after arm.sensor_hold_s
    SENSOR_STALE = 8  # the newest force sample is too old; value: the hold's length (s)
    SENSOR_FROZEN = 9  # the sample counter stopped or the reading repeats; value: hold (s)
    SENSOR_SATURATED = 10  # a channel at its range for too long; value: hold (s)
    NAV_INVALID = 11  # navigation not finite or stale (the vehicle holds); value: hold (s)
    JOINT_READ = 12  # a joint reading is not finite; value: the joint (1-based)
    TIME_GAP = 13  # ticks more than arm.max_gap_periods apart, held too long; value: hold (s)
    NO_CONTACT = 14  # contact coordination: (re-)approached arm.contact.reapproach_m without
    # touching; value: the distance travelled (m)


# the state checked every plant step: (what, unit, attribute of StabilitySpec or a bound)
CHECKED: tuple[tuple[str, str, str | float], ...] = (
    ("joint angles q", "rad", 1e6),
    ("joint rates q_dot", "rad/s", "max_speed"),
    ("vehicle position x_w", "m", "max_distance_m"),
    ("vehicle heading (eta yaw)", "rad", 1e6),
    ("vehicle velocity eta_dot", "m/s, rad/s", "max_speed"),
    ("vehicle body velocity nu", "m/s, rad/s", "max_speed"),
    ("tool position", "m", "max_distance_m"),
    ("measured wrench", "N, N m", "max_force_n"),
    ("contact wrench on the vehicle tau_E", "N, N m", "max_force_n"),
    ("vehicle control tau", "N, N m", "max_force_n"),
    ("contact force", "N", "max_force_n"),
    ("push force", "N", "max_force_n"),
)


_HELD = {
    Fault.SENSOR_STALE: "force samples stale",
    Fault.SENSOR_FROZEN: "force samples frozen",
    Fault.SENSOR_SATURATED: "force sensor saturated",
}


def state_bounds(lim: StabilitySpec) -> tuple[float, ...]:
    """The bound of each entry of :data:`CHECKED` (its unit)."""
    return tuple(float(b if not isinstance(b, str) else getattr(lim, b)) for _, _, b in CHECKED)


def message(
    fault: Fault | int,
    t: float,
    value: float = 0.0,
    arm: ArmSpec | None = None,
    stability: StabilitySpec | None = None,
    detail: int = 0,
) -> str:
    """The one text of ``fault`` at time ``t`` (s); "" for :attr:`Fault.NONE`.

    value: the number the fault quotes (see :class:`Fault`). arm, stability: the limits the
    message names (defaults when None). detail: for :attr:`Fault.DIVERGED`, the index of the
    quantity in :data:`CHECKED`.
    """
    fault = Fault(int(fault))
    a = ArmSpec() if arm is None else arm
    at = f"at t = {t:.3f} s"
    if fault is Fault.NONE:
        return ""
    if fault is Fault.FORCE_LIMIT:
        return (
            f"protective stop {at}: measured force {value:.1f} N > "
            f"arm.force_limit_n = {a.force_limit_n:g} N"
        )
    if fault is Fault.SENSOR:
        return (
            f"sensor fault {at}: {int(value)} non-finite force/torque frames in a row "
            f"(arm.sensor_max_bad_frames = {a.sensor_max_bad_frames})"
        )
    if fault is Fault.COND_STOP:
        return (
            f"singularity {at}: condition number {value:.3g} of the arm's Jacobian >= "
            f"arm.cond_stop = {a.cond_stop:g}"
        )
    if fault is Fault.SINGULAR:
        return f"singularity {at}: the arm's Jacobian is singular"
    if fault is Fault.TASK_VELOCITY:
        return f"unstable {at}: the arm's task velocity is not finite (the control law diverged)"
    if fault is Fault.COMMAND:
        return f"unstable {at}: the joint command u is not finite"
    if fault is Fault.NO_CONTACT:
        return (
            f"no contact {at}: approached {value:.3f} m along the estimated normal without "
            f"touching (arm.contact.reapproach_m = {a.contact.reapproach_m:g} m)"
        )
    if fault in _HELD:
        return (
            f"protective stop {at}: {_HELD[fault]} for {value:.3f} s > "
            f"arm.sensor_hold_s = {a.sensor_hold_s:g} s (held, then stopped)"
        )
    if fault is Fault.NAV_INVALID:
        return f"navigation invalid {at}: the pose is not finite or stale (the vehicle holds)"
    if fault is Fault.JOINT_READ:
        return f"protective stop {at}: the reading of joint {int(value)} is not finite"
    if fault is Fault.TIME_GAP:
        return (
            f"timing fault {at}: ticks more than arm.max_gap_periods = {a.max_gap_periods:g} "
            f"periods apart (or not in order), held for {value:.3f} s > arm.sensor_hold_s = "
            f"{a.sensor_hold_s:g} s"
        )
    what, unit, key = CHECKED[detail]
    bound = state_bounds(StabilitySpec() if stability is None else stability)[detail]
    if not math.isfinite(value):
        return f"unstable {at}: {what} is not finite ({value})"
    limit = f"stability.{key}" if isinstance(key, str) else "the bound"
    return f"unstable {at}: {what} reached {value:.3g} {unit} > {limit} = {bound:g}"
