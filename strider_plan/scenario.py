"""Scenario files: the YAML schema (docs/scenario.md) and its loader.

A scenario names a robot, describes the terrain as an ordered list of analytic features, lists
the objects in the scene, the pelvis start pose and the tasks the command generator executes.
Every model forbids unknown keys, so a typo is an error rather than a silently ignored field.
`load_scenario` reports a bad file with the file, the field's path and what was expected,
before anything runs.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from .validation import format_validation_error, read_yaml_mapping

Vec2 = tuple[float, float]
Vec3 = tuple[float, float, float]
Pose4 = tuple[float, float, float, float]


class ScenarioError(ValueError):
    """A scenario file that cannot be used; the message names file, field and expectation."""


def _positive_sides(v: tuple[float, ...]) -> tuple[float, ...]:
    if min(v) <= 0:
        raise ValueError("every side must be > 0")
    return v


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    @field_validator("*", mode="after")
    @classmethod
    def _finite(cls, v: object) -> object:
        for x in v if isinstance(v, tuple) else (v,):
            if isinstance(x, float) and not math.isfinite(x):
                raise ValueError("must be a finite number")
        return v


# ---------------------------------------------------------------- terrain features


class StairsFeature(_Strict):
    """Stairs climbing along `yaw` from `start` (centre of the foot of the first riser)."""

    type: Literal["stairs"]
    start: Vec2
    yaw: float = 0.0
    width: float = Field(gt=0)
    steps: int = Field(ge=1)
    tread: float = Field(gt=0)
    riser: float = Field(gt=0)  # stairs always climb along yaw: turn yaw by pi to descend


class BoxFeature(_Strict):
    """A rectangle of `size` centred at `center` whose top is at `height`."""

    type: Literal["box"]
    center: Vec2
    size: Vec2
    height: float
    yaw: float = 0.0

    _positive = field_validator("size")(_positive_sides)


class GapFeature(_Strict):
    """A rectangle whose surface drops to `floor`."""

    type: Literal["gap"]
    center: Vec2
    length: float = Field(gt=0)  # along yaw
    width: float = Field(gt=0)  # across yaw
    yaw: float = 0.0
    floor: float = -1.0


class SlopeFeature(_Strict):
    """A ramp rising along `yaw` from 0 at `start` (centre of the lower edge) to length·tan(angle)."""

    type: Literal["slope"]
    start: Vec2
    length: float = Field(gt=0)
    width: float = Field(gt=0)
    angle_deg: float = Field(gt=0, lt=60)  # rises along yaw: turn yaw by pi to descend
    yaw: float = 0.0


class StonesFeature(_Strict):
    """Vertical cylinders with tops at the given z: centres [[x, y, top], ...]."""

    type: Literal["stones"]
    centers: tuple[Vec3, ...] = Field(min_length=1)
    radius: float = Field(gt=0)


class RoughFeature(_Strict):
    """Seeded bumps in [0, amplitude] added inside the rectangle [min, max].

    The bumps are a uniform random lattice of spacing `cell`, interpolated bilinearly, so the
    surface is a function of (x, y) that the height map and the MuJoCo hfield sample alike.
    """

    type: Literal["rough"]
    min: Vec2
    max: Vec2
    amplitude: float = Field(ge=0)
    seed: int = 0
    cell: float = Field(default=0.10, gt=0)

    @model_validator(mode="after")
    def _ordered(self) -> RoughFeature:
        if self.max[0] <= self.min[0] or self.max[1] <= self.min[1]:
            raise ValueError("max must exceed min in both x and y")
        return self


class HeightfieldFeature(_Strict):
    """A grid of absolute heights from a `.npy` file (rows along y, columns along x)."""

    type: Literal["heightfield"]
    file: str
    origin: Vec2
    resolution: float = Field(gt=0)


Feature = Annotated[
    StairsFeature | BoxFeature | GapFeature | SlopeFeature | StonesFeature | RoughFeature | HeightfieldFeature,
    Field(discriminator="type"),
]


class TerrainSpec(_Strict):
    resolution: float = Field(default=0.02, gt=0.001, le=0.2)
    size: Vec2
    origin: Vec2
    features: tuple[Feature, ...] = ()

    _positive = field_validator("size")(_positive_sides)


# ---------------------------------------------------------------- objects and tasks


class ObjectSpec(_Strict):
    """A free rigid box in the scene; `pose` is [x, y, z of the centre, yaw]."""

    name: str
    size: Vec3
    mass: float = Field(gt=0)
    pose: Pose4
    friction: float = Field(default=0.8, gt=0)
    fixed: bool = False  # a fixed object (a bin, a pedal) is welded to the world


class ClipRef(_Strict):
    """A hand-pose clip for the upper policy: a `.npz` file or a procedural clip by name."""

    file: str | None = None
    procedural: Literal["bullet_dodge", "reach_return", "wave"] | None = None
    duration: float | None = Field(default=None, gt=0)

    @model_validator(mode="after")
    def _one_source(self) -> ClipRef:
        if (self.file is None) == (self.procedural is None):
            raise ValueError("give exactly one of 'file' or 'procedural'")
        return self


class PostureSpec(_Strict):
    """Posture command: pelvis height above the stance sole, torso roll/pitch, torso yaw."""

    height: float | None = Field(default=None, gt=0.3, lt=1.0)
    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0


class StepSpec(_Strict):
    """An explicit foothold: world xy, world yaw, optional z (default: terrain height)."""

    side: Literal["left", "right"]
    xy: Vec2
    yaw: float = 0.0
    z: float | None = None


class WalkTask(_Strict):
    """Velocity mode toward a pelvis pose [x, y, yaw]."""

    type: Literal["walk"]
    to: Vec3
    speed: float = Field(default=0.4, gt=0, le=1.5)
    posture: PostureSpec | None = None
    clip: ClipRef | None = None


class FootstepsTask(_Strict):
    """Foothold mode: explicit `steps`, or a `goal` [x, y, yaw] planned by OMPL + the filter."""

    type: Literal["footsteps"]
    steps: tuple[StepSpec, ...] | None = None
    goal: Vec3 | None = None
    planner: str | None = None
    posture: PostureSpec | None = None
    clip: ClipRef | None = None

    @model_validator(mode="after")
    def _one_source(self) -> FootstepsTask:
        if (self.steps is None) == (self.goal is None):
            raise ValueError("give exactly one of 'steps' or 'goal'")
        if self.steps is not None and len(self.steps) == 0:
            raise ValueError("'steps' must not be empty")
        return self


class ReachTask(_Strict):
    """Adjust the stance (reach-aware) and bring the hands to the object's grasp frames."""

    type: Literal["reach"]
    object: str
    grasp: Literal["both", "left", "right"] = "both"
    posture: PostureSpec | None = None


