"""Stage 2 of the tick: the swing planner. Footholds (walking: from the velocity command; stepping:
the commanded foothold), the swing's path window (risers, step-ups, step-downs) and its reference:
eq. 11 height profile along a smoothstep-timed path."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from strider_plan.frames import wrap_angle
from strider_plan.planning.swing import LIFT_OFF, TOUCH_DOWN, swing_height, swing_horizontal
from strider_plan.robots.config import StepModelConfig

from .command import FOOT, VEL, ExpertInput, Mode
from .geometry import LAT_SIGN, FootState, clip, to_world_xy

__all__ = ["SwingParams", "SwingPlan", "SwingRef", "ActiveSwing", "SwingPlanner", "riser_window_start", "drop_clearance"]


@dataclass(frozen=True)
class SwingParams:
    """Footholds and swing paths (lengths in m, times in s)."""

    stance_width: float = 0.20  #: walking: lateral distance between the foot frames
    horizontal_end: float = 0.9  #: swing progress at which the foot is over its target (then descends)
    level_tolerance: float = 0.02  #: |Δz| below this is a level step
    up_horizontal_start: float = 0.0  #: a target above the stance sole: the foot lifts alone until this progress
    riser_rise: float = 0.10  #: a trailing step up by this much or more holds its forward move back until the sole clears the riser
    riser_min_swing: float = 0.45  #: ... only for swings this long or longer
    riser_gap: float = 0.04  #: ... free distance assumed ahead of the start toe
    riser_margin: float = 0.03  #: ... the sole is this far above the target height before the foot moves more than riser_gap forward
    riser_horizontal_max: float = 0.5  #: ... latest swing progress at which the forward move starts
    down_horizontal_end: float = 0.8  #: step down: the foot is over its target by this progress (clears the edge)
    drop_gap: float = 0.06  #: step down: assumed distance from the start toe to the edge; the apex is raised so the sole stays above its start height until its heel has passed that edge
    drop_clearance_max: float = 0.15  #: ... the highest apex that rule may ask for
    rise_clearance_gain: float = 0.5  #: apex = swing clearance + this × (target height above the stance sole)⁺
    touchdown_depth: float = 0.003  #: the reference ends this far below the target (the sole is loaded on time)
    descend_speed: float = 0.6  #: a late swing's reference keeps descending at this speed (m/s) until contact
    walk_lateral_carry: bool = False  #: walking sideways: the lateral move the inner step loses to ``lateral_min`` is added to the outer step (the feet still move v_y × period per gait cycle)


@dataclass
class SwingRef:
    """The swing foot's reference: position, velocity, acceleration (world), yaw and its rate, and
    the sole's remaining lift-off tilt (world rotation vector, applied before the yaw) and its rate."""

    pos: np.ndarray
    vel: np.ndarray
    acc: np.ndarray
    yaw: float
    yaw_rate: float
    tilt: np.ndarray = field(default_factory=lambda: np.zeros(3))
    tilt_rate: np.ndarray = field(default_factory=lambda: np.zeros(3))


@dataclass
class SwingPlan:
    """A swing from ``start`` to ``target`` (foot-frame positions, world) and yaws, apex ``clearance``."""

    side: str
    start: np.ndarray
    start_yaw: float
    target: np.ndarray
    target_yaw: float
    clearance: float
    #: swing-progress window of the horizontal motion (and yaw); the height uses the whole swing
    horizontal: tuple[float, float] = (0.0, 1.0)

    def ref(self, s: float, s_rate: float) -> SwingRef:
        """Reference at progress ``s`` ∈ [0, 1] moving at ``s_rate`` = ds/dt (1/s).

        The horizontal motion (and yaw) runs over the ``horizontal`` window; the height
        follows eq. 11 over the whole swing, so the swing begins with a lift and ends with a
        vertical descent.
        """
        s = float(clip(s, 0.0, 1.0))
        horizontal_start, horizontal_end = self.horizontal
        span = horizontal_end - horizontal_start
        sh = float(clip((s - horizontal_start) / span, 0.0, 1.0))
        rh = s_rate / span if horizontal_start <= s < horizontal_end else 0.0
        wh = float(swing_horizontal(sh))
        dwh = 6.0 * sh * (1.0 - sh)
        ddwh = 6.0 - 12.0 * sh if horizontal_start <= s < horizontal_end else 0.0
        d = self.target - self.start
        pos = self.start + wh * d
        vel = dwh * rh * d
        acc = ddwh * rh**2 * d
        # Eq. 11 evaluated at the smoothstep weight w(s): the paper's height profile with zero
        # vertical velocity at lift-off and touch-down.
        w = float(swing_horizontal(s))
        dw = 6.0 * s * (1.0 - s)
        ddw = 6.0 - 12.0 * s
        pos[2] = float(swing_height(w, self.start[2], self.target[2], self.clearance))
        dzdw = (self.target[2] - self.start[2]) + 4.0 * self.clearance * (1.0 - 2.0 * w)
        vel[2] = dzdw * dw * s_rate
        acc[2] = (-8.0 * self.clearance * dw**2 + dzdw * ddw) * s_rate**2
        dyaw = float(wrap_angle(self.target_yaw - self.start_yaw))
        return SwingRef(pos, vel, acc, self.start_yaw + wh * dyaw, dwh * rh * dyaw)


