"""Robustness benchmarks of the lower expert on the bare 50 Hz loop (``bench experts --target-noise``,
``--recovery``, ``--stairs-down``).

* Target noise: independent Gaussian noise of σ rad on every lower-body joint target (legs, waist)
  each tick, the expert in control (``Rollout.target_noise``): walking at 0.4 m/s for 8 s and 10 flat
  discrete steps of 0.30 m; falls per run.
* Recovery: the states a student visits. During walking (0.4 m/s) or flat discrete steps, 0.3 s of
  such noise (σ 0.05 or 0.1 rad) starts at a random time 1.0–3.0 s into the gait; the expert then
  goes on alone for 3 s more. Recovered = no fall.
* Stairs down: the stairs case of :func:`~.bench.run_stairs` descended step-to from its landing.
* Pushes: 0.1 s pushes on the pelvis from 8 directions (every 45°), walking at 0.4 m/s (at 2.0 and
  2.2 s into the walk: two phases of the gait) and standing; survived = no fall 3 s after the push.
"""

from __future__ import annotations

import numpy as np

from strider_plan.robots import load_robot_config
from strider_plan.robots.config import RobotConfig

from .bench_runner import STAIRS_FEATURES, BenchRunner
from .config import ExpertParams
from .rollout import build_world

__all__ = ["target_noise_runs", "recovery_runs", "push_runs", "run_stairs_down", "STAIRS_DOWN_STEPS"]

#: step-to footholds down the stairs case facing −x (side, world x, y, z): sole centres on the tread centres
STAIRS_DOWN_STEPS = [(side, x, -0.12 if side == "left" else 0.12, z) for x, z in ((1.27, 0.36), (0.97, 0.36), (0.67, 0.24), (0.37, 0.12), (0.0, 0.0)) for side in ("left", "right")]


def _flat_steps(n: int) -> list[tuple]:
    return [(("left", "right")[k % 2], 0.30, 0.22 if k % 2 == 0 else -0.22, 0.0, 0.0) for k in range(n)]


def _gait(b: BenchRunner, case: str, seconds: float) -> None:
    if case == "walk":
        b.walk(np.array([0.4, 0.0, 0.0]), seconds)
    else:
        b.steps(_flat_steps(int(round(seconds))))


def target_noise_runs(sigma: float, runs: int, cfg: RobotConfig | None = None, params: ExpertParams = ExpertParams(), timestep: float = 0.005, seed0: int = 0) -> dict[str, list[float | None]]:
    """Fall times (s into the gait, None: no fall; one per run, noise seeds seed0 …) of walking 8 s at
    0.4 m/s and of 10 flat steps with σ rad of noise on every lower joint target each tick."""
    cfg = cfg or load_robot_config("g1")
    flat = build_world(cfg, timestep=timestep)
    out: dict[str, list[float | None]] = {"walk": [], "steps": []}
    for case in out:
        for k in range(seed0, seed0 + runs):
            b = BenchRunner(cfg, flat, params, target_noise=sigma, noise_seed=k)
            b.stand(10)
            t0 = b.r.data.time
            _gait(b, case, 8.0 if case == "walk" else 10.0)
            b.stand(25)
            out[case].append(b.r.data.time - t0 if b.r.fallen else None)
    return out


def recovery_runs(sigma: float, trials: int, cfg: RobotConfig | None = None, params: ExpertParams = ExpertParams(), timestep: float = 0.005, seed0: int = 0) -> dict[str, list[bool]]:
    """Recovered (one bool per trial, seeds seed0 …) after 0.3 s of σ rad target noise from
    mid-gait, walking and flat stepping."""
    cfg = cfg or load_robot_config("g1")
    flat = build_world(cfg, timestep=timestep)
    out: dict[str, list[bool]] = {"walk": [], "steps": []}
    for case in out:
        for k in range(seed0, seed0 + trials):
            rng = np.random.default_rng(k)
            b = BenchRunner(cfg, flat, params, target_noise=sigma, noise_seed=k)
            b.stand(10)
            t0 = b.r.data.time + float(rng.uniform(1.0, 3.0))
            b.r.noise_window = (t0, t0 + 0.3)
            _gait(b, case, 7.0)
            b.stand(10)
            out[case].append(not b.r.fallen)
    return out


def push_runs(walk_force: float = 80.0, stand_force: float = 120.0, cfg: RobotConfig | None = None, params: ExpertParams = ExpertParams(), timestep: float = 0.005) -> dict[str, dict[int, bool]]:
    """Survived (per push direction in degrees, 0 = +x) 0.1 s pushes of ``walk_force`` N while walking at
    0.4 m/s (keys ``walk_2.0s``, ``walk_2.2s``: the push time) and of ``stand_force`` N while standing."""
    cfg = cfg or load_robot_config("g1")
    flat = build_world(cfg, timestep=timestep)
    out: dict[str, dict[int, bool]] = {"walk_2.0s": {}, "walk_2.2s": {}, "stand": {}}
    for deg in range(0, 360, 45):
        u = np.array([np.cos(np.radians(deg)), np.sin(np.radians(deg)), 0.0])
        for key, t_push in (("walk_2.0s", 2.0), ("walk_2.2s", 2.2)):
            b = BenchRunner(cfg, flat, params)
            b.stand(10)
            b.walk(np.array([0.4, 0.0, 0.0]), t_push + 3.0, push=(t_push, walk_force * u))
            b.stand(25)
            out[key][deg] = not b.r.fallen
        b = BenchRunner(cfg, flat, params)
        b.stand(25)
        b.r.push(stand_force * u, 0.1)
        b.stand(150)
        out["stand"][deg] = not b.r.fallen
    return out


def run_stairs_down(cfg: RobotConfig | None = None, params: ExpertParams = ExpertParams(), step_time: float = 1.4, timestep: float = 0.005) -> BenchRunner:
    """Descend the stairs case step-to from its landing (facing −x); the runner after 1 s of standing."""
    from strider_plan.frames import rot_z, wrap_angle
    from strider_plan.scenario import parse_scenario
    from strider_plan.terrain.terrain import Terrain

    cfg = cfg or load_robot_config("g1")
    scen = parse_scenario({"name": "stairs", "terrain": {"resolution": 0.02, "size": [4.0, 2.0], "origin": [-1.0, -1.0], "features": STAIRS_FEATURES}})
    b = BenchRunner(cfg, build_world(cfg, Terrain.from_scenario(scen), timestep=timestep), params, pose=(1.57, 0.0, np.pi), ground_z=0.36)
    b.stand(10)
    for side, x, y, z in STAIRS_DOWN_STEPS:
        st = b.r.expert.feet["right" if side == "left" else "left"]
        d = rot_z(-st.yaw) @ (np.array([x, y, z]) - st.pos)
        b.steps([(side, float(d[0]), float(d[1]), float(d[2]), float(wrap_angle(np.pi - st.yaw)))], T=step_time)
        if b.r.fallen:
            break
    b.stand(50)
    return b
