"""``strider-plan run``: plan → IK → commands → policies → MuJoCo → metrics (+ plot, video, viewer).

The command stream comes from :func:`make_source`: the project's command generator
(``strider_plan.commands`` through :class:`~strider_plan.sim.sources.GeneratorSource`, the
default) or the sim layer's own :class:`~strider_plan.sim.sources.ScriptedSource`
(``RunOptions.commands = "scripted"``). The run lasts until the generator reports all tasks done
(``RunOptions.max_time`` at most) or ``RunOptions.duration``. The lower
and upper policies resolve through :mod:`strider_plan.sim.registry`; joints neither drives are
held at the reset posture; each tick the upper policy acts first and the lower one reads the upper's
new targets in ``SimState.ctrl``. A kinematic lower policy (``replay``) writes the IK posture into qpos.
A run that falls stops there and still writes its metrics (``fell: true``, ``fall_time_s``).
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from strider_plan.planning.ompl_body import seed_ompl
from strider_plan.planning.plan import FootPose
from strider_plan.robots import SIDES, load_robot_config
from strider_plan.scenario import Scenario, load_scenario
from strider_plan.sim.card import CardError
from strider_plan.sim.config import ResetNoise, SimConfig
from strider_plan.sim.env import MujocoEnv
from strider_plan.sim.metrics import MetricsRecorder
from strider_plan.sim.policy import Controller, Policy
from strider_plan.sim.registry import resolve_policy
from strider_plan.sim.sources import CommandSource, GeneratorSource, ScriptedSource, SourceError

__all__ = ["RunOptions", "RunResult", "run", "make_source", "sim_config_for"]


@dataclass(frozen=True)
class RunOptions:
    lower: str = "hold"
    upper: str = "hold"
    #: Draws the reset noise and seeds OMPL (the footstep plan's body path). OMPL's RNG is global
    #: to the process and takes a seed only before its first draw: a fresh process per run (as
    #: ``strider-plan run`` and ``bench robustness`` give) is reproducible; later runs in one process
    #: continue its sequence.
    seed: int = 0
    json: Path | None = None
    #: Write the lower policy's per-tick internals here (a policy with ``start_trace``: the expert).
    trace: Path | None = None
    video: Path | None = None
    plot: Path | None = None
    viewer: bool = False
    #: Stop after this many seconds (default: when the command stream is done).
    duration: float | None = None
    #: Hard stop (s) of a run whose command stream never finishes.
    max_time: float = 120.0
    #: generator (strider_plan.commands) | scripted (sim.sources.ScriptedSource)
    commands: str = "generator"
    progress: bool = True
    #: Reset noise scale: 0 = deterministic reset; 1 = ``RunOptions.noise`` as given (the seed draws it).
    reset_noise: float = 0.0
    noise: ResetNoise = field(default_factory=lambda: ResetNoise(joint_pos=0.02, joint_vel=0.05, base_xy=0.02, base_yaw=0.05, base_lin_vel=0.05))
    #: σ (rad) of independent Gaussian noise added to each of the lower policy's joint targets every
    #: tick (0: none), drawn from its own stream of ``seed``.
    target_noise: float = 0.0
    #: The target noise acts only at sim times in [t0, t1) (None: the whole run): a burst that
    #: perturbs the gait, after which the policy must recover.
    noise_window: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        if not self.target_noise >= 0.0:
            raise ValueError(f"target_noise must be >= 0 (rad), got {self.target_noise}")
        if self.noise_window is not None and not (len(self.noise_window) == 2 and 0.0 <= self.noise_window[0] < self.noise_window[1]):
            raise ValueError(f"noise_window must be (t0, t1) with 0 <= t0 < t1 (s), got {self.noise_window}")


#: Second key of the target noise's random stream (the first is the run's seed).
TARGET_NOISE_STREAM = 0x7A26


@dataclass
class RunResult:
    report: dict
    env: MujocoEnv
    touchdowns: list[dict] = field(default_factory=list)
    pelvis: np.ndarray = field(default_factory=lambda: np.zeros((0, 3)))
    pelvis_cmd: np.ndarray | None = None
    files: dict[str, Path] = field(default_factory=dict)


def sim_config_for(policies: list[Policy], base: SimConfig = SimConfig()) -> SimConfig:
    """The simulator step and decimation the policies' cards ask for (they must agree)."""
    rates = {(p.card.sim.timestep, p.card.sim.decimation): p.card.name for p in policies if p.card.sim is not None}
    if len(rates) > 1:
        raise CardError(f"policies ask for different simulator rates: {rates}")
    if rates:
        (dt, dec), _ = rates.popitem()
        return SimConfig(**{**base.__dict__, "timestep": dt, "decimation": dec})
    return base