class CarryTask(_Strict):
    """Attach the grasped object to the hands; later tasks carry it."""

    type: Literal["carry"]
    object: str


class PlaceTask(_Strict):
    """Put the carried object down at its current hand pose (or `at` [x, y, z]) and release it."""

    type: Literal["place"]
    object: str
    at: Vec3 | None = None


class ClipTask(_Strict):
    """Play a hand-pose clip while standing."""

    type: Literal["clip"]
    clip: ClipRef
    posture: PostureSpec | None = None


class StandTask(_Strict):
    type: Literal["stand"]
    duration: float = Field(default=1.0, gt=0)
    posture: PostureSpec | None = None


Task = Annotated[
    WalkTask | FootstepsTask | ReachTask | CarryTask | PlaceTask | ClipTask | StandTask,
    Field(discriminator="type"),
]


class Scenario(_Strict):
    name: str
    robot: str = "g1"
    terrain: TerrainSpec
    objects: tuple[ObjectSpec, ...] = ()
    start: Vec3 = (0.0, 0.0, 0.0)
    tasks: tuple[Task, ...] = ()
    # Folder of the YAML file: relative paths (heightfields, clips) resolve against it.
    base_dir: Path = Field(default=Path("."), exclude=True)

    @model_validator(mode="after")
    def _references(self) -> Scenario:
        names = [o.name for o in self.objects]
        if len(set(names)) != len(names):
            raise ValueError(f"object names must be unique, got {names}")
        for i, t in enumerate(self.tasks):
            obj = getattr(t, "object", None)
            if obj is not None and obj not in names:
                raise ValueError(f"tasks[{i}].object: unknown object '{obj}' (objects: {names})")
        x0, y0 = self.terrain.origin
        sx, sy = self.terrain.size
        if not (x0 <= self.start[0] <= x0 + sx and y0 <= self.start[1] <= y0 + sy):
            raise ValueError(f"start {self.start[:2]} lies outside the terrain map")
        return self

    def object(self, name: str) -> ObjectSpec:
        for o in self.objects:
            if o.name == name:
                return o
        raise KeyError(name)

    def resolve(self, relative: str) -> Path:
        """A path from the scenario file resolved against the file's folder."""
        p = Path(relative)
        return p if p.is_absolute() else self.base_dir / p


def parse_scenario(data: object, *, source: Path = Path("<memory>")) -> Scenario:
    """Validate a decoded YAML document; raises ScenarioError naming `source`."""
    if not isinstance(data, dict):
        raise ScenarioError(f"{source}: expected a mapping at the top level, got {type(data).__name__}")
    try:
        scen = Scenario.model_validate({**data, "base_dir": source.parent})
    except ValidationError as e:
        raise ScenarioError(format_validation_error(str(source), "scenario", e)) from None
    for i, f in enumerate(scen.terrain.features):
        if isinstance(f, HeightfieldFeature) and not scen.resolve(f.file).is_file():
            raise ScenarioError(f"{source}: terrain.features.{i}.file: no such file {scen.resolve(f.file)}")
    for i, t in enumerate(scen.tasks):
        clip = getattr(t, "clip", None)
        if clip is not None and clip.file is not None and not scen.resolve(clip.file).is_file():
            raise ScenarioError(f"{source}: tasks.{i}.clip.file: no such file {scen.resolve(clip.file)}")
    return scen


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario YAML file."""
    path = Path(path)
    data = read_yaml_mapping(path, "scenario", ScenarioError)
    return parse_scenario(data, source=path)


def dump_scenario(scen: Scenario, path: str | Path) -> None:
    """Write a scenario back to YAML (lists, not tuples; no base_dir)."""
    data = scen.model_dump(mode="json", exclude_none=True)
    Path(path).write_text(yaml.safe_dump(data, sort_keys=False, default_flow_style=None))
