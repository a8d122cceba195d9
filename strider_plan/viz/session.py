"""The clicked-footstep session behind `strider-plan view`: state and verdicts, no web, no drawing.

A session holds the scenario's height map, the planner's step checker and the sequence of accepted
steps. `evaluate` judges the next step of the sequence with the planner's own gate,
`strider_plan.planning.step_model.StepChecker` (so a clicked step is accepted exactly when the
planner would place it):

* the robot's step model: reach box, legs never crossing, yaw change, step up/down (``reach``);
* the three-criterion filter (C1 ∨ C2) ∧ C3 against the current stance foot (``c1``, ``c2``,
  ``c3``, ``off_map``);
* the swing: eq. 11 from the swing foot's current pose with the apex raised to clear the map
  (`planning.swing.required_clearance`); more than the step model's highest apex is a
  ``swing_collision``;
* the sole: none of its points stands inside a riser the conservative lookup hides
  (``sole_collision``, `StepChecker.sole_clear`).

The start stance is the planner's nominal stance under the scenario's start pose.
"""

from __future__ import annotations

import os
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ..footholds.filter import FilterParams
from ..planning.plan import FootPose, Side, Stance, StanceRelative, Step
from ..planning.step_model import REASON_SWING, StepChecker, StepModel, reason_names, side_sign
from ..planning.swing import required_clearance, swing_height, swing_poses
from ..robots import RobotConfig, load_robot_config
from ..scenario import FootstepsTask, HeightfieldFeature, Scenario, StandTask, StepSpec, dump_scenario, load_scenario
from ..terrain.terrain import Terrain

OTHER: dict[str, Side] = {"left": "right", "right": "left"}


@dataclass(frozen=True)
class ViewParams:
    """Settings of the clicking session that the robot config and the step model do not carry."""

    #: Points of a drawn swing curve, end points included.
    swing_samples: int = 41
    #: Pause (s) after the clicked steps in a saved scenario.
    final_stand: float = 1.0
    #: Wall-clock limit (s) of "plan to here". Longer than the planner's default (2 s): a person
    #: waits for one plan, and the planner returns as soon as it has one.
    plan_time_limit: float = 8.0


@dataclass
class SwingPreview:
    """The swing curve of one step and the apex clearance it needs."""

    points: np.ndarray  # (S, 3) foot-frame origin along the curve
    clearance: float  # eq. 11's h: the base clearance raised to clear the map (m)
    collision: bool  # True when that exceeds the step model's highest apex


@dataclass
class Verdict:
    """The answer to one clicked foothold: filter flags, failed criteria and what it would command."""

    side: Side
    x: float
    y: float
    yaw: float
    accepted: bool
    c1: bool
    c2: bool
    c3: bool
    z: float | None
    reasons: list[str]
    details: list[str]
    stance_relative: StanceRelative | None
    swing: SwingPreview | None

    def to_json(self) -> dict:
        d = {k: getattr(self, k) for k in ("side", "x", "y", "yaw", "accepted", "c1", "c2", "c3", "z", "reasons", "details")}
        d["stance_relative"] = None if self.stance_relative is None else asdict(self.stance_relative)
        d["swing"] = (
            None
            if self.swing is None
            else {
                "clearance": self.swing.clearance,
                "collision": self.swing.collision,
                "points": np.round(self.swing.points, 4).tolist(),
            }
        )
        return d


def pose_array(f: FootPose) -> np.ndarray:
    return np.array([f.x, f.y, f.z, f.yaw])


def swing_curve(start: FootPose, target: FootPose, h: float, samples: int) -> np.ndarray:
    """(samples, 3) points of eq. 11 with the planner's horizontal interpolation."""
    s = np.linspace(0.0, 1.0, samples)
    xy = swing_poses(pose_array(start)[None], pose_array(target)[None], s)[0]
    return np.c_[xy[:, :2], swing_height(s, start.z, target.z, h)]


