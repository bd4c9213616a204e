"""The plant on MuJoCo: :class:`MujocoPlant` steps the model of :mod:`uvms.mujoco.model` by the
plant period dt and measures it into the loop's plant record, as the internal plant does.

One step (:meth:`MujocoPlant.step`), the joint rates u (n,) rad/s and the vehicle control
tau (3,) (v: N, N, N m) held over it:

1. the servos' commands are u (MuJoCo's ``ctrl``);
2. the hydrodynamics of the reduced model (3.8), (3.12)-(3.14) that MuJoCo does not have, as
   generalised forces on the planar joints (:func:`vehicle_forces`): the control tau, the
   damping and the added mass's Coriolis ``-(C_A(nu) + D(nu)) nu`` from
   the vehicle model's C(nu) nu and D(nu) nu (:mod:`uvms.kernels.rov6`) on the added-mass
   part of the model (:func:`uvms.vehicles.model.vehicle_model` of the reduced model with ``m``
   the added mass), and the added mass's
   inertia ``-M_A nu_dot`` with nu_dot the body acceleration of the last step (a lag of one
   step: stable while M_A is smaller than the rigid inertia, here at most 0.43 of it);
   carried to w by R_wv (D.1, :func:`uvms.kernels.rotation.R_wv`);
3. the weight's compensation (the buoyancy, :mod:`uvms.mujoco.model`), the pushes
   (:func:`uvms.kernels.contact.push_force`) and the ``[tool]``'s weight and buoyancy through
   ``xfrc_applied``; a push acts at the rigid tool point e, as in the internal plant (where
   it loads the sensor, not the tip's spring); the tool's load
   (:func:`uvms.kernels.tool.tool_wrench`, a vertical force in w) at the tool's centre of
   mass, on the F/T site's body, so that the sensor feels it as the internal plant's does;
4. ``mj_step``;
5. the measurement (:func:`measure`): q, q_dot, eta, eta_dot (the planar joints), nu, the
   rigid tool point and the deformed tip (MuJoCo's sites), the tip's compression delta, the
   wrench the environment applies to the tool, in p about the wrist centre (the F/T site's
   sensors, negated), the project's sensor model on it (6.2,
   :func:`uvms.kernels.sensor.sensor_step`) and tau_E (4.51, :func:`uvms.kernels.reaction.tau_e`,
   logged only: on MuJoCo the contact's reaction reaches the vehicle through the arm).
   The kinematics record the controllers read is computed from the measured q and eta by
   the project's kinematics (:func:`uvms.kernels.kinematics.arm_pose`).

The contact's reaction, the arm's inertia and its reaction on the vehicle are MuJoCo's: the
internal plant has none of them (its joints follow u exactly, its vehicle feels the contact
only through tau_E).
"""

from __future__ import annotations

import numpy as np

from uvms.frames import Mounting
from uvms.kernels import records
from uvms.kernels.contact import contact, push_force
from uvms.kernels.jit import entry
from uvms.kernels.kinematics import arm_pose, mat9, put3, vec3
from uvms.kernels.linalg import mtv, mv
from uvms.kernels.plant import sense, set_planar_pose
from uvms.kernels.rotation import R_wv
from uvms.kernels.rov6 import coriolis_times, damping_times
from uvms.kernels.tool import tool_wrench
from uvms.mujoco.model import CONTACT_SOLREF, GRAVITY, SERVO_DAMPING_RATIO, build_model
from uvms.scenarios.schema import RovSpec, Scenario
from uvms.vehicles.model import vehicle_model

SETTLE_S = 0.3  # the tip's settling at the start (s)

__all__ = ["MujocoPlant", "measure", "vehicle_forces", "push_at", "MEAS_SIZE"]


def MEAS_SIZE(n: int) -> int:  # noqa: N802
    """Length of the measurement array of an n-joint arm (see :func:`measure`)."""
    return 2 * n + 3 * 5 + 1 + 6 + 1


