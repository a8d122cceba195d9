"""Stage 0 of the tick: the capture step, standing.

While the command says stand, the expert watches the DCM ξ. Once ξ is more than ``margin`` outside
the rectangle that bounds both soles (in the feet's mid frame), ankle torque alone can no longer
bring it back: the expert takes one step of its own. The tick's input is rewritten into a step
command (the foothold in the stance-foot frame, the stepping leg's phase running from just below
lift-off at ``0.4 / swing_time`` per second), so every later stage runs unchanged in step mode; when
the step's phase reaches 1 the command's stand returns. Another step follows if ξ is still out. A capture step under way is
finished before the command is followed again, whatever it says by then.

The stepping leg is the one on the side ξ leaves toward when it leaves sideways, else the one whose
foot is farther from ξ (the trailing foot). Its foothold puts the sole centre on the DCM predicted
at touch-down, ξ_td = p + (ξ − p) e^{ω T}, with p the stance sole's centre and T the time to
touch-down, clipped to the step model's reach and kept at least ``width`` from the stance foot
laterally.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from strider_plan.commands.layout import FEET, FOOT, VEL
from strider_plan.planning.swing import LIFT_OFF, TOUCH_DOWN
from strider_plan.robots.config import SIDES, SoleConfig, StepModelConfig

from .command import ExpertInput, Mode
from .geometry import LAT_SIGN, OTHER, FootState, clip, mid_yaw, to_frame_xy, to_world_xy

__all__ = ["CaptureParams", "CaptureStep"]


@dataclass(frozen=True)
class CaptureParams:
    """When and where the standing expert steps on its own (lengths in m, times in s)."""

    enabled: bool = True  #: standing: step when the DCM leaves the soles' bounding rectangle
    margin: float = -0.01  #: ... by more than this (negative: the trigger lies this far inside the rectangle's edges)
    swing_time: float = 0.3  #: the capture swing's duration (lift-off to touch-down)
    width: float = 0.18  #: the stepping foot frame lands at least this far from the stance foot, laterally (stance-foot frame)


@dataclass
class _Capture:
    side: str
    phase: float  #: the stepping leg's phase this tick
    foothold: np.ndarray  #: (x, y, z, ψ) of the stepping foot in the stance-foot frame


class CaptureStep:
    """Rewrites a stand input into a capture step's input while one is under way (``active``)."""

    def __init__(self, params: CaptureParams, sole: SoleConfig, step_model: StepModelConfig, policy_dt: float) -> None:
        self.p, self.sole, self.sm, self.dt = params, sole, step_model, policy_dt
        self.rate = (TOUCH_DOWN - LIFT_OFF) / params.swing_time  #: the step's phase rate (1/s)
        self.reset()

    def reset(self) -> None:
        self.active: _Capture | None = None
        self.count = 0  #: capture steps taken since the reset

    def outside(self, xi: np.ndarray, feet: dict[str, FootState]) -> tuple[float, bool, float]:
        """Signed distance of ξ outside the soles' bounding rectangle in the feet's mid frame (m;
        negative inside), whether it is nearest a lateral edge, and the lateral side of ξ (+1 left,
        −1 right)."""
        sole = self.sole
        yaw = mid_yaw(feet["left"].yaw, feet["right"].yaw)
        o = 0.5 * (feet["left"].pos[:2] + feet["right"].pos[:2])
        xs, ys = zip(*(to_frame_xy(to_world_xy(x, y, f.pos, f.yaw), o, yaw) for f in feet.values() for x in (-sole.l_r, sole.l_f) for y in (-sole.w, sole.w)))
        x, y = to_frame_xy(xi, o, yaw)
        out_x, out_y = max(x - max(xs), min(xs) - x), max(y - max(ys), min(ys) - y)
        return max(out_x, out_y), out_y >= out_x, 1.0 if y >= 0.0 else -1.0

    def foothold(self, side: str, stance: FootState, xi: np.ndarray, omega: float, t_touchdown: float) -> np.ndarray:
        """(x, y, z, ψ) of ``side``'s capture foothold in the stance-foot frame (module docstring)."""
        sole, sm = self.sole, self.sm
        x, y = to_frame_xy(xi, stance.pos, stance.yaw)
        centre = 0.5 * (sole.l_f - sole.l_r)  # the sole centre ahead of the foot frame: the stance CoP
        grow = math.exp(omega * t_touchdown)
        tx, ty = centre + (x - centre) * grow, y * grow
        sgn = LAT_SIGN[side]
        fx = clip(tx - centre, -sm.max_backward, sm.max_forward)
        fy = sgn * clip(max(sgn * ty, self.p.width), sm.lateral_min, sm.lateral_max)
        return np.array([fx, fy, 0.0, 0.0])

    @staticmethod
    def stepping_side(xi: np.ndarray, feet: dict[str, FootState], lateral: bool, lat: float) -> str:
        """The leg that steps: ξ leaving sideways, the leg on that side; ahead or behind, the leg
        whose foot is farther from ξ (the trailing one)."""
        d = {s: math.hypot(xi[0] - f.pos[0], xi[1] - f.pos[1]) for s, f in feet.items()}
        if lateral or abs(d["left"] - d["right"]) < 1e-3:
            return "left" if lat > 0.0 else "right"
        return max(d, key=d.get)

    def input(self, inp: ExpertInput, mode: Mode, xi: np.ndarray, omega: float, feet: dict[str, FootState] | None, swinging: bool) -> ExpertInput:
        """This tick's input: ``inp`` itself, or the capture step's (starting one if ξ is out)."""
        cap = self.active
        if cap is not None:
            cap.phase += self.rate * self.dt
            if cap.phase >= 1.0 and not swinging:
                self.active = cap = None
        elif self.p.enabled and mode == "stand" and feet is not None and not swinging:
            out, lateral, lat = self.outside(xi, feet)
            if out > self.p.margin:
                side = self.stepping_side(xi, feet, lateral, lat)
                phase0 = LIFT_OFF - 0.5 * self.rate * self.dt  # the next tick crosses lift-off
                t_td = (TOUCH_DOWN - phase0) / self.rate
                cap = self.active = _Capture(side, phase0, self.foothold(side, feet[OTHER[side]], xi, omega, t_td))
                self.count += 1
        if cap is None:
            return inp
        command = inp.command.copy()
        command[VEL] = 0.0
        command[FEET] = 0.0
        command[FOOT[cap.side]] = cap.foothold
        phase = np.array([min(cap.phase, 0.999) if s == cap.side else 0.0 for s in SIDES])
        return replace(inp, command=command, phase=phase, phase_rate=self.rate, mode="step")