def reach_details(m: StepModel, rel: StanceRelative, side: Side) -> list[str]:
    """Which step-model limits a stance-relative target exceeds, in words (the verdict is the checker's)."""
    lateral = side_sign(side) * rel.y
    fwd = float(m.forward_limit(rel.z))
    q = float(m.ellipse_q(np.asarray(rel.x), np.asarray(lateral), rel.z)) if m.reach_shape == "ellipse" else 0.0
    in_box = -m.max_backward <= rel.x <= fwd and m.lateral_min <= lateral <= m.lateral_max
    checks = [
        (rel.x > fwd, f"forward {rel.x:.3f} > {fwd:.3f} m" + (f" (max_forward {m.max_forward} m, less at a {abs(rel.z):.3f} m rise/drop)" if fwd < m.max_forward - 1e-9 else "")),
        (-rel.x > m.max_backward, f"backward {-rel.x:.3f} > {m.max_backward} m"),
        (lateral > m.lateral_max, f"lateral {lateral:.3f} > {m.lateral_max} m"),
        (lateral < m.lateral_min, f"legs crossing: {lateral:.3f} m toward the {side} side < {m.lateral_min} m"),
        (abs(rel.yaw) > m.max_yaw, f"yaw change {abs(rel.yaw):.3f} > {m.max_yaw} rad"),
        (rel.z > m.step_up, f"step up {rel.z:.3f} > {m.step_up} m"),
        (-rel.z > m.step_down, f"step down {-rel.z:.3f} > {m.step_down} m"),
        (
            in_box and q > 1.0 + 1e-9,
            f"long and wide at once: outside the rounded reach (ellipse q {q:.2f} > 1: forward {rel.x:.3f} m and {lateral - m.nominal_width:.3f} m wider than the nominal stance)",
        ),
    ]
    return [f"reach: {text}" for bad, text in checks if bad]


