"""Where each number sits in the compiled engine's flat arrays (state, parameters, flags).

The kernels take a handful of flat arrays instead of objects: ``s`` (float64) the evolving
state of the plant and both controllers, ``fp`` (float64) the parameters, ``ip`` (int64) the
integer counts and option flags, ``pushes`` (n, 6) and ``noise`` (m, 6). The offsets below are
plain integers, frozen into the kernels when they compile (numba reads module globals as
constants). The package drops its whole kernel cache when any of its sources changes (see
``uvms.sim.compiled.__init__``), so an edit here recompiles every kernel.
"""

from __future__ import annotations

__all__ = ["COLUMNS"]


class _Offsets:
    def __init__(self) -> None:
        self.n = 0

    def take(self, size: int = 1) -> int:
        at = self.n
        self.n += size
        return at


# -- state s ------------------------------------------------------------------------------
_s = _Offsets()
S_Q = _s.take(6)  # joints q (rad)
S_QD = _s.take(6)  # joint rates q_dot (rad/s)
S_ETA = _s.take(3)  # Nomad pose (m, m, rad)
S_ETAD = _s.take(3)  # Nomad world velocity
S_NU = _s.take(3)  # emulated ROV body velocity (v)
S_SY = _s.take(6)  # sensor filter state y
S_SOUT = _s.take(6)  # sensor output (the reading), wrist frame [f; m]
S_SSAT = _s.take(6)  # sensor saturated flags (0/1)
S_STF = _s.take()  # time of the filter state (s)
S_SKL = _s.take()  # index of the last sample, -1 before the first
S_SNI = _s.take()  # next row of the noise table
S_TAUE6 = _s.take(6)  # measured wrench carried to v (4.51)
S_XR = _s.take(3)  # rigid tool point in w
S_XT = _s.take(3)  # deformed tip in w
S_DELTA = _s.take()  # penetration (m)
S_PUSH = _s.take(3)  # push force in w (N)
S_FW = _s.take(3)  # contact force on the tool in w (N)
S_JLIM = _s.take()  # a joint hit a limit in the last plant step
S_U = _s.take(6)  # held joint command (rad/s)
S_VTAU = _s.take(3)  # held vehicle control tau (v)
S_VREF = _s.take(3)  # vehicle reference (4.58)
S_MU = _s.take()  # filtered heading offset (4.52)
S_MOVING = _s.take()  # hysteresis switch Gamma (6.5)
S_PHIP = _s.take()  # previous heading reference (unwrap)
S_PHIP_SET = _s.take()
S_PIDX = _s.take(7)  # position PID: integral (3), e_prev (3), e_prev set
S_PIDF = _s.take(7)  # force PID
S_PIDV = _s.take(7)  # vehicle PID
S_LSL = _s.take()  # a joint was limited since the last log row
S_CNT = _s.take(3)  # counts: dls ticks, joint-limited ticks, sensor-saturated ticks
S_ROW = _s.take()  # log rows written
S_STOP = _s.take()  # 0 running; 1 an arm fault (code in S_FAULT); 2 the state diverged
S_T_STOP = _s.take()  # time of the stop (s)
S_FAULT = _s.take()  # 0 none, 1 force, 2 sensor, 3 cond_stop, 4 v_e_b, 5 u non-finite, 6 singular
S_FAULT_VAL = _s.take()  # the number the fault's message quotes (force N, condition number)
S_DIV_I = _s.take()  # which checked quantity diverged (index of simulate._CHECKED)
S_DIV_PEAK = _s.take()  # its largest magnitude
S_K = _s.take()  # next plant tick to run
S_INIT = _s.take()  # 1 once the initial state is set
S_SPHI = _s.take()  # sin and cos of the heading at the last measure (reused, same input)
S_CPHI = _s.take()
S_SM = _s.take()  # the sensor's last sample count m (-1: none) and its a^m, gain
S_SAM = _s.take()
S_SGAIN = _s.take()
S_WGOOD = _s.take(6)  # the arm controller's last finite sensor frame (zeros before one)
S_NBAD = _s.take()  # non-finite frames in a row
S_HELD = _s.take()  # 1 when this arm tick used the held frame
N_STATE = _s.n

