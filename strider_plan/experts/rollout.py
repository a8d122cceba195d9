"""A bare 50 Hz MuJoCo loop for the experts: robot + terrain, PD targets, pushes, touchdown log.

Used by the tests and benchmarks of this package; ``strider_plan.sim.MujocoEnv`` is the full
environment. ``Rollout.tick(inp)`` runs one policy period and returns the expert's targets.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import mujoco
import numpy as np

from strider_plan.frames import yaw_of_mat
from strider_plan.robots.config import SIDES, RobotConfig
from strider_plan.robots.mujoco_model import build_mjspec, mj_actuator_ids, mj_base_qpos_adr, mj_qpos_from_q0

from .command import ExpertInput
from .config import ExpertParams
from .locomotion import LocomotionExpert

__all__ = ["Touchdown", "Rollout", "build_world"]


def build_world(cfg: RobotConfig, terrain=None, timestep: float | None = None) -> mujoco.MjModel:
    """Robot on a floor (``terrain is None``) or on a :class:`~strider_plan.terrain.Terrain`."""
    spec = build_mjspec(cfg, add_floor=terrain is None)
    if terrain is not None:
        from strider_plan.terrain.mujoco_scene import add_terrain, sole_terrain_style

        add_terrain(spec, terrain, style=sole_terrain_style(cfg.feet.sole))
    if timestep is not None:
        spec.option.timestep = timestep
    return spec.compile()


@dataclass
class Touchdown:
    """A recorded touchdown: side, time, measured and targeted foot (world x, y, z, yaw)."""

    side: str
    t: float
    measured: np.ndarray
    target: np.ndarray

    @property
    def e2d(self) -> float:
        return float(np.hypot(*(self.measured[:2] - self.target[:2])))

    @property
    def e3d(self) -> float:
        return float(np.linalg.norm(self.measured[:3] - self.target[:3]))


@dataclass
class Rollout:
    cfg: RobotConfig
    model: mujoco.MjModel
    params: ExpertParams = field(default_factory=ExpertParams)
    pose: tuple[float, float, float] = (0.0, 0.0, 0.0)
    fall_height: float = 0.35  #: pelvis below this above the lower foot = fall (m)
    ground_z: float = 0.0  #: height of the ground under the start pose (soles placed there)
    hand_load: float = 0.0  #: a weight (kg) hung at the hands, split over both (world force −m g at the hand bodies; no inertia)
    target_noise: float = 0.0  #: σ (rad) of independent Gaussian noise added to every lower-body (legs, waist) joint target each tick
    noise_seed: int = 0  #: seed of that noise
    noise_window: tuple[float, float] | None = None  #: apply the noise only for sim times in [t0, t1) (None: always)

    def __post_init__(self) -> None:
        self.data = mujoco.MjData(self.model)
        self.data.qpos[:] = mj_qpos_from_q0(self.cfg, self.model, self.pose[:2], self.pose[2])
        self.data.qpos[mj_base_qpos_adr(self.cfg, self.model) + 2] += self.ground_z
        mujoco.mj_forward(self.model, self.data)
        self.expert = LocomotionExpert(self.cfg, self.model, self.params)
        self.act_ids = mj_actuator_ids(self.cfg, self.model)
        self.data.ctrl[self.act_ids] = self.cfg.q0_vector
        self.substeps = max(1, int(round(self.params.policy_dt / self.model.opt.timestep)))
        self.touchdowns: list[Touchdown] = []
        self.expert_time: list[float] = []  #: wall seconds per expert tick
        self.expert_cpu_time: list[float] = []  #: CPU seconds per expert tick (process time)
        self.fallen = False
        self._push: tuple[np.ndarray, float] | None = None
        self._pelvis = self.model.body(self.cfg.base.link).id
        self._rng = np.random.default_rng(self.noise_seed)
        j = self.cfg.joints
        self._lower_idx = np.array([j.index(n) for n in (*self.cfg.groups.legs, *self.cfg.groups.waist)])
        self._hand_sites = [(self.model.site(f"{s}_hand").id, int(self.model.site(f"{s}_hand").bodyid[0])) for s in SIDES]

    def push(self, force: np.ndarray, duration: float) -> None:
        """Apply a world-frame force (N) on the pelvis for ``duration`` seconds from now."""
        self._push = (np.asarray(force, float), self.data.time + duration)

    def tick(self, inp: ExpertInput) -> np.ndarray:
        swing_before = self.expert.swing
        t0, c0 = time.perf_counter(), time.process_time()
        q_t = self.expert.act(inp, self.data)
        self.expert_time.append(time.perf_counter() - t0)
        self.expert_cpu_time.append(time.process_time() - c0)
        if swing_before is not None and self.expert.swing is None:
            side = swing_before.plan.side
            f = self.expert.feet[side]
            pl = swing_before.plan
            self.touchdowns.append(Touchdown(side, self.data.time, np.array([*f.pos, f.yaw]), np.array([*pl.target, pl.target_yaw])))
        w = self.noise_window
        if self.target_noise > 0.0 and (w is None or w[0] <= self.data.time < w[1]):
            q_t = q_t.copy()
            q_t[self._lower_idx] += self._rng.normal(0.0, self.target_noise, len(self._lower_idx))
        self.data.ctrl[self.act_ids] = q_t
        for _ in range(self.substeps):
            if self._push is not None:
                f, t_end = self._push
                self.data.xfrc_applied[self._pelvis, :3] = f if self.data.time < t_end else 0.0
                if self.data.time >= t_end:
                    self._push = None
            if self.hand_load > 0.0:  # the weight at each hand site: a force and its moment at the body's CoM
                for sid, bid in self._hand_sites:
                    f = 0.5 * self.hand_load * self.model.opt.gravity
                    self.data.xfrc_applied[bid, :3] = f
                    self.data.xfrc_applied[bid, 3:] = np.cross(self.data.site_xpos[sid] - self.data.xipos[bid], f)
            mujoco.mj_step(self.model, self.data)
        zfeet = min(self.expert.feet[s].pos[2] for s in SIDES) if self.expert.feet else 0.0
        R = self.data.xmat[self._pelvis].reshape(3, 3)
        if self.data.xpos[self._pelvis][2] - zfeet < self.fall_height or R[2, 2] < np.cos(1.0):
            self.fallen = True
        return q_t

    @property
    def pelvis(self) -> np.ndarray:
        return self.data.xpos[self._pelvis].copy()

    @property
    def pelvis_yaw(self) -> float:
        return float(yaw_of_mat(self.data.xmat[self._pelvis].reshape(3, 3)))
