"""The clicked-footstep session behind `strider-plan view`: state and verdicts, no web, no drawing.

A session holds the scenario's height map and foothold filter, the start stance and the sequence
of accepted steps. `evaluate` judges the next step of the sequence the way the planner would:

* the three-criterion filter (C1 ∨ C2) ∧ C3 against the current stance foot
  (`strider_plan.footholds`);
* the robot's step model (`cfg.step_model`): reach (forward/backward advance, lateral distance,
  yaw change, step up/down) and legs not crossing (lateral distance toward the swing side);
* the swing: eq. 11 (`strider_plan.planning.swing`) from the swing foot's current pose to the
  target; the apex clearance is raised until the sole clears the terrain under it along the whole
  curve, and a step needing more than `ViewParams.max_swing_clearance` is a swing collision.

Reason names in a verdict: ``c1``, ``c2``, ``c3``, ``off_map`` (filter), ``reach``, ``crossing``,
``swing_collision``.
"""

from __future__ import annotations

import math
import os
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from ..footholds.filter import FilterParams, FootholdFilter
from ..frames import relative_yaw, world_to_frame_xy, wrap_angle, yaw_of_mat
from ..planning.plan import FootPose, Side, Stance, StanceRelative, Step
from ..planning.swing import swing_height, swing_horizontal
from ..robots import RobotConfig, load_robot_config
from ..scenario import FootstepsTask, HeightfieldFeature, Scenario, StandTask, StepSpec, dump_scenario, load_scenario
from ..terrain.heightmap import HeightMap
from ..terrain.terrain import Terrain

OTHER: dict[str, Side] = {"left": "right", "right": "left"}


@dataclass(frozen=True)
class ViewParams:
    """Thresholds of the clicking session that the robot config does not carry."""

    #: Samples along the swing curve (collision check and the drawn curve), end points included.
    swing_samples: int = 41
    #: Extra apex height (m) over the least that keeps the sole above the terrain along the swing.
    swing_margin: float = 0.02
    #: Highest swing apex above the chord (m) the step controller is asked for; a step that needs
    #: more to clear the terrain is rejected as a swing collision.
    max_swing_clearance: float = 0.25
    #: Samples per side of the sole rectangle checked against the terrain during the swing.
    sole_samples: int = 5
    #: Duration (s) written into each clicked step (prepare + swing + land).
    step_duration: float = 0.8
    #: Pause (s) after the clicked steps in a saved scenario.
    final_stand: float = 1.0


@dataclass
class SwingPreview:
    """The swing curve of one step and the apex clearance it needs."""

    points: np.ndarray  # (S, 3) sole-frame origin along the curve
    clearance: float  # eq. 11's h used for the curve (m)
    needed: float  # smallest h that clears the terrain (m), 0 when the chord already clears it
    collision: bool  # True when `needed` exceeds the largest clearance allowed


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
        d["swing"] = None if self.swing is None else {
            "clearance": self.swing.clearance, "needed": self.swing.needed, "collision": self.swing.collision,
            "points": np.round(self.swing.points, 4).tolist(),
        }
        return d


def start_stance(cfg: RobotConfig, scen: Scenario, hm: HeightMap) -> Stance:
    """Foot frames of the robot standing at the scenario's start (q0, pelvis at `scen.start`).

    The feet sit where forward kinematics at q0 puts them, on the terrain below (exact height).
    """
    import pinocchio as pin

    from ..robots import build_pinocchio, pin_q0

    model = build_pinocchio(cfg)
    data = model.createData()
    x, y, yaw = scen.start
    pin.framesForwardKinematics(model, data, pin_q0(cfg, model, (x, y), yaw))
    feet = {}
    for side in ("left", "right"):
        oMf = data.oMf[model.getFrameId(f"{side}_foot")]
        px, py = float(oMf.translation[0]), float(oMf.translation[1])
        z = float(hm.lookup_exact(np.array(px), np.array(py)))
        if math.isnan(z):
            raise ValueError(f"scenario {scen.name}: the {side} foot at the start ({px:.2f}, {py:.2f}) is off the map")
        feet[side] = FootPose(px, py, z, float(yaw_of_mat(oMf.rotation)))
    return Stance(feet["left"], feet["right"])


