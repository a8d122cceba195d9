"""Training episodes as scenario documents: stand, walk, step and upper, with ranges that widen.

An episode is an ordinary scenario (``strider_plan.scenario``) run through the project's own
command generator, so the student trains on the command stream it is deployed on. Each kind:

* ``stand``: a few stand tasks with random posture commands (height, roll, pitch, torso yaw).
* ``walk``: velocity mode on flat ground to random poses at random speeds, with a posture each.
* ``step``: discrete footholds — on flat ground drawn by the paper's 12-candidate sampler
  (``footholds.sampler``) one step after the other, or planned by the footstep planner over a
  generated course (``bench.plan_suite``: stairs up and down, stones, gaps, slopes, rough ground).
* ``carry``: walk to a table at a random bearing, height and distance, reach a box on it with a
  leaning posture, carry it (its mass random) while walking away, and sometimes put it down.
* ``upper``: procedural hand-pose clips (bullet_dodge, wave, reach_return) while standing,
  walking or stepping (``CurriculumConfig.upper_while``; the stepping ones are the step kind's
  episodes with the clip on their footsteps task); the rollout adds random smooth hand offsets to
  their targets.

``level`` in [0, 1] scales every range from a narrow start (40 % of the range around its centre)
to its full size (:class:`~strider_plan.learning.config.CurriculumConfig`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from strider_plan.footholds.filter import FilterParams, FootholdFilter
from strider_plan.footholds.sampler import SampledFootholds, SamplerRanges, sample_footholds
from strider_plan.planning.step_model import StepModel
from strider_plan.robots import RobotConfig
from strider_plan.scenario import TerrainSpec
from strider_plan.terrain.terrain import Terrain

from .config import CurriculumConfig

__all__ = ["EpisodeSpec", "draw_episode", "KINDS"]

KINDS = ("stand", "walk", "step", "carry", "upper")
#: Generated courses of the step kind, from the easiest.
COURSES = ("stairs_up", "stairs_down", "stones", "gap", "slope", "rough")
_CLIPS = ("bullet_dodge", "wave", "reach_return")
#: Draws of one sampled flat step inside the step model's reach before the episode's steps end.
_REDRAWS = 20


@dataclass(frozen=True)
class EpisodeSpec:
    """One episode: its kind, the scenario document, and the seed of its noise and pushes."""

    kind: str
    scenario: dict
    seed: int
    level: float


def _mm(v) -> list[float]:
    """Numbers rounded to the millimetre (a scenario document's coordinates)."""
    return [round(float(x), 3) for x in v]


def _flat(lo: np.ndarray, hi: np.ndarray) -> dict:
    lo, hi = np.floor(lo - 1.5), np.ceil(hi + 1.5)
    return {"resolution": 0.02, "size": [float(hi[0] - lo[0]), float(hi[1] - lo[1])], "origin": [float(lo[0]), float(lo[1])], "features": []}


def _span(rng: np.random.Generator, full: tuple[float, float], level: float) -> float:
    c, h = 0.5 * (full[0] + full[1]), 0.5 * (full[1] - full[0]) * (0.4 + 0.6 * level)
    return float(rng.uniform(c - h, c + h))


def _posture(rng: np.random.Generator, c: CurriculumConfig, level: float, p_zero: float = 0.3) -> dict:
    if rng.random() < p_zero:
        return {}
    w = 0.4 + 0.6 * level
    return {
        "posture": {
            "height": round(_span(rng, c.height, level), 3),
            "roll": round(float(rng.uniform(-c.roll, c.roll) * w), 3),
            "pitch": round(float(rng.uniform(-c.pitch, c.pitch) * w), 3),
            "yaw": round(float(rng.uniform(-c.yaw, c.yaw) * w), 3),
        }
    }


def _stand(rng: np.random.Generator, c: CurriculumConfig, level: float) -> dict:
    tasks = [{"type": "stand", "duration": round(float(rng.uniform(1.0, 2.5)), 2), **_posture(rng, c, level, 0.2)} for _ in range(int(rng.integers(3, 6)))]
    return {"name": "train_stand", "terrain": _flat(np.zeros(2), np.zeros(2)), "tasks": tasks}


def _walk(rng: np.random.Generator, c: CurriculumConfig, level: float, clip: str | None = None) -> dict:
    pose = np.zeros(3)
    pts = [pose[:2].copy()]
    tasks: list[dict] = [{"type": "stand", "duration": 0.5}]
    for _ in range(int(rng.integers(2, 4))):
        d = float(rng.uniform(0.6, 1.2 + 1.3 * level))
        heading = pose[2] + float(rng.uniform(-1.0, 1.0) * (0.3 + 0.7 * level))
        side = float(rng.uniform(-0.3, 0.3))  # a little sideways walking as well
        pose = np.array([pose[0] + d * np.cos(heading + side), pose[1] + d * np.sin(heading + side), heading])
        pts.append(pose[:2].copy())
        task = {"type": "walk", "to": _mm(pose), "speed": round(_span(rng, c.speed, level), 3), **_posture(rng, c, level)}
        if clip is not None:
            task["clip"] = {"procedural": clip}
        tasks.append(task)
    tasks.append({"type": "stand", "duration": 1.0})
    pts = np.array(pts)
    return {"name": "train_walk", "terrain": _flat(pts.min(0), pts.max(0)), "tasks": tasks}


def _sample_in_reach(filt: FootholdFilter, model: StepModel, rng: np.random.Generator, stance: np.ndarray, left: bool, ranges: SamplerRanges) -> SampledFootholds | None:
    """One sampled foothold from ``stance`` (x, y, yaw) inside the step model's reach, drawn again
    while it lies outside (possible once ``step_forward`` exceeds 0.3 m); None when the sampler
    finds none or ``_REDRAWS`` draws all lie outside."""
    for _ in range(_REDRAWS):
        s = sample_footholds(filt, rng, stance[None, :2], np.array([stance[2]]), np.zeros(1), np.array([left]), ranges)
        if not bool(s.found[0]):
            return None
        if bool(model.reach_ok(s.dx, np.abs(s.dy), s.yaw_rel, np.zeros(1))[0]):
            return s
    return None


def _flat_steps(rng: np.random.Generator, c: CurriculumConfig, cfg: RobotConfig, level: float) -> dict:
    """Footholds drawn by the 12-candidate sampler, each relative to the stance foot it follows and
    inside the step model's reach (`_sample_in_reach`); the steps end where none is found."""
    terrain = {"resolution": 0.02, "size": [16.0, 16.0], "origin": [-8.0, -8.0], "features": []}
    filt = FootholdFilter(Terrain(TerrainSpec.model_validate(terrain)).heightmap(), FilterParams.from_robot(cfg))
    half = 0.5 * cfg.step_model.lateral_min + 0.04
    feet = {"left": np.array([0.0, half, 0.0]), "right": np.array([0.0, -half, 0.0])}
    model = StepModel.from_robot(cfg)
    ranges = SamplerRanges(forward=(-0.1, 0.1 + (c.step_forward - 0.1) * level), lateral=(0.18, 0.22 + 0.08 * level), yaw=(-0.1 - 0.2 * level, 0.1 + 0.2 * level))
    steps = []
    side = "left" if rng.random() < 0.5 else "right"
    for _ in range(int(rng.integers(6, 12))):
        stance = feet["right" if side == "left" else "left"]
        s = _sample_in_reach(filt, model, rng, stance, side == "left", ranges)
        if s is None:
            break
        new = np.array([float(s.x[0]), float(s.y[0]), stance[2] + float(s.yaw_rel[0])])
        feet[side] = new
        steps.append({"side": side, "xy": _mm(new[:2]), "yaw": round(float(new[2]), 3)})
        side = "right" if side == "left" else "left"
    pts = np.array([s["xy"] for s in steps])
    tasks = [{"type": "stand", "duration": 0.5}, {"type": "footsteps", "steps": steps, **_posture(rng, c, level, 0.5)}, {"type": "stand", "duration": 1.0}]
    return {"name": "train_steps", "terrain": _flat(pts.min(0), pts.max(0)), "tasks": tasks}


def _course(rng: np.random.Generator, level: float) -> dict:
    from strider_plan.bench import plan_suite

    n = max(1, round(1 + level * (len(COURSES) - 1)))
    name = COURSES[int(rng.integers(0, n))]
    make = getattr(plan_suite, name)
    args = {"stairs_up": (False,), "stones": (False,), "gap": (False,)}.get(name, ())
    feats, goal, _, _ = make(rng, *args)
    doc = plan_suite.scenario_document(f"train_{name}", feats, float(goal[0]))
    doc["tasks"] = [{"type": "stand", "duration": 0.5}, {"type": "footsteps", "goal": list(goal)}, {"type": "stand", "duration": 1.0}]
    return doc


def _carry(rng: np.random.Generator, c: CurriculumConfig, level: float) -> dict:
    """A table (0.4 m square) whose front faces the start, a box on it 1 cm from that edge."""
    bearing = float(rng.uniform(-1.0, 1.0) * (0.4 + 0.6 * level))
    u = np.array([np.cos(bearing), np.sin(bearing)])
    table = float(rng.uniform(1.0, 1.4)) * u
    top = round(float(rng.uniform(0.5, 0.62)), 3)
    bx, by, bz = (round(float(v), 3) for v in rng.uniform([0.22, 0.22, 0.15], [0.3, 0.3, 0.25]))
    box = table - (0.2 - 0.5 * bx - 0.01) * u
    stop = table - float(rng.uniform(0.72, 0.82)) * u  # the reach task adjusts the stance from here
    away = stop + float(rng.uniform(0.5, 1.0)) * np.array([np.cos(bearing + np.pi * 0.75), np.sin(bearing + np.pi * 0.75)])
    tasks: list[dict] = [
        {"type": "walk", "to": _mm([*stop, bearing]), "speed": round(_span(rng, c.speed, level), 3)},
        {"type": "reach", "object": "box", "grasp": "both", "posture": {"height": round(float(rng.uniform(0.7, 0.74)), 3), "pitch": round(float(rng.uniform(0.25, 0.4)), 3)}},
        {"type": "carry", "object": "box"},
        {"type": "walk", "to": _mm([*away, bearing + np.pi * 0.5]), "speed": 0.2},
    ]
    if rng.random() < 0.5:
        tasks.append({"type": "place", "object": "box"})
    tasks.append({"type": "stand", "duration": 1.0})
    pts = np.array([np.zeros(2), table, away])
    terrain = _flat(pts.min(0), pts.max(0))
    terrain["features"] = [{"type": "box", "center": _mm(table), "size": [0.4, 0.4], "height": top, "yaw": round(bearing, 3)}]
    obj = {"name": "box", "size": [bx, by, bz], "mass": round(float(rng.uniform(0.5, 2.0)), 2), "pose": _mm([*box, top + 0.5 * bz, bearing])}
    return {"name": "train_carry", "terrain": terrain, "objects": [obj], "tasks": tasks}


def _steps(rng: np.random.Generator, c: CurriculumConfig, cfg: RobotConfig, level: float) -> dict:
    """A step episode: sampled flat footholds (60 % at first, 30 % at the full level) or a planned course."""
    return _flat_steps(rng, c, cfg, level) if rng.random() < 0.6 - 0.3 * level else _course(rng, level)


def _pick(rng: np.random.Generator, weights: dict[str, float]) -> str:
    """One key of ``weights`` drawn in proportion to its weight (the zero-weight keys never)."""
    keys = [k for k, w in weights.items() if w > 0]
    p = np.array([weights[k] for k in keys], float)
    return keys[int(rng.choice(len(keys), p=p / p.sum()))]


def draw_episode(rng: np.random.Generator, c: CurriculumConfig, cfg: RobotConfig, level: float, seed: int) -> EpisodeSpec:
    """One episode of a kind drawn by the curriculum's weights."""
    kind = _pick(rng, c.kinds)
    if kind == "stand":
        doc = _stand(rng, c, level)
    elif kind == "walk":
        doc = _walk(rng, c, level)
    elif kind == "step":
        doc = _steps(rng, c, cfg, level)
    elif kind == "carry":
        doc = _carry(rng, c, level)
    else:
        clip = _CLIPS[int(rng.integers(0, len(_CLIPS)))]
        doing = _pick(rng, c.upper_while)
        if doing == "stand":
            doc = {"name": "train_upper", "terrain": _flat(np.zeros(2), np.zeros(2))}
            doc["tasks"] = [{"type": "clip", "clip": {"procedural": clip, "duration": round(float(rng.uniform(3.0, 6.0)), 2)}, **_posture(rng, c, level, 0.5)}]
        elif doing == "walk":
            doc = _walk(rng, c, level, clip=clip)
        else:
            doc = _steps(rng, c, cfg, level)
            for task in doc["tasks"]:
                if task["type"] == "footsteps":
                    task["clip"] = {"procedural": clip}
    doc.setdefault("robot", cfg.name)
    doc.setdefault("start", [0.0, 0.0, 0.0])
    return EpisodeSpec(kind, doc, seed, level)