def drop_clearance(dz: float, distance: float, heel_travel: float, window: tuple[float, float], samples: int = 201) -> float:
    """Smallest eq. 11 apex ``h`` of a swing ending ``-dz`` > 0 below its start whose sole stays above the
    start height until the foot has moved ``heel_travel`` (of ``distance``) along its horizontal
    ``window``: z(w) − z_start = w (dz + 4h (1 − w)) ≥ 0 up to that w. 0 when the swing never travels that far."""
    if distance <= heel_travel:
        return 0.0
    s = np.linspace(0.0, 1.0, samples)
    a, b = window
    moved = swing_horizontal(np.clip((s - a) / (b - a), 0.0, 1.0)) * distance
    s_pass = float(s[int(np.argmax(moved >= heel_travel))])
    w = float(swing_horizontal(s_pass))
    return -dz / (4.0 * (1.0 - w)) if w < 1.0 else np.inf


def riser_window_start(z_start: float, z_target: float, clearance: float, distance: float, gap: float, z_clear: float, horizontal_end: float, s_max: float, samples: int = 101) -> float:
    """Earliest start s0 of the horizontal window [s0, horizontal_end] such that the foot has moved
    forward at most ``gap`` (of ``distance``) until its eq. 11 height reaches ``z_clear``: the toe stays
    short of a riser ``gap`` ahead of it until the sole is above the riser's top. ``s_max`` if none."""
    s = np.linspace(0.0, 1.0, samples)
    z = swing_height(swing_horizontal(s), z_start, z_target, clearance)
    low = (z < z_clear) & (np.arange(samples) < int(np.argmax(z)))  # still rising toward the apex
    for s0 in np.linspace(0.0, s_max, 61):
        wh = swing_horizontal(np.clip((s - s0) / (horizontal_end - s0), 0.0, 1.0))
        if not np.any(low & (wh * distance > gap)):
            return float(s0)
    return float(s_max)


@dataclass
class ActiveSwing:
    """The swing under way: its plan and its own clock."""

    plan: SwingPlan
    t_lift: float  #: world time of lift-off
    duration: float  #: planned swing duration (s)
    mode: Mode
    nominal: FootState | None = None  #: target before DCM step adaptation (plans use it)
    #: the sole's roll and pitch at lift-off (world rotation vector from the level start yaw; set on
    #: the first swing tick): the orientation reference starts there and levels out by touch-down
    start_tilt: np.ndarray | None = None

    def __post_init__(self) -> None:
        if self.nominal is None:
            self.nominal = FootState(self.plan.target.copy(), self.plan.target_yaw)

    def progress(self, t: float) -> float:
        return (t - self.t_lift) / self.duration


