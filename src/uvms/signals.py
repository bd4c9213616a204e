"""The names, units and meanings of the logged signals, one row per arm-controller tick.

A leaf module (no imports from the package), so the kernels can derive the log's column
indices from these names (:mod:`uvms.kernels.loop`) and :mod:`uvms.sim.result` can
re-export them. The first columns are the contract of design.md (``signals.csv``), in this
order; the rest are diagnostics. Units are SI and radians; forces use the thesis's sign
(compression negative).

One column set for every platform: a planar vehicle logs its height, roll, pitch and their
velocities and controls as 0, a vehicle without thrusters its thruster columns as 0, and an
arm of fewer than six joints its missing joints' ``q`` and ``u`` as 0.
"""

from __future__ import annotations

__all__ = ["SIGNALS", "CONTRACT_COLUMNS", "index_of"]

# name -> (unit, description). Order: the contract's columns first, as in design.md.
SIGNALS: dict[str, tuple[str, str]] = {
    "t": ("s", "time"),
    "ee_x": ("m", "tool tip in w, deformed (on the surface when in contact)"),
    "ee_y": ("m", ""),
    "ee_z": ("m", ""),
    "ee_ref_x": ("m", "desired tool tip in w"),
    "ee_ref_y": ("m", ""),
    "ee_ref_z": ("m", ""),
    "force_x": ("N", "measured force on the tool, wrist frame p"),
    "force_y": ("N", ""),
    "force_z": ("N", ""),
    "veh_x": ("m", "vehicle pose in w (D.1)"),
    "veh_y": ("m", ""),
    "veh_yaw": ("rad", "heading phi of D.1"),
    "veh_ref_x": ("m", "vehicle reference (4.48), (4.58)"),
    "veh_ref_y": ("m", ""),
    "veh_ref_yaw": ("rad", "heading reference with force alignment (4.57)"),
    "q1": ("rad", "joints"),
    "q2": ("rad", ""),
    "q3": ("rad", ""),
    "q4": ("rad", ""),
    "q5": ("rad", ""),
    "q6": ("rad", ""),
    "veh_force_x": ("N", "measured force carried to the vehicle frame v (4.51)"),
    "veh_force_y": ("N", ""),
    # diagnostics
    "torque_x": ("N m", "measured moment, wrist frame p, about the wrist centre"),
    "torque_y": ("N m", ""),
    "torque_z": ("N m", ""),
    "force_ref_z": ("N", "desired force along p_z (thesis sign)"),
    "ep_x": ("m", "position error x_e^d - x_e in the control frame (rigid tip)"),
    "ep_y": ("m", ""),
    "ep_z": ("m", ""),
    "ef_z": ("N", "force error f^d - f along the force axis of the control frame"),
    "ori_err": ("rad", "angle of R_we^T R_we^d"),
    "ee_rigid_x": ("m", "undeformed tool point in w"),
    "ee_rigid_y": ("m", ""),
    "ee_rigid_z": ("m", ""),
    "penetration": ("m", "depth of the rigid tool point in the surface"),
    "u1": ("rad/s", "joint velocity commands"),
    "u2": ("rad/s", ""),
    "u3": ("rad/s", ""),
    "u4": ("rad/s", ""),
    "u5": ("rad/s", ""),
    "u6": ("rad/s", ""),
    "veh_u": ("m/s", "emulated ROV body velocity nu (v frame)"),
    "veh_v": ("m/s", ""),
    "veh_r": ("rad/s", ""),
    "veh_tau_x": ("N", "vehicle PID output tau (6.7), v frame"),
    "veh_tau_y": ("N", ""),
    "veh_tau_yaw": ("N m", ""),
    "veh_moment_z": ("N m", "contact moment about the vehicle's z axis (4.51)"),
    "push_x": ("N", "external push on the tool, w"),
    "push_y": ("N", ""),
    "push_z": ("N", ""),
    "manipulability": ("m^3", "|det J_p| of the arm joints (6.3)"),
    "heading_offset": ("rad", "filtered force-alignment offset mu of (4.52)"),
    "vehicle_moving": ("1", "hysteresis switch Gamma of (6.5)"),
    "dls_active": ("1", "1 when damped least squares replaced the inverse"),
    "joint_limited": ("1", "1 when a joint command was cut by a position or speed limit"),
    "sensor_saturated": ("1", "1 when a sensor axis was at its limit"),
    "arm_cond": ("1", "condition number of the Jacobians the arm controller inverted"),
    "speed_scale": ("1", "factor the arm command was slowed by near a singularity (0..1)"),
    "wrench_held": ("1", "1 when the sensor frame was not finite and the last good one held"),
    # the contact coordination (arm.coordination = "contact", docs/contact.md); 0 in "thesis"
    "contact_state": ("1", "0 free, 1 approach, 2 touch-down, 3 contact, 4 lost contact"),
    "normal_est_x": ("1", "estimated outward surface normal, w (unit)"),
    "normal_est_y": ("1", ""),
    "normal_est_z": ("1", ""),
    "normal_est_std": ("rad", "the estimated normal's angular standard deviation (confidence)"),
    "surface_curvature": ("1/m", "estimated curvature along the path (1/radius; 0: a plane)"),
    "sensor_health": ("1", "why the force sample is not trusted: a uvms.faults.Fault value, 0 ok"),
    "force_hold": ("1", "1 when the force axes held (untrusted force sample or navigation)"),
    "nav_invalid": ("1", "1 when navigation was not finite or stale and the vehicle held"),
    "tau_limited": ("1", "1 when vehicle.tau_max cut the vehicle command"),
    "qdd_limited": ("1", "1 when arm.qdd_max_deg_s2 cut the joint command"),
    # a 6-DOF vehicle (rov.model = "bluerov2_heavy"); 0 for the planar thesis
    "veh_z": ("m", "vehicle height z of x_w (z up: negative under the surface)"),
    "veh_roll": ("rad", "vehicle roll, about its front axis y_v"),
    "veh_pitch": ("rad", "vehicle pitch, about its starboard axis x_v"),
    "veh_ref_z": ("m", "vehicle height reference (4.48)"),
    "veh_w": ("m/s", "vehicle body velocity nu along z_v (up)"),
    "veh_p": ("rad/s", "vehicle body angular velocity nu about x_v (starboard: the pitch rate)"),
    "veh_q": ("rad/s", "vehicle body angular velocity nu about y_v (front: the roll rate)"),
    "veh_tau_z": ("N", "vehicle control tau along z_v"),
    "veh_tau_roll": ("N m", "vehicle control tau about the front y_v (roll)"),
    "veh_tau_pitch": ("N m", "vehicle control tau about the starboard x_v (pitch)"),
    # thrusters (rov.actuation = "thrusters"); 0 otherwise
    **{
        f"thr_{i}": ("1", "normalised thruster command in [-1, 1]" if i == 1 else "")
        for i in range(1, 9)
    },
    "thr_saturated": ("1", "1 when the allocation scaled the wrench down to keep |thr| <= 1"),
    "thr_alive": ("1", "number of thrusters the allocation uses (8; 7 after a thruster_fail)"),
}

CONTRACT_COLUMNS: tuple[str, ...] = tuple(SIGNALS)[: list(SIGNALS).index("veh_force_y") + 1]


def index_of(*names: str) -> int:
    """Column of ``names[0]``, checking that ``names`` are consecutive columns (a vector)."""
    order = list(SIGNALS)
    i = order.index(names[0])
    if tuple(order[i : i + len(names)]) != names:
        raise ValueError(f"signals {names} are not consecutive columns")
    return i