@entry
def vehicle_forces(rov_a, eta, eta_dot, nu_prev, tau, dt, qfrc, nu_out):
    """The generalised forces (3,) on slide x, slide y (N, w) and the yaw hinge (N m) of the
    control tau (3, v: X, Y, N) and the vehicle model's hydrodynamics on its added-mass part
    rov_a[0] (the record of (3.1) restricted to the plane, M = M_A:
    :func:`uvms.vehicles.model.vehicle_model`): ``tau - C_A(nu) nu - D(nu) nu - M_A nu_dot``,
    the products of :mod:`uvms.kernels.rov6`; nu_prev (3,) the body velocity (u, v, r) of the
    step before (v). nu_out (3,) gets nu = R_wv^T eta_dot (v)."""
    rov = rov_a[0]
    R = R_wv(eta[2])  # (D.1)
    nu = mtv(R, (eta_dot[0], eta_dot[1], eta_dot[2]))
    nu6 = (nu[0], nu[1], 0.0, 0.0, 0.0, nu[2])
    c = coriolis_times(rov, nu6)  # C_A(nu) nu (3.4a)
    dmp = damping_times(rov, nu6)  # D(nu) nu (3.5)
    f = [0.0, 0.0, 0.0]
    for i in range(3):
        k = 5 if i == 2 else i  # (u, v, r) in the 6-vector
        m_a = rov.M[k, k]
        nd = (nu[i] - nu_prev[i]) / dt if dt > 0.0 else 0.0
        f[i] = tau[i] - c[k] - dmp[k] - m_a * nd  # tau - (C_A + D) nu - M_A nu_dot
    f_w = mv(R, (f[0], f[1], 0.0))
    qfrc[0], qfrc[1], qfrc[2] = f_w[0], f_w[1], f[2]
    nu_out[0], nu_out[1], nu_out[2] = nu


@entry
def push_at(pushes, t, out):
    """The pushes' force at t (w, N) into out (3,) (:func:`uvms.kernels.contact.push_force`)."""
    out[0], out[1], out[2] = push_force(pushes, t)


@entry
def pack(qpos, qvel, site_xpos, site_xmat, sensordata, idx, lo, hi, limited, K, touching, z):
    """The measurement z (layout: :func:`measure`) from MuJoCo's arrays; idx: the addresses
    (n, arm qpos, arm dof, vehicle qpos, vehicle dof, tip qpos, the sites rigid, tip, the
    force and torque sensors), lo, hi, limited (n,) the joints' limits."""
    n = idx[0]
    qa, da, qv, dv, qt, sr, stp, sf, st = (idx[1], idx[2], idx[3], idx[4], idx[5], idx[6],
                                            idx[7], idx[8], idx[9])  # fmt: skip
    lim = False
    for j in range(n):
        q = qpos[qa + j]
        z[j] = q
        z[n + j] = qvel[da + j]
        lim |= limited[j] != 0 and (q <= lo[j] + 1e-9 or q >= hi[j] - 1e-9)
    o = 2 * n
    q_tip = qpos[qt]
    for i in range(3):
        z[o + i] = qpos[qv + i]
        z[o + 3 + i] = qvel[dv + i]
        z[o + 6 + i] = site_xpos[sr, i]
        z[o + 9 + i] = site_xpos[stp, i]
        z[o + 12 + i] = K * q_tip * site_xmat[sr, 3 * i + 2]  # the spring on the tool (w)
        z[o + 16 + i] = -sensordata[sf + i]  # the environment's wrench on the tool (p)
        z[o + 19 + i] = -sensordata[st + i]
    # the tip's compression (m) while it touches the surface (else 0, as the internal
    # plant's penetration; the spring's small stretch under the tip's inertia is not one)
    z[o + 15] = max(0.0, -q_tip) if touching else 0.0
    z[o + 22] = 1.0 if lim else 0.0


@entry
def start_depth(p_a, x_rigid):
    """The penetration (m) of the rigid tool point x_rigid (3,) (w) into the surface, by the
    internal plant's contact (D.3, :func:`uvms.kernels.contact.contact`)."""
    d = p_a[0].d
    delta, _, _ = contact(
        p_a[0].surface.kind, vec3(d.surface_point), vec3(d.surface_normal), d.surface_radius,
        vec3(d.surface_fallback), d.tip_stiffness, vec3(x_rigid),
    )  # fmt: skip
    return delta