class FootstepSession:
    """The clicked sequence of one scenario and the checks each new click goes through."""

    def __init__(self, scen: Scenario, cfg: RobotConfig | None = None, params: ViewParams = ViewParams(), save_path: Path | None = None) -> None:
        from ..planning.planner import FootstepPlanner

        self.scen = scen
        self.cfg = cfg or load_robot_config(scen.robot)
        self.params = params
        self.save_path = save_path
        self.terrain = Terrain.from_scenario(scen)
        self.hm = self.terrain.heightmap()
        self.model = StepModel.from_robot(self.cfg)
        self.checker = StepChecker(self.hm, FilterParams.from_robot(self.cfg), self.model)
        self.filter = self.checker.filter
        self._planner: FootstepPlanner | None = None
        self.start = self.planner.stance_at(scen.start)
        self.steps: list[Step] = []

    @property
    def planner(self):  # -> FootstepPlanner
        """The OMPL footstep planner on the same map, filter and step model (built once)."""
        if self._planner is None:
            from ..planning.planner import FootstepPlanner

            self._planner = FootstepPlanner(self.hm, self.filter.params, self.model)
        return self._planner

    @classmethod
    def from_file(cls, path: str | Path, save_path: Path | None = None, params: ViewParams = ViewParams()) -> FootstepSession:
        return cls(load_scenario(path), params=params, save_path=save_path)

    # ------------------------------------------------------------------ state

    @property
    def stance(self) -> Stance:
        """The feet after the accepted steps."""
        feet = {"left": self.start.left, "right": self.start.right}
        for st in self.steps:
            feet[st.side] = st.pose
        return Stance(feet["left"], feet["right"])

    def stance_with(self, side: Side, foot: FootPose) -> Stance:
        """The current stance with one foot moved (a candidate step)."""
        st = self.stance
        return Stance(foot, st.right) if side == "left" else Stance(st.left, foot)

    def next_side(self, x: float | None = None, y: float | None = None) -> Side:
        """Sides alternate; the first step is taken by the foot nearer the click (left if none)."""
        if self.steps:
            return OTHER[self.steps[-1].side]
        if x is None or y is None:
            return "left"
        st = self.start
        dl = np.hypot(x - st.left.x, y - st.left.y)
        dr = np.hypot(x - st.right.x, y - st.right.y)
        return "left" if dl <= dr else "right"

    def undo(self) -> Step | None:
        return self.steps.pop() if self.steps else None

    def clear(self) -> int:
        n = len(self.steps)
        self.steps.clear()
        return n

    # ------------------------------------------------------------------ checks

    def evaluate(self, x: float, y: float, yaw: float, side: Side | None = None) -> Verdict:
        """Judge a foothold (world x, y, yaw) as the next step of the sequence."""
        side = side or self.next_side(x, y)
        stance = self.stance
        support, swing_foot = stance.foot(OTHER[side]), stance.foot(side)
        chk = self.checker.check(pose_array(support), pose_array(swing_foot), side_sign(side), np.array([x]), np.array([y]), np.array([yaw]))
        flags = self.filter.evaluate(x, y, float(chk.dyaw[0]), support.yaw, support.z)  # the per-criterion flags
        bits = int(chk.reasons[0])
        z = float(chk.z[0])
        yaw = float(support.yaw + chk.dyaw[0])
        c1, c2, c3 = bool(flags.c1), bool(flags.c2), bool(flags.c3)
        if not np.isfinite(z):
            return Verdict(side, x, y, yaw, False, c1, c2, c3, None, reason_names(bits), ["off_map: the sole leaves the map"], None, None)
        rel = StanceRelative(float(chk.dx[0]), float(chk.dy[0]), float(chk.dz[0]), float(chk.dyaw[0]))
        target = FootPose(x, y, z, yaw)
        h = float(chk.swing_height[0])
        if not np.isfinite(h):  # rejected before the swing check: compute the clearance for the preview
            h = float(required_clearance(self.hm, pose_array(swing_foot)[None], pose_array(target)[None], self.filter.params.sole, self.model.swing_clearance, self.model.swing_margin)[0])
            if h > self.model.max_swing_height:
                bits |= REASON_SWING
        collision = h > self.model.max_swing_height
        shown = min(h, self.model.max_swing_height)
        details = [f"filter: {r} fails" for r in reason_names(bits) if r in ("c1", "c2", "c3", "off_map")]
        if "reach" in reason_names(bits):
            details += reach_details(self.model, rel, side)
        if collision:
            details.append(f"swing_collision: needs {h:.3f} m apex > {self.model.max_swing_height} m")
        if "sole_collision" in reason_names(bits):
            details.append("sole_collision: a point of the sole stands inside a riser (the exact map rises there)")
        swing = SwingPreview(swing_curve(swing_foot, target, shown, self.params.swing_samples), shown, collision)
        return Verdict(side, x, y, yaw, bool(chk.accepted[0]), c1, c2, c3, z, reason_names(bits), details, rel, swing)

    def add(self, v: Verdict) -> Step:
        """Append an accepted verdict to the sequence."""
        if not v.accepted or v.z is None or v.stance_relative is None or v.swing is None:
            raise ValueError(f"foothold ({v.x:.3f}, {v.y:.3f}) was rejected ({', '.join(v.reasons)}); it cannot be added")
        st = Step(v.side, v.x, v.y, v.z, v.yaw, v.stance_relative, v.swing.clearance, self.model.step_duration)
        self.steps.append(st)
        return st

    # ------------------------------------------------------------------ save

    def to_scenario(self) -> Scenario:
        """The scenario with its tasks replaced by the clicked sequence (a `footsteps` task) and a stand."""
        if not self.steps:
            raise ValueError("the sequence is empty: click at least one accepted foothold before saving")
        steps = tuple(StepSpec(side=s.side, xy=(round(s.x, 4), round(s.y, 4)), yaw=round(s.yaw, 4), z=round(s.z, 4)) for s in self.steps)
        tasks = (FootstepsTask(type="footsteps", steps=steps), StandTask(type="stand", duration=self.params.final_stand))
        return self.scen.model_copy(update={"tasks": tasks})

    def save(self, path: Path | None = None) -> Path:
        """Write `to_scenario()` to `path` (default: the session's save path) and validate it."""
        path = Path(path or self.save_path or "")
        if not str(path) or path == Path(""):
            raise ValueError("no save path: start the viewer with --save OUT.yaml")
        scen = self.to_scenario()
        feats = []
        for f in scen.terrain.features:  # keep heightfield files reachable from the new location
            if isinstance(f, HeightfieldFeature) and not Path(f.file).is_absolute():
                f = f.model_copy(update={"file": os.path.relpath(self.scen.resolve(f.file).resolve(), path.resolve().parent)})
            feats.append(f)
        scen = scen.model_copy(update={"terrain": scen.terrain.model_copy(update={"features": tuple(feats)})})
        path.parent.mkdir(parents=True, exist_ok=True)
        dump_scenario(scen, path)
        load_scenario(path)  # what `strider-plan run` will read must validate
        return path

    def state_json(self) -> dict:
        """Scenario, map, stance and sequence, as the page shows them."""
        x0, y0, x1, y1 = self.hm.extent
        st = self.stance
        return {
            "scenario": self.scen.name,
            "extent": [x0, y0, x1, y1],
            "height_range": [self.hm.min_height, float(np.nanmax(self.hm.grid))],
            "start": list(self.scen.start),
            "stance": {"left": asdict(st.left), "right": asdict(st.right)},
            "steps": [asdict(s) for s in self.steps],
            "next_side": self.next_side(),
            "save_path": None if self.save_path is None else str(self.save_path),
            "sole": asdict(self.filter.params.sole),
        }


__all__ = ["FootstepSession", "SwingPreview", "Verdict", "ViewParams", "reach_details", "swing_curve"]
