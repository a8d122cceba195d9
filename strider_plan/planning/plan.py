"""The footstep plan: what the planner produces and the command generator, runner and viewer consume."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Literal

Side = Literal["left", "right"]
Status = Literal["solved", "no_plan", "timeout"]


@dataclass(frozen=True)
class FootPose:
    """A foot frame (sole; docs/frames.md) in the world: position and yaw."""

    x: float
    y: float
    z: float
    yaw: float


@dataclass(frozen=True)
class Stance:
    left: FootPose
    right: FootPose

    def foot(self, side: Side) -> FootPose:
        return self.left if side == "left" else self.right


@dataclass(frozen=True)
class StanceRelative:
    """A swing target in the stance-foot frame: the 15-D command's four channels for that foot."""

    x: float
    y: float
    z: float
    yaw: float


@dataclass(frozen=True)
class Step:
    """One planned step: the swing foot's side and world target, the same target in the stance
    frame, the swing apex height (eq. 11's h) and the step's duration (s)."""

    side: Side
    x: float
    y: float
    z: float
    yaw: float
    stance_relative: StanceRelative
    swing_height: float
    duration: float

    @property
    def pose(self) -> FootPose:
        return FootPose(self.x, self.y, self.z, self.yaw)


@dataclass
class FootstepPlan:
    start: Stance
    steps: list[Step]
    status: Status
    planning_time_s: float
    planner: str = ""
    #: Pruned candidates by reason: c1, c2, c3, reach, swing_collision, sole_collision, ...
    rejections: dict[str, int] = field(default_factory=dict)
    #: Why there is no plan (status no_plan / timeout).
    message: str = ""

    def to_json(self) -> dict:
        d = asdict(self)
        d["start"] = {"left": asdict(self.start.left), "right": asdict(self.start.right)}
        return d

    @classmethod
    def from_json(cls, d: dict) -> FootstepPlan:
        start = Stance(FootPose(**d["start"]["left"]), FootPose(**d["start"]["right"]))
        steps = [Step(**{**s, "stance_relative": StanceRelative(**s["stance_relative"])}) for s in d["steps"]]
        return cls(start, steps, d["status"], d["planning_time_s"], d.get("planner", ""), d.get("rejections", {}), d.get("message", ""))


def final_stance(plan: FootstepPlan) -> Stance:
    """The stance after the plan's last step (the start stance for a plan without steps)."""
    feet = {"left": plan.start.left, "right": plan.start.right}
    for s in plan.steps:
        feet[s.side] = s.pose
    return Stance(feet["left"], feet["right"])