# -- float parameters fp ------------------------------------------------------------------
_f = _Offsets()
P_DT = _f.take()
P_L1 = _f.take()
P_L2 = _f.take()
P_L3 = _f.take()
P_QMIN = _f.take(6)
P_QMAX = _f.take(6)
P_RVB = _f.take(9)  # mounting R_vb, row-major
P_XBV = _f.take(3)
P_K = _f.take()  # tip stiffness (N/m)
P_SPT = _f.take(3)  # surface point
P_SN = _f.take(3)  # plane normal or cylinder axis (unit)
P_SRAD = _f.take()  # cylinder radius
P_SFB = _f.take(3)  # cylinder fallback normal
P_BIAS = _f.take(6)
P_STD = _f.take(6)
P_STC = _f.take()  # sensor time constant (s)
P_SLIM = _f.take(6)  # saturation (inf = none)
P_SRATE = _f.take()
P_M = _f.take(3)
P_DLIN = _f.take(3)
P_DQUAD = _f.take(3)
P_NTAU = _f.take()
P_VMAX = _f.take()
P_OMAX = _f.take()
P_AMAX = _f.take()
P_ALMAX = _f.take()
P_TJ = _f.take()  # joint time constant (first-order joints)
P_X0 = _f.take(3)  # task start position
P_R0 = _f.take(9)  # task start orientation
P_DISP = _f.take(3)  # line displacement
P_CPT = _f.take(3)  # circle axis point
P_CAX = _f.take(3)  # circle axis
P_CANG = _f.take()  # circle angle (rad, signed)
P_TT0 = _f.take()
P_TT1 = _f.take()
P_TRAMP = _f.take()
P_FN = _f.take()  # pressing force (N)
P_FRAMP = _f.take()
P_AT = _f.take()  # arm period (s)
P_SEL = _f.take(3)
P_KPX = _f.take(3)
P_KIX = _f.take(3)
P_KDX = _f.take(3)
P_KPF = _f.take(3)
P_KIF = _f.take(3)
P_KDF = _f.take(3)
P_DLS_S = _f.take()
P_DLS_L = _f.take()
P_DLSW_S = _f.take()
P_DLSW_L = _f.take()
P_QDMAX = _f.take(6)
P_VT = _f.take()  # vehicle period (s)
P_KPV = _f.take(3)
P_KIV = _f.take(3)
P_KDV = _f.take(3)
P_WLO = _f.take()
P_WHI = _f.take()
P_ATHR = _f.take()  # alignment threshold (N)
P_AFILT = _f.take()  # exp(-T / T_filter)
P_WSTAR = _f.take()
P_RBES = _f.take(9)  # R_be(q*)
P_XEBS = _f.take(3)  # b_x_e(q*)
P_ETA0 = _f.take(3)
P_Q0 = _f.take(6)
P_FLIM = _f.take()  # arm.force_limit_n
P_CSLOW = _f.take()  # arm.cond_slow
P_CSTOP = _f.take()  # arm.cond_stop
P_NEXP = _f.take()  # exp(-dt / tau_s) of the Nomad's lag (its unsaturated step)
P_NEXPM1 = _f.take()  # expm1(-dt / tau_s)
P_SA = _f.take()  # exp(-1 / (rate T)) of the sensor's filter (T > 0)
P_CMIN = _f.take()  # the speed factor at cond_stop (control.arm.condition_scale)
P_MAXBAD = _f.take()  # arm.sensor_max_bad_frames
P_BOUNDS = _f.take(12)  # the stability bounds of the checked quantities
N_FLOAT = _f.n

# -- integer parameters ip ----------------------------------------------------------------
_i = _Offsets()
I_NARM = _i.take()
I_NVEH = _i.take()
I_NTICKS = _i.take()
I_SURF = _i.take()  # 0 none, 1 plane, 2 cylinder
I_TASK = _i.take()  # 0 hold, 1 line, 2 circle
I_PROF = _i.take()  # 0 cycloidal, 1 quintic, 2 trapezoid
I_FRAME = _i.take()  # 0 wrist, 1 world
I_VFF = _i.take()
I_HYST = _i.take()
I_ALIGN = _i.take()
I_JFO = _i.take()  # first-order joints
N_INT = _i.n

#: The signals the kernel writes, in its column order (each a name of uvms.sim.SIGNALS).
COLUMNS: tuple[str, ...] = (
    "t", "ee_x", "ee_y", "ee_z", "ee_ref_x", "ee_ref_y", "ee_ref_z",
    "force_x", "force_y", "force_z", "veh_x", "veh_y", "veh_yaw",
    "veh_ref_x", "veh_ref_y", "veh_ref_yaw", "q1", "q2", "q3", "q4", "q5", "q6",
    "veh_force_x", "veh_force_y", "torque_x", "torque_y", "torque_z", "force_ref_z",
    "ep_x", "ep_y", "ep_z", "ef_z", "ori_err", "ee_rigid_x", "ee_rigid_y", "ee_rigid_z",
    "penetration", "u1", "u2", "u3", "u4", "u5", "u6", "veh_u", "veh_v", "veh_r",
    "veh_tau_x", "veh_tau_y", "veh_tau_yaw", "veh_moment_z", "push_x", "push_y", "push_z",
    "manipulability", "heading_offset", "vehicle_moving", "dls_active", "joint_limited",
    "sensor_saturated", "arm_cond", "speed_scale", "wrench_held",
)  # fmt: skip
N_COLUMNS = len(COLUMNS)