def sole_points(params: FilterParams, n: int) -> np.ndarray:
    """(n·n, 2) points spanning the (uninflated) sole rectangle in the foot frame."""
    s = params.sole
    u, v = np.meshgrid(np.linspace(-s.l_r, s.l_f, n), np.linspace(-s.w, s.w, n))
    return np.c_[u.ravel(), v.ravel()]


def swing_preview(hm: HeightMap, start: FootPose, target: FootPose, base_clearance: float, sole: np.ndarray, p: ViewParams) -> SwingPreview:
    """Eq. 11 from `start` to `target` with the smallest apex ≥ `base_clearance` that clears the terrain.

    At every interior sample s where the highest terrain under the sole rectangle rises above the
    chord (1 − s) z0 + s z1, the apex must lift the sole over it, plus `swing_margin`:
    h ≥ (terrain(s) − chord(s)) / (4 s (1 − s)) + margin. The margin is apex height, so it tapers
    to zero at lift-off and touch-down, where the sole rests on its own support.
    """
    s = np.linspace(0.0, 1.0, p.swing_samples)
    w = swing_horizontal(s)
    px = start.x + w * (target.x - start.x)
    py = start.y + w * (target.y - start.y)
    pyaw = start.yaw + w * wrap_angle(target.yaw - start.yaw)
    c, sn = np.cos(pyaw)[:, None], np.sin(pyaw)[:, None]
    wx = px[:, None] + c * sole[None, :, 0] - sn * sole[None, :, 1]
    wy = py[:, None] + sn * sole[None, :, 0] + c * sole[None, :, 1]
    terrain = np.nanmax(hm.lookup_exact(wx, wy), axis=1)  # off-map sole points are ignored
    chord = (1.0 - s) * start.z + s * target.z
    inner = slice(1, -1)
    bump = 4.0 * s[inner] * (1.0 - s[inner])
    above = np.nan_to_num(terrain[inner] - chord[inner], nan=-1.0)
    need = np.where(above > 0.0, above / bump + p.swing_margin, 0.0)
    needed = float(need.max(initial=0.0))
    clearance = max(base_clearance, needed)
    collision = needed > p.max_swing_clearance
    h = min(clearance, p.max_swing_clearance) if collision else clearance
    pz = swing_height(s, start.z, target.z, h)
    return SwingPreview(np.c_[px, py, pz], h, needed, collision)


