"""``MujocoEnv``: one scenario's scene in MuJoCo, driven by joint position targets at the policy rate.

Control: a position actuator per joint (``force = kp (target - q) - kd q̇``, built by
``robots.mujoco_model``) runs at the simulator rate; :meth:`MujocoEnv.step` holds one target
vector for ``SimConfig.decimation`` simulator steps (50 Hz with the defaults). Optional action
latency delays each new target by a whole number of simulator steps.

Typical use::

    env = MujocoEnv(load_scenario("scenarios/flat_walk.yaml"))
    s = env.reset(seed=0)                       # SimState (privileged, world frame)
    s = env.step(env.cfg.q0_vector)             # one policy step with targets in cfg.joints order
    env.push("torso", force=[80, 0, 0], duration=0.2)
    env.attach("box", "left"); env.detach("box")
    env.fallen, env.fall_reason
"""

from __future__ import annotations

from dataclasses import replace

import mujoco
import numpy as np
from numpy.typing import ArrayLike

from strider_plan.frames import mat_to_quat_wxyz, rot_z
from strider_plan.robots import (
    SIDES,
    RobotConfig,
    load_robot_config,
    mj_actuator_ids,
    mj_base_dof_adr,
    mj_base_qpos_adr,
    mj_dof_adr,
    mj_joint_qpos_adr,
)
from strider_plan.scenario import Scenario
from strider_plan.sim.config import DomainRandomization, SimConfig
from strider_plan.sim.scene import build_scene, carry_weld_name
from strider_plan.sim.state import EXT_FORCE_BODIES, SimState
from strider_plan.terrain.mujoco_scene import MAX_CONTACTS_PER_PAIR
from strider_plan.terrain.terrain import Terrain

__all__ = ["MujocoEnv", "SimError"]

#: Clearance (m) left between the lowest sole and the terrain at reset.
_RESET_CLEARANCE = 0.001
#: Finite-difference step (m) for the terrain slope under a foot at reset.
_SLOPE_PROBE = 0.05
#: Damped-least-squares iterations of the reset's per-leg IK (converges in 3-4 on a 10° slope).
_LEG_IK_ITERS = 6


class SimError(ValueError):
    """Bad use of the environment (unknown body, object, joint, size); the message says which."""