def make_source(scen: Scenario, env: MujocoEnv, commands: str, posture: bool, kinematic: bool) -> CommandSource:
    """The command stream: ``generator`` (strider_plan.commands) or ``scripted``."""
    if commands == "scripted":
        s = env.state()
        feet = [FootPose(*map(float, s.foot_pos[k]), float(s.foot_yaw[k])) for k in range(2)]
        return ScriptedSource(scen, env.cfg, env.terrain, feet, env.policy_dt, with_posture=posture)
    if commands == "generator":
        return GeneratorSource(scen, env.cfg, env.policy_dt, posture=posture, kinematic=kinematic)
    raise SourceError(f"commands: expected generator or scripted, got {commands!r}")


def run(scenario: str | Path | Scenario, opts: RunOptions = RunOptions()) -> RunResult:
    seed_ompl(opts.seed)
    scen = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
    cfg = load_robot_config(scen.robot)
    lower = resolve_policy(opts.lower, "lower", cfg)
    upper = resolve_policy(opts.upper, "upper", cfg)
    if lower.card.mode == "kinematic" and lower.card.role != "lower":
        raise CardError(f"policy {lower.card.name!r}: a kinematic policy must have role lower")
    if upper.card.mode == "kinematic":
        raise CardError(f"policy {upper.card.name!r}: kinematic mode is for the lower (whole-body) policy")
    trace = None
    if opts.trace is not None:
        if not hasattr(lower, "start_trace"):
            raise CardError(f"--trace: the lower policy {lower.card.name!r} records no trace (the expert does)")
        trace = lower.start_trace()
    sim_cfg = sim_config_for([lower, upper])
    if opts.reset_noise > 0.0:
        n = opts.noise
        k = opts.reset_noise
        sim_cfg = replace(sim_cfg, reset_noise=ResetNoise(n.joint_pos * k, n.joint_vel * k, n.base_xy * k, n.base_yaw * k, n.base_lin_vel * k))
    env = MujocoEnv(scen, cfg, sim_cfg)
    for pol in (lower, upper):
        b = pol.bound
        env.set_gains(b.kp[b.idx], b.kd[b.idx], b.joints)
    state = env.reset(seed=opts.seed)
    target_rng = np.random.default_rng([opts.seed, TARGET_NOISE_STREAM]) if opts.target_noise > 0.0 else None
    kinematic = lower.card.mode == "kinematic"
    needs_posture = kinematic or "replay" in (lower.card.name, upper.card.name)
    source = make_source(scen, env, opts.commands, needs_posture, kinematic)
    lower_ctl, upper_ctl = (Controller(p, env.hm, env.config.height_scan_n, env.config.height_scan_spacing) for p in (lower, upper))
    for c in (lower_ctl, upper_ctl):
        c.reset(state.t)
    rec = MetricsRecorder()
    video = None
    if opts.video is not None:
        from strider_plan.sim.render import VideoRecorder

        video = VideoRecorder(env.model, opts.video, env.base_body)
    viewer = _open_viewer(env) if opts.viewer else None
    limit = opts.max_time if opts.duration is None else opts.duration
    if isinstance(source, ScriptedSource):
        limit = min(limit, source.duration)
    n_steps = round(limit / env.policy_dt)
    touchdowns: list[dict] = []
    pelvis, pelvis_cmd = [state.base_pos.copy()], []
    prev_contact = state.contact.copy()
    bar = None
    if opts.progress:
        from tqdm import tqdm

        known = isinstance(source, ScriptedSource) or opts.duration is not None
        bar = tqdm(total=n_steps if known else None, desc=f"run {scen.name}", unit="step", leave=False)
    t_wall = time.perf_counter()
    for _ in range(n_steps):
        if source.done:
            break
        cmd = source.frame(state)
        target = env.q_nominal.copy()
        # the upper policy acts first; the lower one sees the arms' targets of this tick in
        # state.ctrl (the lower expert balances the arm motion it is about to get)
        idx, q = upper_ctl.act(state, cmd)
        target[idx] = q
        ctrl = state.ctrl.copy()
        ctrl[idx] = q
        idx, q = lower_ctl.act(replace(state, ctrl=ctrl), cmd)
        noisy = target_rng is not None and (opts.noise_window is None or opts.noise_window[0] <= state.t < opts.noise_window[1])
        target[idx] = q + target_rng.normal(0.0, opts.target_noise, len(idx)) if noisy else q
        env.hold_as(cmd.attach)
        if kinematic:
            assert cmd.posture is not None
            state = env.step_kinematic(cmd.posture.base_pos, cmd.posture.base_R, target)
        else:
            state = env.step(target)
        if cmd.posture is not None:
            pelvis_cmd.append(cmd.posture.base_pos.copy())
        pelvis.append(state.base_pos.copy())
        for k in np.flatnonzero(state.contact & ~prev_contact):
            touchdowns.append({"side": SIDES[k], "t": state.t, "x": float(state.foot_pos[k, 0]), "y": float(state.foot_pos[k, 1]), "z": float(state.foot_pos[k, 2]), "yaw": float(state.foot_yaw[k])})
        prev_contact = state.contact.copy()
        if state.fallen:
            break
        rec.record(state, cmd)
        if video is not None:
            video.maybe_capture(env.data)
        if viewer is not None:
            viewer.sync(env)
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    wall = time.perf_counter() - t_wall
    report = rec.report(
        source.commanded_steps,
        env.fallen,
        env.fall_time,
        extra={
            "scenario": scen.name,
            "commands": opts.commands,
            "lower": opts.lower,
            "upper": opts.upper,
            "seed": opts.seed,
            "target_noise": opts.target_noise,
            "noise_window": list(opts.noise_window) if opts.noise_window is not None else None,
            "fall_reason": env.fall_reason or None,
            "contact_cap_ticks": env.contact_cap_ticks,
            "sim_time_s": state.t,
            "timestep": env.dt,
            "policy_dt": env.policy_dt,
            "wall_time_s": wall,
            "touchdowns": touchdowns,
        },
    )
    res = RunResult(report, env, touchdowns, np.array(pelvis), np.array(pelvis_cmd) if pelvis_cmd else None)
    if video is not None:
        res.files["video"] = video.close()
    if trace is not None:
        tp = Path(opts.trace)
        tp.parent.mkdir(parents=True, exist_ok=True)
        tp.write_text(json.dumps(trace))
        res.files["trace"] = tp
    if opts.json is not None:
        p = Path(opts.json)
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(json.dumps(report, indent=1))
        res.files["json"] = p
    if opts.plot is not None:
        from strider_plan.sim.plot import plot_footholds

        res.files["plot"] = plot_footholds(opts.plot, env.hm, cfg, report, touchdowns, res.pelvis_cmd, res.pelvis, title=f"{scen.name}: {opts.lower}/{opts.upper}")
    if viewer is not None:
        viewer.close()
    return res