class FootstepSession:
    """The clicked sequence of one scenario and the checks each new click goes through."""

    def __init__(self, scen: Scenario, cfg: RobotConfig | None = None, params: ViewParams = ViewParams(), save_path: Path | None = None) -> None:
        self.scen = scen
        self.cfg = cfg or load_robot_config(scen.robot)
        self.params = params
        self.save_path = save_path
        self.terrain = Terrain.from_scenario(scen)
        self.hm = self.terrain.heightmap()
        self.filter = FootholdFilter(self.hm, FilterParams.from_robot(self.cfg))
        self.start = start_stance(self.cfg, scen, self.hm)
        self.steps: list[Step] = []
        self._sole = sole_points(self.filter.params, params.sole_samples)

    @classmethod
    def from_file(cls, path: str | Path, save_path: Path | None = None, params: ViewParams = ViewParams()) -> "FootstepSession":
        return cls(load_scenario(path), params=params, save_path=save_path)

    # ------------------------------------------------------------------ state

    @property
    def stance(self) -> Stance:
        """The feet after the accepted steps."""
        feet = {"left": self.start.left, "right": self.start.right}
        for st in self.steps:
            feet[st.side] = st.pose
        return Stance(feet["left"], feet["right"])

    def next_side(self, x: float | None = None, y: float | None = None) -> Side:
        """Sides alternate; the first step is taken by the foot nearer the click (left if none)."""
        if self.steps:
            return OTHER[self.steps[-1].side]
        if x is None or y is None:
            return "left"
        st = self.start
        dl = math.hypot(x - st.left.x, y - st.left.y)
        dr = math.hypot(x - st.right.x, y - st.right.y)
        return "left" if dl <= dr else "right"

    def undo(self) -> Step | None:
        return self.steps.pop() if self.steps else None

    def clear(self) -> int:
        n = len(self.steps)
        self.steps.clear()
        return n

    # ------------------------------------------------------------------ checks

    def step_model_reasons(self, side: Side, rel: StanceRelative) -> tuple[list[str], list[str]]:
        """Reach and crossing checks of the robot's step model on a stance-relative target."""
        m = self.cfg.step_model
        lateral = rel.y if side == "left" else -rel.y  # toward the swing side
        reasons: list[str] = []
        details: list[str] = []
        reach = []
        if rel.x > m.max_forward:
            reach.append(f"forward {rel.x:.3f} > {m.max_forward} m")
        if rel.x < -m.max_backward:
            reach.append(f"backward {-rel.x:.3f} > {m.max_backward} m")
        if lateral > m.lateral_max:
            reach.append(f"lateral {lateral:.3f} > {m.lateral_max} m")
        if abs(rel.yaw) > m.max_yaw:
            reach.append(f"yaw change {abs(rel.yaw):.3f} > {m.max_yaw} rad")
        if rel.z > m.step_up:
            reach.append(f"step up {rel.z:.3f} > {m.step_up} m")
        if -rel.z > m.step_down:
            reach.append(f"step down {-rel.z:.3f} > {m.step_down} m")
        if reach:
            reasons.append("reach")
            details += [f"reach: {r}" for r in reach]
        if lateral < m.lateral_min:
            reasons.append("crossing")
            details.append(f"crossing: {lateral:.3f} m toward the {side} side < {m.lateral_min} m")
        return reasons, details

    def evaluate(self, x: float, y: float, yaw: float, side: Side | None = None) -> Verdict:
        """Judge a foothold (world x, y, yaw) as the next step of the sequence."""
        side = side or self.next_side(x, y)
        stance = self.stance
        support = stance.foot(OTHER[side])
        yaw = float(wrap_angle(yaw))
        yaw_rel = float(relative_yaw(yaw, support.yaw))
        res = self.filter.evaluate(x, y, yaw_rel, support.yaw, support.z)
        rec = res.record()
        reasons = list(rec["reasons"])
        details = [f"filter: {r}" for r in reasons]
        if rec["z"] is None:
            return Verdict(side, x, y, yaw, False, rec["c1"], rec["c2"], rec["c3"], None, reasons, details, None, None)
        z = float(rec["z"])
        lx, ly = world_to_frame_xy(np.array([x, y]), np.array([support.x, support.y]), support.yaw)
        rel = StanceRelative(float(lx), float(ly), z - support.z, yaw_rel)
        sm_reasons, sm_details = self.step_model_reasons(side, rel)
        reasons += sm_reasons
        details += sm_details
        swing = swing_preview(self.hm, stance.foot(side), FootPose(x, y, z, yaw), self.cfg.step_model.swing_clearance, self._sole, self.params)
        if swing.collision:
            reasons.append("swing_collision")
            details.append(f"swing_collision: needs {swing.needed:.3f} m clearance > {self.params.max_swing_clearance} m")
        return Verdict(side, x, y, yaw, not reasons, rec["c1"], rec["c2"], rec["c3"], z, reasons, details, rel, swing)

    def add(self, v: Verdict) -> Step:
        """Append an accepted verdict to the sequence."""
        if not v.accepted or v.z is None or v.stance_relative is None or v.swing is None:
            raise ValueError(f"foothold ({v.x:.3f}, {v.y:.3f}) was rejected ({', '.join(v.reasons)}); it cannot be added")
        st = Step(v.side, v.x, v.y, v.z, v.yaw, v.stance_relative, v.swing.clearance, self.params.step_duration)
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
            "height_range": [float(np.nanmin(self.hm.grid)), float(np.nanmax(self.hm.grid))],
            "start": list(self.scen.start),
            "stance": {"left": asdict(st.left), "right": asdict(st.right)},
            "steps": [asdict(s) for s in self.steps],
            "next_side": self.next_side(),
            "save_path": None if self.save_path is None else str(self.save_path),
            "sole": asdict(self.filter.params.sole),
        }


__all__ = ["FootstepSession", "SwingPreview", "Verdict", "ViewParams", "start_stance", "swing_preview", "sole_points"]