class MujocoEnv:
    def __init__(self, scenario: Scenario, cfg: RobotConfig | None = None, config: SimConfig = SimConfig()) -> None:
        self.scenario = scenario
        self.cfg = cfg if cfg is not None else load_robot_config(scenario.robot)
        self.config = config
        self.terrain = Terrain.from_scenario(scenario)
        self.hm = self.terrain.heightmap()
        self.spec, self.scene = build_scene(self.cfg, scenario, self.terrain, self.hm, config.timestep, config.grasp_solref)
        self.model = self.spec.compile()
        self.data = mujoco.MjData(self.model)
        self.dt = float(self.model.opt.timestep)
        self.decimation = int(config.decimation)
        self.policy_dt = self.dt * self.decimation
        m, cfg = self.model, self.cfg
        self.nj = cfg.nj
        self.qadr = mj_joint_qpos_adr(cfg, m)
        self.dadr = mj_dof_adr(cfg, m)
        self.act = mj_actuator_ids(cfg, m)
        self.base_q = mj_base_qpos_adr(cfg, m)
        self.base_d = mj_base_dof_adr(cfg, m)
        self.base_body = m.body(cfg.base.link).id
        self.torso_body = m.body(cfg.torso.link).id
        self.site = {n: m.site(n).id for n in ("left_foot", "right_foot", "left_hand", "right_hand", "trunk", "imu")}
        self.foot_body = np.array([m.site_bodyid[self.site[f"{s}_foot"]] for s in SIDES])
        self.hand_body = np.array([m.site_bodyid[self.site[f"{s}_hand"]] for s in SIDES])
        self._ext_body = {
            "left_hand": int(self.hand_body[0]),
            "right_hand": int(self.hand_body[1]),
            "torso": self.torso_body,
            "pelvis": self.base_body,
        }
        self._ext_site = {"left_hand": self.site["left_hand"], "right_hand": self.site["right_hand"], "torso": self.site["trunk"]}
        gyro = m.sensor("imu_gyro")
        self._gyro_adr = slice(int(gyro.adr[0]), int(gyro.adr[0]) + 3)
        robot_bodies = [b for b in range(m.nbody) if b != 0 and m.body_rootid[b] == self.base_body]
        self.robot_bodies = np.array(robot_bodies, dtype=int)
        # Nominal values the randomisation hooks scale from.
        self._nominal = dict(
            friction=m.geom_friction.copy(),
            mass=m.body_mass.copy(),
            inertia=m.body_inertia.copy(),
            gain=m.actuator_gainprm[:, 0].copy(),
            bias=m.actuator_biasprm[:, :3].copy(),
        )
        self.latency_steps = 0
        self.kinematic = False
        self.q_nominal = cfg.q0_vector.copy()
        self._pending: list[tuple[int, np.ndarray]] = []
        self._pushes: list[tuple[str, np.ndarray, np.ndarray, float]] = []
        self._xfrc_dirty = False
        self._fresh = False
        self._substep = 0
        self.fallen = False
        self.fall_reason = ""
        self.fall_time: float | None = None
        self.contact_cap_ticks = 0  #: policy steps that ended with a geom pair at MuJoCo's contact cap (contacts dropped)
        self.reset()

    # ------------------------------------------------------------------ gains and randomisation

    @property
    def kp(self) -> np.ndarray:
        """Current kp per joint (``cfg.joints`` order)."""
        return self.model.actuator_gainprm[self.act, 0].copy()

    @property
    def kd(self) -> np.ndarray:
        return -self.model.actuator_biasprm[self.act, 2].copy()

    def set_gains(self, kp: ArrayLike, kd: ArrayLike, joints: list[str] | None = None) -> None:
        """Set PD gains of ``joints`` (default all, ``cfg.joints`` order)."""
        idx = self.act if joints is None else self.act[self._joint_idx(joints)]
        kp = np.broadcast_to(np.asarray(kp, float), idx.shape)
        kd = np.broadcast_to(np.asarray(kd, float), idx.shape)
        self.model.actuator_gainprm[idx, 0] = kp
        self.model.actuator_biasprm[idx, 1] = -kp
        self.model.actuator_biasprm[idx, 2] = -kd

    def _joint_idx(self, joints: list[str]) -> np.ndarray:
        unknown = [j for j in joints if j not in self.cfg.joints]
        if unknown:
            raise SimError(f"unknown joints {unknown} (robot {self.cfg.name} has {self.cfg.joints})")
        return self.cfg.joint_index(joints)

    def restore_nominal(self) -> None:
        """Undo every randomisation (friction, masses, gains, latency)."""
        m, n = self.model, self._nominal
        m.geom_friction[:] = n["friction"]
        m.body_mass[:] = n["mass"]
        m.body_inertia[:] = n["inertia"]
        m.actuator_gainprm[:, 0] = n["gain"]
        m.actuator_biasprm[:, :3] = n["bias"]
        self.latency_steps = 0

    def randomize(self, dr: DomainRandomization, rng: np.random.Generator) -> dict[str, np.ndarray]:
        """Draw friction, link-mass, PD-gain scales and latency from ``dr`` (from nominal values).

        Returns what was drawn. Call before :meth:`reset` (masses change the standing posture's
        gravity compensation).
        """
        self.restore_nominal()
        m, n = self.model, self._nominal
        f = rng.uniform(*dr.friction)
        m.geom_friction[:, 0] = n["friction"][:, 0] * f
        ms = rng.uniform(*dr.link_mass, size=len(self.robot_bodies))
        m.body_mass[self.robot_bodies] = n["mass"][self.robot_bodies] * ms
        m.body_inertia[self.robot_bodies] = n["inertia"][self.robot_bodies] * ms[:, None]
        kps = rng.uniform(*dr.kp, size=self.nj)
        kds = rng.uniform(*dr.kd, size=self.nj)
        kp0, kd0 = n["gain"][self.act], -n["bias"][self.act, 2]
        self.set_gains(kp0 * kps, kd0 * kds)
        lo, hi = dr.latency_steps
        self.latency_steps = int(rng.integers(lo, hi + 1))
        mujoco.mj_setConst(m, self.data)
        return {"friction": np.array([f]), "link_mass": ms, "kp": kps, "kd": kds, "latency_steps": np.array([self.latency_steps])}

    # ------------------------------------------------------------------ reset

    def _terrain_normal(self, x: float, y: float) -> np.ndarray:
        """Unit normal of the terrain at (x, y) by central differences over ``_SLOPE_PROBE``."""
        h, e = self.terrain.height, _SLOPE_PROBE
        gx = (h(np.array(x + e), np.array(y)) - h(np.array(x - e), np.array(y))) / (2 * e)
        gy = (h(np.array(x), np.array(y + e)) - h(np.array(x), np.array(y - e))) / (2 * e)
        n = np.array([-float(gx), -float(gy), 1.0])
        return n / np.linalg.norm(n)

    def standing_qpos(self, x: float, y: float, yaw: float, q: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """qpos standing at pelvis (x, y, yaw) with a level pelvis, soles flat on the terrain.

        The pelvis is put where the mean sole height at ``q`` meets the mean terrain height under the feet; each
        leg's joints are then solved (damped least squares on the foot site, ``_LEG_IK_ITERS``
        iterations) so its sole lies on the terrain below it, turned to the local incline with the
        pelvis heading. On flat ground this is ``q`` unchanged. Returns (qpos, joints).
        """
        cfg, m = self.cfg, self.model
        q = (cfg.q0_vector if q is None else np.asarray(q, float)).copy()
        qpos = self.model.qpos0.copy()
        qpos[self.base_q : self.base_q + 3] = [x, y, cfg.pelvis_height]
        qpos[self.base_q + 3 : self.base_q + 7] = mat_to_quat_wxyz(rot_z(yaw))
        qpos[self.qadr] = q
        d = mujoco.MjData(m)
        d.qpos[:] = qpos
        mujoco.mj_kinematics(m, d)
        feet = [d.site_xpos[self.site[f"{sd}_foot"]].copy() for sd in SIDES]
        ground = [float(self.terrain.height(np.array(f[0]), np.array(f[1]))) for f in feet]
        d.qpos[self.base_q + 2] += float(np.mean(ground)) - float(np.mean([f[2] for f in feet]))
        heading = np.array([np.cos(yaw), np.sin(yaw), 0.0])
        jac_p, jac_r = np.zeros((3, m.nv)), np.zeros((3, m.nv))
        legs = cfg.joint_index(cfg.groups.legs)
        for k, side in enumerate(SIDES):
            sid = self.site[f"{side}_foot"]
            n = self._terrain_normal(*feet[k][:2])
            fx = heading - (heading @ n) * n
            fx /= np.linalg.norm(fx)
            R_t = np.column_stack([fx, np.cross(n, fx), n])
            p_t = np.array([feet[k][0], feet[k][1], ground[k]])
            mujoco.mj_kinematics(m, d)
            mujoco.mj_comPos(m, d)
            mujoco.mj_jacSite(m, d, jac_p, jac_r, sid)
            cols = [j for j in legs if np.any(jac_p[:, self.dadr[j]] != 0) or np.any(jac_r[:, self.dadr[j]] != 0)]
            for _ in range(_LEG_IK_ITERS):
                mujoco.mj_kinematics(m, d)
                mujoco.mj_comPos(m, d)
                mujoco.mj_jacSite(m, d, jac_p, jac_r, sid)
                R = d.site_xmat[sid].reshape(3, 3)
                err_r = np.zeros(3)
                mujoco.mju_subQuat(err_r, mat_to_quat_wxyz(R_t), mat_to_quat_wxyz(R))  # body frame
                err = np.r_[p_t - d.site_xpos[sid], R @ err_r]
                J = np.vstack([jac_p, jac_r])[:, self.dadr[cols]]
                dq = np.linalg.solve(J.T @ J + 1e-6 * np.eye(len(cols)), J.T @ err)
                d.qpos[self.qadr[cols]] += dq
        q = d.qpos[self.qadr].copy()
        qpos = d.qpos.copy()
        mujoco.mj_kinematics(m, d)
        lift = max(float(self.terrain.height(*[np.array(v) for v in d.site_xpos[self.site[f"{sd}_foot"]][:2]])) - d.site_xpos[self.site[f"{sd}_foot"]][2] for sd in SIDES)
        qpos[self.base_q + 2] += lift + _RESET_CLEARANCE
        return qpos, q

    def reset(self, seed: int | None = None, pose: tuple[float, float, float] | None = None, q: ArrayLike | None = None) -> SimState:
        """Stand at ``pose`` (pelvis x, y, yaw; default the scenario's start) with joints ``q``
        (default q0), plus ``SimConfig.reset_noise`` drawn from ``seed``. PD targets = the posture."""
        rng = np.random.default_rng(seed)
        nz = self.config.reset_noise
        x, y, yaw = pose if pose is not None else self.scenario.start
        x += rng.uniform(-nz.base_xy, nz.base_xy)
        y += rng.uniform(-nz.base_xy, nz.base_xy)
        yaw += rng.uniform(-nz.base_yaw, nz.base_yaw)
        m, d = self.model, self.data
        mujoco.mj_resetData(m, d)
        for n in self.scene.free_objects:
            self.detach(n)
        qpos, qn = self.standing_qpos(x, y, yaw, None if q is None else np.asarray(q, float))
        self.q_nominal = qn.copy()
        qpos[self.qadr] += rng.uniform(-nz.joint_pos, nz.joint_pos, size=self.nj)
        d.qpos[:] = qpos
        d.qvel[self.dadr] = rng.uniform(-nz.joint_vel, nz.joint_vel, size=self.nj)
        d.qvel[self.base_d : self.base_d + 3] = rng.uniform(-nz.base_lin_vel, nz.base_lin_vel, size=3)
        d.ctrl[self.act] = qn
        self._pending.clear()
        self._pushes.clear()
        self._xfrc_dirty = False
        self._substep = 0
        self.kinematic = False
        self.fallen, self.fall_reason, self.fall_time = False, "", None
        self.contact_cap_ticks = 0
        mujoco.mj_forward(m, d)
        self._fresh = True
        return self.state()

    # ------------------------------------------------------------------ stepping

    def step(self, q_target: ArrayLike) -> SimState:
        """One policy step: PD targets (``cfg.joints`` order) held for ``decimation`` sim steps."""
        q_target = np.asarray(q_target, dtype=float)
        if q_target.shape != (self.nj,):
            raise SimError(f"step: q_target must have shape ({self.nj},) in cfg.joints order, got {q_target.shape}")
        self.step_targets_only(q_target)
        return self.state()

    def step_targets_only(self, q_target: ArrayLike) -> None:
        """:meth:`step` without reading the state back (benchmarks, trainers that read lazily)."""
        q_target = np.asarray(q_target, dtype=float)
        if self.latency_steps == 0 and not self._pushes and not self._xfrc_dirty:
            # Fast path: one call for all substeps.
            self._pending.clear()
            self.data.ctrl[self.act] = q_target
            mujoco.mj_step(self.model, self.data, self.decimation)
            self._substep += self.decimation
            self._fresh = False
        else:
            self._pending.append((self._substep + self.latency_steps, q_target.copy()))
            for _ in range(self.decimation):
                self._substep_once()
        self._check_contact_cap()
        self._check_fall()

    def _substep_once(self) -> None:
        d = self.data
        while self._pending and self._pending[0][0] <= self._substep:
            d.ctrl[self.act] = self._pending.pop(0)[1]
        self._apply_pushes()
        mujoco.mj_step(self.model, d)
        self._substep += 1
        self._fresh = False

    def step_kinematic(self, base_pos: ArrayLike, base_R: ArrayLike, q: ArrayLike) -> SimState:
        """Kinematic mode: move the robot to a posture over one policy step (no robot dynamics).

        Each simulator step writes the robot's qpos (linear interpolation of position and joints,
        the orientation integrated at constant rate) and the matching velocity, then steps the
        world, so objects and contacts are still simulated. The posture is sunk by
        ``SimConfig.kinematic_sink`` (2 mm) so that a sole resting on the ground penetrates it and
        its contact force is measured (without it a written posture never loads the contacts);
        measured foot heights are that much low in this mode. Used by the ``replay`` policy.
        """
        m, d = self.model, self.data
        q = np.asarray(q, float)
        p1 = np.asarray(base_pos, float) - [0.0, 0.0, self.config.kinematic_sink]
        quat1 = mat_to_quat_wxyz(np.asarray(base_R, float))
        if not self.kinematic:  # first kinematic step: start from the current pose, sunk
            d.qpos[self.base_q + 2] -= self.config.kinematic_sink
            self.kinematic = True
        p0 = d.qpos[self.base_q : self.base_q + 3].copy()
        q0 = d.qpos[self.qadr].copy()
        quat0 = d.qpos[self.base_q + 3 : self.base_q + 7].copy()
        dq = (q - q0) / self.policy_dt
        dp = (p1 - p0) / self.policy_dt
        w = np.zeros(3)
        mujoco.mju_subQuat(w, quat1, quat0)  # body-frame rotation vector quat0 -> quat1
        w /= self.policy_dt
        for k in range(1, self.decimation + 1):
            a = k / self.decimation
            d.qpos[self.base_q : self.base_q + 3] = p0 + a * (p1 - p0)
            qq = quat0.copy()
            mujoco.mju_quatIntegrate(qq, w, a * self.policy_dt)
            d.qpos[self.base_q + 3 : self.base_q + 7] = qq
            d.qpos[self.qadr] = q0 + a * (q - q0)
            d.qvel[self.base_d : self.base_d + 3] = dp
            d.qvel[self.base_d + 3 : self.base_d + 6] = w
            d.qvel[self.dadr] = dq
            d.ctrl[self.act] = d.qpos[self.qadr]
            self._apply_pushes()
            mujoco.mj_step(m, d)
            self._substep += 1
        # Leave the robot exactly on the posture with its commanded velocity.
        d.qpos[self.base_q : self.base_q + 3] = p1
        d.qpos[self.base_q + 3 : self.base_q + 7] = quat1
        d.qpos[self.qadr] = q
        d.qvel[self.base_d : self.base_d + 3] = dp
        d.qvel[self.base_d + 3 : self.base_d + 6] = w
        d.qvel[self.dadr] = dq
        mujoco.mj_forward(m, d)
        self._fresh = True
        self._check_fall()
        return self.state()

    # ------------------------------------------------------------------ pushes and carrying

    def push(self, body: str, force: ArrayLike, duration: float, offset: ArrayLike = (0.0, 0.0, 0.0)) -> None:
        """External force pulse (world frame, N) on ``body`` in EXT_FORCE_BODIES for ``duration`` s,
        applied at ``offset`` (m) from the body's operational frame (hand/trunk site; the pelvis
        origin), expressed in that frame."""
        if body not in self._ext_body:
            raise SimError(f"push: unknown body {body!r}; expected one of {list(self._ext_body)}")
        self._pushes.append((body, np.asarray(force, float).copy(), np.asarray(offset, float).copy(), float(self.data.time + duration)))

    def _push_point(self, body: str, offset: np.ndarray) -> np.ndarray:
        d = self.data
        if body in self._ext_site:
            sid = self._ext_site[body]
            return d.site_xpos[sid] + d.site_xmat[sid].reshape(3, 3) @ offset
        b = self._ext_body[body]
        return d.xpos[b] + d.xmat[b].reshape(3, 3) @ offset

    def _apply_pushes(self) -> None:
        d = self.data
        if self._xfrc_dirty:
            d.xfrc_applied[:] = 0.0
            self._xfrc_dirty = False
        if not self._pushes:
            return
        self._pushes = [p for p in self._pushes if p[3] > d.time]
        for body, f, off, _ in self._pushes:
            b = self._ext_body[body]
            p = self._push_point(body, off)
            d.xfrc_applied[b, :3] += f
            d.xfrc_applied[b, 3:] += np.cross(p - d.xipos[b], f)
            self._xfrc_dirty = True

    def _eq(self, obj: str, side: str) -> int:
        if obj not in self.scene.free_objects:
            raise SimError(f"unknown or fixed object {obj!r}; free objects: {self.scene.free_objects}")
        if side not in SIDES:
            raise SimError(f"side must be one of {SIDES}, got {side!r}")
        return self.model.equality(carry_weld_name(obj, side)).id

    def attach(self, obj: str, side: str = "left") -> None:
        """Weld ``obj`` to a hand at their current relative pose (carrying)."""
        m, d = self.model, self.data
        e = self._eq(obj, side)
        b1, b2 = m.eq_obj1id[e], m.eq_obj2id[e]
        # relpose = pose of body2 (object) in body1's (hand) frame, MuJoCo's weld convention
        R1, R2 = d.xmat[b1].reshape(3, 3), d.xmat[b2].reshape(3, 3)
        m.eq_data[e, 0:3] = 0.0
        m.eq_data[e, 3:6] = R1.T @ (d.xpos[b2] - d.xpos[b1])
        m.eq_data[e, 6:10] = mat_to_quat_wxyz(R1.T @ R2)
        m.eq_data[e, 10] = 1.0
        d.eq_active[e] = 1

    def detach(self, obj: str, side: str | None = None) -> None:
        """Release ``obj`` from one hand (default both)."""
        for s in SIDES if side is None else (side,):
            self.data.eq_active[self._eq(obj, s)] = 0

    def hold_as(self, attach: dict[str, list[str]]) -> None:
        """Attach and detach so that each object is held by the hands ``attach`` names (the
        command's ``CommandFrame.attach``); objects it does not name keep their state."""
        for obj, hands in attach.items():
            held = self.attached(obj)
            for s in SIDES:
                if s in hands and s not in held:
                    self.attach(obj, s)
                elif s not in hands and s in held:
                    self.detach(obj, s)

    def attached(self, obj: str) -> list[str]:
        return [s for s in SIDES if self.data.eq_active[self._eq(obj, s)]]

    # ------------------------------------------------------------------ state

    def foot_forces(self) -> np.ndarray:
        """(2, 3) total external (contact) force on each foot, world frame: ``cfrc_ext`` of the
        foot bodies after ``mj_rnePostConstraint`` (equal to :meth:`foot_forces_from_contacts`)."""
        if not self._fresh:
            mujoco.mj_forward(self.model, self.data)
            self._fresh = True
        mujoco.mj_rnePostConstraint(self.model, self.data)
        return self.data.cfrc_ext[self.foot_body, 3:].copy()

    def foot_forces_from_contacts(self) -> np.ndarray:
        """(2, 3) the same, summed over MuJoCo's contact list with ``mj_contactForce`` (slower)."""
        m, d = self.model, self.data
        out = np.zeros((2, 3))
        f6 = np.zeros(6)
        for i in range(d.ncon):
            c = d.contact[i]
            if c.efc_address < 0:
                continue
            b1, b2 = m.geom_bodyid[c.geom[0]], m.geom_bodyid[c.geom[1]]
            for k, fb in enumerate(self.foot_body):
                if b1 == fb or b2 == fb:
                    mujoco.mj_contactForce(m, d, i, f6)
                    fw = c.frame.reshape(3, 3).T @ f6[:3]  # force of geom1 on geom2
                    out[k] += fw if b2 == fb else -fw
        return out

    def _fall_check(self) -> tuple[bool, str]:
        d, fc = self.data, self.config.fall
        p = d.xpos[self.base_body]
        ground = self._ground(p)
        if p[2] - ground < fc.min_pelvis_height:
            return True, f"pelvis {p[2] - ground:.2f} m above the terrain (< {fc.min_pelvis_height})"
        tilt = float(np.arccos(np.clip(d.xmat[self.torso_body][8], -1.0, 1.0)))
        if tilt > fc.max_torso_tilt:
            return True, f"torso tilt {np.degrees(tilt):.0f} deg (> {np.degrees(fc.max_torso_tilt):.0f})"
        return False, ""

    def _ground(self, p: np.ndarray) -> float:
        """Terrain height under a point (analytic terrain; 0 off the mapped area)."""
        return float(self.terrain.height(np.array(p[0]), np.array(p[1])))

    def _check_contact_cap(self) -> None:
        """Count a policy step whose last physics step had a geom pair at ``MAX_CONTACTS_PER_PAIR``:
        MuJoCo dropped that pair's further contacts (a sole over a too-fine height field)."""
        d = self.data
        if d.ncon < MAX_CONTACTS_PER_PAIR:
            return
        _, n = np.unique(d.contact.geom[: d.ncon], axis=0, return_counts=True)
        if n.max() >= MAX_CONTACTS_PER_PAIR:
            self.contact_cap_ticks += 1

    def _check_fall(self) -> None:
        if not self.fallen:
            f, why = self._fall_check()
            if f:
                self.fallen, self.fall_reason, self.fall_time = True, why, float(self.data.time)

    def state(self) -> SimState:
        """The full privileged state now (see :class:`SimState`).

        ``mj_step`` leaves positions, sensors and contacts computed at the state *before* its
        integration; the first read after stepping runs ``mj_forward`` so everything here
        (kinematics, gyro, contact forces) describes the current qpos/qvel.
        """
        m, d = self.model, self.data
        if not self._fresh:
            mujoco.mj_forward(m, d)
            self._fresh = True
        s = self.site
        bb = self.base_body
        foot_sites = [s["left_foot"], s["right_foot"]]
        hand_sites = [s["left_hand"], s["right_hand"]]
        ff = self.foot_forces()
        ext_p = np.zeros((len(EXT_FORCE_BODIES), 3))
        ext_f = np.zeros((len(EXT_FORCE_BODIES), 3))
        for body, f, off, t_end in self._pushes:
            if t_end > d.time:
                k = EXT_FORCE_BODIES.index(body)
                ext_p[k] = self._push_point(body, off)
                ext_f[k] += f
        p = d.xpos[bb]
        return SimState(
            t=float(d.time),
            base_pos=p.copy(),
            base_R=d.xmat[bb].reshape(3, 3).copy(),
            base_lin_vel=d.qvel[self.base_d : self.base_d + 3].copy(),  # free joint: origin, world frame
            base_ang_vel=d.qvel[self.base_d + 3 : self.base_d + 6].copy(),
            imu_R=d.site_xmat[s["imu"]].reshape(3, 3).copy(),
            imu_gyro=d.sensordata[self._gyro_adr].copy(),
            q=d.qpos[self.qadr].copy(),
            qd=d.qvel[self.dadr].copy(),
            q_nominal=self.q_nominal.copy(),
            ctrl=d.ctrl[self.act].copy(),
            foot_pos=d.site_xpos[foot_sites].copy(),
            foot_R=d.site_xmat[foot_sites].reshape(2, 3, 3).copy(),
            foot_force=ff,
            contact=ff[:, 2] > self.config.contact.touch_force,
            hand_pos=d.site_xpos[hand_sites].copy(),
            hand_R=d.site_xmat[hand_sites].reshape(2, 3, 3).copy(),
            torso_pos=d.site_xpos[s["trunk"]].copy(),
            torso_R=d.site_xmat[s["trunk"]].reshape(3, 3).copy(),
            com=d.subtree_com[bb].copy(),
            ext_point=ext_p,
            ext_force=ext_f,
            terrain_under_base=self._ground(p),
            fallen=self.fallen,
            fall_reason=self.fall_reason,
        )

    @property
    def time(self) -> float:
        return float(self.data.time)

    def with_config(self, **changes) -> SimConfig:
        return replace(self.config, **changes)