@entry
def measure(st_a, p_a, pushes, noise, m, t, first):
    """The loop's plant record st_a[0].plant (and its kinematics st_a[0].kin) from MuJoCo's
    measurement ``m`` at time t: q (n), q_dot (n), eta (3), eta_dot (3), x_rigid_w
    (3), x_tip_w (3), f_w (3, the contact force on the tool, w), delta, the environment's
    wrench on the tool (6, p, about the wrist centre), joint_limited (0/1). ``first``: settle
    the sensor at rest under the wrench (t = 0)."""
    st, p = st_a[0], p_a[0]
    ps, kin = st.plant, st.kin
    n = ps.q.shape[0]
    for j in range(n):
        ps.q[j] = m[j]
        ps.q_dot[j] = m[n + j]
    o = 2 * n
    for j in range(3):
        ps.eta[j] = m[o + j]
        ps.eta_dot[j] = m[o + 3 + j]
        ps.x_rigid_w[j] = m[o + 6 + j]
        ps.x_tip_w[j] = m[o + 9 + j]
        ps.f_w[j] = m[o + 12 + j]
    nu = mtv(R_wv(ps.eta[2]), vec3(ps.eta_dot))  # nu = R_wv^T eta_dot (D.1): (u, v, r)
    ps.nu[0], ps.nu[1], ps.nu[2], ps.nu[3], ps.nu[4], ps.nu[5] = nu[0], nu[1], 0.0, 0.0, 0.0, nu[2]
    set_planar_pose(ps)
    ps.delta = m[o + 15]
    w = (m[o + 16], m[o + 17], m[o + 18], m[o + 19], m[o + 20], m[o + 21])
    ps.joint_limited = m[o + 22]
    arm_pose(kin, p, ps.q, vec3(ps.x_w), mat9(ps.R_wv))  # the controllers' kinematics there
    put3(ps.push_w, push_force(pushes, t))
    sense(ps, kin, p, w, noise, t, first)  # the sensor and tau_E, as the internal plant's