class _Pacer:
    """Sleeps so that simulated time runs at real time."""

    def __init__(self, env: MujocoEnv) -> None:
        self._t0, self._sim0 = time.perf_counter(), env.time

    def wait(self, env: MujocoEnv) -> None:
        lag = (env.time - self._sim0) - (time.perf_counter() - self._t0)
        if lag > 0:
            time.sleep(lag)


class _PassiveViewer:
    """MuJoCo's passive viewer (needs a display), paced at real time."""

    def __init__(self, env: MujocoEnv) -> None:
        import mujoco.viewer

        self.v = mujoco.viewer.launch_passive(env.model, env.data)
        self.pacer = _Pacer(env)

    def sync(self, env: MujocoEnv) -> None:
        self.v.sync()
        self.pacer.wait(env)

    def close(self) -> None:
        self.v.close()


class _MeshcatViewer:
    """meshcat in the browser (no display needed): terrain, objects (drawn at their start poses)
    and the robot, paced at real time, with ``strider_plan.draw``'s scene and robot drawers."""

    def __init__(self, env: MujocoEnv) -> None:
        import meshcat

        from strider_plan.draw.robot import RobotView
        from strider_plan.draw.scene import SceneDrawer

        self.vis = meshcat.Visualizer()
        drawer = SceneDrawer(self.vis, env.cfg)
        drawer.draw_terrain(env.hm)
        drawer.draw_objects(env.scenario.objects)
        self.robot = RobotView(env.cfg, self.vis, "strider/sim_robot")
        self.pacer = _Pacer(env)
        print(f"meshcat viewer at {self.vis.url()}")

    def sync(self, env: MujocoEnv) -> None:
        from strider_plan.robots import pin_q

        s = env.state()
        self.robot.show(pin_q(env.cfg, self.robot.model, s.q, s.base_pos, s.base_R))
        self.pacer.wait(env)

    def close(self) -> None:
        pass


def _open_viewer(env: MujocoEnv):
    from strider_plan.sim.render import has_display

    return _PassiveViewer(env) if has_display() else _MeshcatViewer(env)