class SwingPlanner:
    """Footholds and swing plans from the command; ``step_model`` gives the step limits and the
    nominal clearance (``RobotConfig.step_model``)."""

    def __init__(self, params: SwingParams, step_model: StepModelConfig, policy_dt: float, sole_length: float) -> None:
        self.p, self.sm, self.dt = params, step_model, policy_dt
        self.sole_length = sole_length  #: heel to toe (m): a step down's heel passes the start toe after this much travel
        self.reset()

    def reset(self) -> None:
        """The planner keeps no state between swings."""

    def walk_target(self, side: str, stance: FootState, v: np.ndarray, t_half: float) -> FootState:
        """Walking foothold of ``side`` relative to the stance foot for velocity command ``v``."""
        sm = self.sm
        dyaw = clip(float(v[2]) * t_half, -sm.max_yaw, sm.max_yaw)
        sgn = LAT_SIGN[side]
        dx = clip(float(v[0]) * t_half, -sm.max_backward, sm.max_forward)
        vy_half = float(v[1]) * t_half
        dy = sgn * self.p.stance_width + vy_half
        if self.p.walk_lateral_carry and sgn * vy_half > 0.0:  # the outer step also makes up what the inner one cannot
            dy += sgn * max(sm.lateral_min - (self.p.stance_width - abs(vy_half)), 0.0)
        dy = sgn * clip(sgn * dy, sm.lateral_min, sm.lateral_max)
        xy = to_world_xy(dx, dy, stance.pos, stance.yaw + 0.5 * dyaw)
        return FootState(np.array([xy[0], xy[1], stance.pos[2]]), float(wrap_angle(stance.yaw + dyaw)))

    def step_target(self, side: str, stance: FootState, inp: ExpertInput) -> FootState:
        """Commanded foothold (x, y, z, ψ in the stance-foot frame) in the world."""
        x, y, z, yaw = inp.command[FOOT[side]]
        xy = to_world_xy(float(x), float(y), stance.pos, stance.yaw)
        return FootState(np.array([xy[0], xy[1], stance.pos[2] + z]), float(wrap_angle(stance.yaw + yaw)))

    def plan(self, side: str, inp: ExpertInput, mode: Mode, stance: FootState, start: FootState, period: float) -> SwingPlan:
        """The swing of ``side`` from ``start``: its target and path window."""
        g = self.p
        if mode == "walk":
            tgt = self.walk_target(side, stance, inp.command[VEL], 0.5 * period)
        else:
            tgt = self.step_target(side, stance, inp)
        dz = float(tgt.pos[2] - start.pos[2])
        rise = max(float(tgt.pos[2] - stance.pos[2]), 0.0)  # above the stance sole
        clearance = self.sm.swing_clearance + g.rise_clearance_gain * rise
        window = (0.0, g.horizontal_end)
        trailing = rise <= g.level_tolerance  # a step-to swing onto the stance foot's level
        long_swing = (TOUCH_DOWN - LIFT_OFF) * period >= g.riser_min_swing
        if dz >= g.riser_rise and trailing and long_swing:  # a riser ahead: the forward move waits until the sole clears it
            dist = float(np.hypot(*(tgt.pos[:2] - start.pos[:2])))
            z_clear = float(tgt.pos[2]) + g.riser_margin
            s0 = riser_window_start(float(start.pos[2]), float(tgt.pos[2]), clearance, dist, g.riser_gap, z_clear, g.horizontal_end, g.riser_horizontal_max)
            window = (s0, g.horizontal_end)
        elif rise > g.level_tolerance:  # above the stance sole: lift first, then move over the riser
            window = (g.up_horizontal_start, g.horizontal_end)
        elif dz < -g.level_tolerance:  # step down: move over the edge, then descend
            window = (0.0, g.down_horizontal_end)
            dist = float(np.hypot(*(tgt.pos[:2] - start.pos[:2])))
            clearance = max(clearance, min(drop_clearance(dz, dist, self.sole_length + g.drop_gap, window), g.drop_clearance_max))
        return SwingPlan(side, start.pos.copy(), start.yaw, tgt.pos, tgt.yaw, clearance, window)

    def reference(self, sw: ActiveSwing, s: float) -> SwingRef:
        """The swing foot's reference at progress ``s``: ending ``touchdown_depth`` below the target,
        descending further at ``descend_speed`` when late."""
        g = self.p
        ref = sw.plan.ref(s, 1.0 / sw.duration)
        ref.pos[2] -= g.touchdown_depth * float(swing_horizontal(np.clip(s, 0.0, 1.0)))
        if s > 1.0:  # late: keep descending until contact
            ref.pos[2] -= g.descend_speed * (s - 1.0) * sw.duration
            ref.vel[2] = -g.descend_speed
        if sw.start_tilt is not None:  # unwound on the height profile's smoothstep: level at touch-down
            sc = float(clip(s, 0.0, 1.0))
            ref.tilt = (1.0 - float(swing_horizontal(sc))) * sw.start_tilt
            ref.tilt_rate = (-6.0 * sc * (1.0 - sc) / sw.duration) * sw.start_tilt
        return ref