class MujocoPlant:
    """The MuJoCo model of scenario ``s`` (see the module docstring), stepped by ``d.dt``.

    d: the run's derived numbers (``build_params(...).p.d``). tool_mass_scale: the mass
    of the tool after the F/T site scaled by it (1: the URDF's; not the tip's, whose mass
    sets the contact's stiffness); substeps: MuJoCo
    steps per plant step, the contact's time constant divided by it (1: MuJoCo steps at the
    plant's dt); tip_damping_scale: the tip's damping scaled by it. Attributes:
    ``xml`` (the MJCF), ``info`` (:class:`uvms.mujoco.model.ModelInfo`), ``model``, ``data``
    (MuJoCo's).
    """

    def __init__(
        self, s: Scenario, d, mounting: Mounting, tool_mass_scale: float = 1.0,  # noqa: ANN001
        substeps: int = 1, tip_damping_scale: float = 1.0,
    ) -> None:
        import mujoco

        self._mj = mujoco
        self.xml, self.info = build_model(s, d, mounting)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.substeps = int(substeps)
        if self.substeps != 1:  # a what-if of the cross-check: a stiffer contact
            m.opt.timestep = float(d.dt) / self.substeps
            m.geom_solref[:, 0] = CONTACT_SOLREF[0] / self.substeps
        if tip_damping_scale != 1.0:  # a what-if of the cross-check: the tip's damper
            tip = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, "tip")
            m.dof_damping[m.jnt_dofadr[tip]] *= tip_damping_scale
        if tool_mass_scale != 1.0:  # a what-if of the cross-check: the load after the sensor
            b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, self.info.chain.tip)
            m.body_mass[b] *= tool_mass_scale  # the tool (the tip's mass sets its contact)
            m.body_inertia[b] *= tool_mass_scale
        jid = {name: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, name)
               for name in ("veh_x", "veh_y", "veh_yaw", "tip") + self.info.arm_joints}  # fmt: skip
        self.n = len(self.info.arm_joints)
        self._qv = np.array([m.jnt_qposadr[jid[k]] for k in ("veh_x", "veh_y", "veh_yaw")])
        self._dv = np.array([m.jnt_dofadr[jid[k]] for k in ("veh_x", "veh_y", "veh_yaw")])
        self._qa = np.array([m.jnt_qposadr[jid[k]] for k in self.info.arm_joints])
        self._da = np.array([m.jnt_dofadr[jid[k]] for k in self.info.arm_joints])
        self._qt = int(m.jnt_qposadr[jid["tip"]])
        self._lo = m.jnt_range[[jid[k] for k in self.info.arm_joints], 0].copy()
        self._hi = m.jnt_range[[jid[k] for k in self.info.arm_joints], 1].copy()
        self._limited = m.jnt_limited[[jid[k] for k in self.info.arm_joints]]
        site = {k: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, k)
                for k in ("ft", "rigid", "tip")}  # fmt: skip
        self._site = site
        self._tool_body = int(m.site_bodyid[site["rigid"]])
        self._tip_geom = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_GEOM, "tip")
        self._veh_body = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "vehicle")
        sens = {k: mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SENSOR, k)
                for k in ("ft_force", "ft_torque")}  # fmt: skip
        self._sf = int(m.sensor_adr[sens["ft_force"]])
        self._st = int(m.sensor_adr[sens["ft_torque"]])
        self.K = float(d.tip_stiffness)
        self.joint_time_constant = float(s.arm.joint_time_constant_s)
        self._act = np.array([m.actuator_actadr[i] for i in range(self.n)])
        self.dt = float(d.dt)
        self.rov = records.one(vehicle_model(RovSpec(
            m=tuple(self.info.added), d_lin=s.rov.d_lin, d_quad=s.rov.d_quad)).record)  # fmt: skip
        self._buoyancy = self._buoyancy_wrenches()
        self._ft_body = int(m.site_bodyid[site["ft"]])
        self._tool_com_p = np.array(s.tool.com_m, dtype=float)  # the tool's c (p, m)
        self._tool_f_w = self._tool_force_w(s)  # its weight less buoyancy (w, N), or None
        self._nu = np.zeros(3)
        self._nu_prev = np.zeros(3)
        self._qfrc = np.zeros(3)
        self._push = np.zeros(3)
        self.meas = np.zeros(MEAS_SIZE(self.n))
        for adr in (self._qa, self._da, self._qv, self._dv):  # each a run of addresses
            if not np.array_equal(adr, adr[0] + np.arange(adr.size)):
                raise ValueError("arm.urdf: the joints' MuJoCo addresses are not consecutive")
        self._idx = np.array([self.n, self._qa[0], self._da[0], self._qv[0], self._dv[0],
                              self._qt, site["rigid"], site["tip"], self._sf, self._st])
        self._limited = self._limited.astype(np.int64)

    def _buoyancy_wrenches(self) -> np.ndarray:
        """xfrc_applied of the buoyancy: each body's weight upwards, at its centre of mass,
        the vehicle's at its centre of buoyancy (site ``cb``): a force and the moment of its
        offset from the centre of mass (computed at the current pose; the planar joints keep
        the offset vertical, so it stays constant)."""
        mj, m, dd = self._mj, self.model, self.data
        mj.mj_forward(m, dd)
        x = np.zeros((m.nbody, 6))
        x[:, 2] = m.body_mass * GRAVITY
        cb = dd.site_xpos[mj.mj_name2id(m, mj.mjtObj.mjOBJ_SITE, "cb")]
        x[self._veh_body, 3:] = np.cross(cb - dd.xipos[self._veh_body], x[self._veh_body, :3])
        return x

    def _tool_force_w(self, s: Scenario) -> np.ndarray | None:
        """The ``[tool]``'s static force (3,) in w (N), from
        :func:`uvms.kernels.tool.tool_wrench` at the F/T site's orientation now (a vertical
        force: the same at any pose); None without a tool load."""
        if s.tool.mass_kg == 0.0 and s.tool.volume_m3 == 0.0:
            return None
        R_wp = self.data.site_xmat[self._site["ft"]].reshape(3, 3)  # after mj_forward
        w_p = tool_wrench(records.record(s.tool), tuple(R_wp.ravel()))
        return R_wp @ np.array(w_p[:3])

    def _add_tool_load(self, x: np.ndarray) -> None:
        """Add the tool's force, at its centre of mass, to xfrc_applied x (nbody, 6) (w: a
        force and its moment about the body's centre of mass), at the current pose."""
        f = self._tool_f_w
        if f is None:
            return
        dd, b, ft = self.data, self._ft_body, self._site["ft"]
        c_w = dd.site_xpos[ft] + dd.site_xmat[ft].reshape(3, 3) @ self._tool_com_p
        x[b, :3] += f
        x[b, 3:] += np.cross(c_w - dd.xipos[b], f)

    def reset(self, q0: np.ndarray, eta0: np.ndarray, p_a: np.ndarray) -> None:
        """At rest at q0 (n,) rad, eta0 (3,) (m, m, rad), the servos holding q0, the tip
        compressed by the penetration of the rigid tool point into the surface
        (:func:`start_depth`, the internal plant's contact at the start: a run may start
        pressed) and settled; the servos' gains set from the joint-space inertia M at q0:
        ``kp = M_jj w^2``, ``kv = 2 zeta M_jj w``, w = 1 / arm.joint_time_constant_s."""
        mj, m, dd = self._mj, self.model, self.data
        mj.mj_resetData(m, dd)
        dd.qpos[self._qa] = q0
        dd.qpos[self._qv] = eta0
        dd.act[self._act] = q0
        dd.xfrc_applied[:] = self._buoyancy
        mj.mj_forward(m, dd)
        M = np.zeros((m.nv, m.nv))
        mj.mj_fullM(m, dd, M)
        w = 1.0 / self.joint_time_constant
        Mjj = np.diag(M)[self._da]
        kp, kv = Mjj * w * w, 2.0 * SERVO_DAMPING_RATIO * Mjj * w
        m.actuator_gainprm[: self.n, 0] = kp
        m.actuator_biasprm[: self.n, 1] = -kp
        m.actuator_biasprm[: self.n, 2] = -kv
        dd.qpos[self._qt] = -start_depth(p_a, dd.site_xpos[self._site["rigid"]].copy())
        mj.mj_forward(m, dd)
        self._add_tool_load(dd.xfrc_applied)  # at q0, held while the tip settles
        self._settle_tip()
        self._nu[:] = 0.0
        self._nu_prev[:] = 0.0
        self._read()

    def _settle_tip(self) -> None:
        """Let the tip and the arm come to rest under the start's contact (SETTLE_S of steps
        with the vehicle held at its pose and the servos holding q0): the contact's small
        penetration and the servos' give under the load are then the equilibrium's, not an
        impact's, and the run starts at rest."""
        mj, m, dd = self._mj, self.model, self.data
        held = np.zeros(m.nq, dtype=bool)
        held[self._qv] = True
        qpos, act = dd.qpos.copy(), dd.act.copy()
        for _ in range(round(SETTLE_S / self.dt)):
            mj.mj_step(m, dd, self.substeps)
            dd.qpos[held] = qpos[held]
            dd.act[:] = act
            dd.qvel[:] = np.where(held[: m.nv], 0.0, dd.qvel)  # nq == nv: hinges and slides
        dd.qvel[:] = 0.0
        dd.time = 0.0
        mj.mj_forward(m, dd)

    def step(self, u: np.ndarray, tau: np.ndarray, pushes: np.ndarray, t_next: float) -> None:
        """One step of dt under the held u (n,) rad/s and the vehicle's control tau, (6,)
        [X, Y, Z; K, M, N] or the planar (3,) (X, Y, N) (v; the planar model takes X, Y and
        N), the pushes at t_next on the tip; the measurement is then in ``self.meas``."""
        mj, m, dd = self._mj, self.model, self.data
        dd.ctrl[: self.n] = u
        tau = np.asarray(tau, dtype=float)
        tau_p = tau if tau.shape == (3,) else tau[[0, 1, 5]]  # the planar vehicle's X, Y, N
        vehicle_forces(self.rov, dd.qpos[self._qv], dd.qvel[self._dv], self._nu_prev, tau_p,
                       self.dt, self._qfrc, self._nu)  # fmt: skip
        self._nu_prev[:] = self._nu
        dd.qfrc_applied[self._dv] = self._qfrc
        push_at(pushes, t_next, self._push)
        x = dd.xfrc_applied
        x[:] = self._buoyancy
        self._add_tool_load(x)
        f = self._push
        if f[0] != 0.0 or f[1] != 0.0 or f[2] != 0.0:  # at the rigid tool point e
            b = self._tool_body
            x[b, :3] += f
            r = dd.site_xpos[self._site["rigid"]] - dd.xipos[b]
            x[b, 3] += r[1] * f[2] - r[2] * f[1]
            x[b, 4] += r[2] * f[0] - r[0] * f[2]
            x[b, 5] += r[0] * f[1] - r[1] * f[0]
        mj.mj_step(m, dd, self.substeps)
        self._read()

    def _touching(self) -> bool:
        """Whether the tip's geom is in contact with the surface."""
        dd = self.data
        for i in range(dd.ncon):
            c = dd.contact[i]
            if c.geom1 == self._tip_geom or c.geom2 == self._tip_geom:
                return True
        return False

    def _read(self) -> None:
        """The measurement array (layout: :func:`measure`) from MuJoCo's state."""
        dd = self.data
        pack(dd.qpos, dd.qvel, dd.site_xpos, dd.site_xmat, dd.sensordata, self._idx,
             self._lo, self._hi, self._limited, self.K, self._touching(), self.meas)  # fmt: skip
