"""Robot configuration: the typed form of ``strider_plan/robots/<name>.yaml``.

A robot is data: URDF source, joint groups, foot/hand/torso/IMU frames, sole geometry, nominal
posture ``q0``, PD gains, action scale, foothold-filter and step-model defaults. The builders in
this package turn it into Pinocchio, placo and MuJoCo models; nothing else names robot joints.

Joint order conventions (used by every array indexed "by joint" in the project):

* ``cfg.lower_joints`` = legs + waist: the lower-body policy's action order;
* ``cfg.upper_joints`` = arms: the upper-body policy's action order;
* ``cfg.joints`` = lower + upper: the order of every 29-vector (``q0``, ``kp``, ``kd``, ...).
"""

from __future__ import annotations

import fnmatch
import importlib.metadata
import sysconfig
from collections.abc import Mapping
from functools import cached_property
from pathlib import Path
from typing import Any, Literal

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from ..validation import load_yaml_model

__all__ = [
    "RobotConfigError",
    "PackageFile",
    "FrameConfig",
    "FootConfig",
    "SoleConfig",
    "FeetConfig",
    "HandsConfig",
    "BaseConfig",
    "JointGroups",
    "Gains",
    "FilterConfig",
    "StepModelConfig",
    "MujocoConfig",
    "RobotConfig",
    "SIDES",
    "load_robot_config",
    "packaged_robot_names",
]

ROBOTS_DIR = Path(__file__).resolve().parent
SIDES: tuple[str, str] = ("left", "right")

Vec3 = tuple[float, float, float]


class RobotConfigError(ValueError):
    """A robot config is invalid: the message names the file, the field path and the problem."""


class _Model(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


# --------------------------------------------------------------------------- sources


def _share_dirs() -> list[Path]:
    """Candidate ``cmeel.prefix/share`` directories of the running interpreter."""
    dirs: list[Path] = []
    for key in ("purelib", "platlib"):
        p = Path(sysconfig.get_paths()[key]) / "cmeel.prefix" / "share"
        if p not in dirs:
            dirs.append(p)
    return dirs


class PackageFile(_Model):
    """A file shipped inside an installed (cmeel) package: ``<site>/cmeel.prefix/share/<package>/<path>``."""

    package: str
    path: str

    def package_root(self) -> Path:
        """Directory ``cmeel.prefix/share/<package>`` of the installed distribution."""
        return resolve_package_share(self.package)

    def resolve(self) -> Path:
        """Absolute path of the file; :class:`FileNotFoundError` with a hint if missing."""
        p = self.package_root() / self.path
        if not p.is_file():
            raise FileNotFoundError(f"{self.path!r} not found in package {self.package!r} (looked at {p}); is `{self.package}` installed at the pinned version?")
        return p


def resolve_package_share(package: str) -> Path:
    """``cmeel.prefix/share/<package>`` of an installed distribution (no download, ever)."""
    tried: list[Path] = []
    try:
        dist = importlib.metadata.distribution(package)
        p = Path(str(dist.locate_file(f"cmeel.prefix/share/{package}")))
        if p.is_dir():
            return p
        tried.append(p)
    except importlib.metadata.PackageNotFoundError:
        pass
    for share in _share_dirs():
        p = share / package
        if p.is_dir():
            return p
        tried.append(p)
    raise FileNotFoundError(f"package {package!r} is not installed in this environment (looked in {', '.join(str(t) for t in tried)}); install it with `pip install {package}`")


# --------------------------------------------------------------------------- frames


class FrameConfig(_Model):
    """A frame rigidly attached to a URDF link: ``T_link_frame = (rpy, offset)``."""

    link: str
    offset: Vec3 = (0.0, 0.0, 0.0)
    rpy: Vec3 = (0.0, 0.0, 0.0)


class FootConfig(_Model):
    """Foot frame: the ``link`` origin moved by ``sole_offset`` (link frame) onto the sole plane."""

    link: str
    sole_offset: Vec3

    def frame(self) -> FrameConfig:
        return FrameConfig(link=self.link, offset=self.sole_offset)


class FootCollision(_Model):
    """How MuJoCo collides a foot: one thin ``box`` spanning the sole, or ``spheres`` at the contact points."""

    shape: Literal["box", "spheres"] = "box"
    thickness: float = Field(0.02, gt=0.0, description="box height above the sole plane (m)")
    sphere_radius: float = Field(0.005, gt=0.0, description="sphere radius, bottoms on the sole plane (m)")


class SoleConfig(_Model):
    """Sole rectangle in the foot frame: x in [-l_r, l_f], y in [-w, w]; contact points on the sole plane."""

    l_r: float = Field(gt=0.0)
    l_f: float = Field(gt=0.0)
    w: float = Field(gt=0.0)
    contact_points: list[Vec3] = Field(min_length=3)
    collision: FootCollision = FootCollision()

    @field_validator("contact_points")
    @classmethod
    def _on_sole_plane(cls, pts: list[Vec3]) -> list[Vec3]:
        for p in pts:
            if abs(p[2]) > 1e-9:
                raise ValueError(f"contact point {list(p)} must lie on the sole plane (z = 0 in the foot frame)")
        return pts


class FeetConfig(_Model):
    left: FootConfig
    right: FootConfig
    sole: SoleConfig

    def side(self, side: str) -> FootConfig:
        return getattr(self, side)


class HandsConfig(_Model):
    left: FrameConfig
    right: FrameConfig

    def side(self, side: str) -> FrameConfig:
        return getattr(self, side)


class BaseConfig(_Model):
    """Floating base: the URDF root link (gets the free joint) and the MuJoCo free-joint name."""

    link: str
    free_joint: str = "floating_base"


# --------------------------------------------------------------------------- joints and gains


class JointGroups(_Model):
    legs: list[str] = Field(min_length=1)
    waist: list[str] = Field(default_factory=list)
    arms: list[str] = Field(default_factory=list)


class Gains(_Model):
    kp: float = Field(gt=0.0)
    kd: float = Field(ge=0.0)


class FilterConfig(_Model):
    """Foothold-filter defaults (docs/footholds.md); read by ``strider_plan.footholds``."""

    eps: float = Field(gt=0.0, description="C1/C2 height tolerance (m)")
    z_max: float = Field(gt=0.0, description="C3 reachability bound |mean h - h_stance| (m)")
    kappa: float = Field(ge=1.0, description="sole-envelope inflation")
    c2: Literal["planar", "paper"] = Field("planar", description="C2 variant: planar (default) or paper (twist-only eq. 4)")
    samples: Literal[3, 5, 7] = Field(3, description="patch samples per axis (3 = the paper's 3x3)")


class StepModelConfig(_Model):
    """Kinematic limits of one step, for the footstep planner (foot-frame quantities)."""

    max_forward: float = Field(gt=0.0, description="swing-foot advance ahead of the stance foot (m)")
    max_backward: float = Field(ge=0.0, description="swing-foot retreat behind the stance foot (m)")
    lateral_min: float = Field(gt=0.0, description="min |y| between the feet in the stance-foot frame (m)")
    lateral_max: float = Field(gt=0.0, description="max |y| between the feet in the stance-foot frame (m)")
    max_yaw: float = Field(gt=0.0, description="max |yaw change| per step (rad)")
    step_up: float = Field(ge=0.0, description="max rise of the swing foot (m)")
    step_down: float = Field(ge=0.0, description="max drop of the swing foot (m)")
    swing_clearance: float = Field(gt=0.0, description="swing apex height h_clear (m)")
    reach_shape: Literal["box", "ellipse"] = Field(
        "box",
        description="horizontal reach limit: 'box' (x and y bounds alone) or 'ellipse' (outer corners rounded: "
        "beyond the nominal stance width, (x/max_forward)^2 + ((|y|-w)/(lateral_max-w))^2 <= 1; max_backward behind)",
    )
    forward_at_max_rise: float | None = Field(
        None,
        gt=0.0,
        description="forward reach at |dz| = step_up / step_down (m): the forward limit falls linearly "
        "from max_forward at dz = 0 to this (the swing leg must clear the riser, the stance knee lift the body); "
        "None: no fall-off",
    )
    comfort_forward: float | None = Field(
        None, gt=0.0, description="comfortable forward step length (m): the footstep search charges SearchParams.w_long per metre beyond it (a cost, not a limit); None: no comfort cost"
    )
    max_swing_rise: float | None = Field(
        None, gt=0.0, description="largest rise / drop of the swing foot's own path, lift-off to touch-down (m): stairs whose two risers exceed it are climbed step-to; None: no limit"
    )
    high_step_rise: float = Field(0.08, gt=0.0, description="swing rise / drop (m) from which a step takes high_step_duration")
    high_step_duration: float | None = Field(None, gt=0.0, description="duration (s) of a step whose swing foot rises / drops >= high_step_rise; None: step_duration")
    max_high_stride: float | None = Field(
        None,
        gt=0.0,
        description="largest horizontal travel (m) of a swing whose foot rises / drops >= high_step_rise "
        "(lift-off to touch-down): such steps go step-to instead of past the other foot; None: no limit",
    )
    max_down_stride: float | None = Field(
        None,
        gt=0.0,
        description="largest horizontal travel (m) of a swing whose foot drops >= high_step_rise: a long step down passes the edge with its heel low; None: max_high_stride",
    )

    @model_validator(mode="after")
    def _lateral_order(self) -> StepModelConfig:
        if self.lateral_min >= self.lateral_max:
            raise ValueError(f"lateral_min ({self.lateral_min}) must be < lateral_max ({self.lateral_max})")
        for name in ("forward_at_max_rise", "comfort_forward"):
            v = getattr(self, name)
            if v is not None and v > self.max_forward:
                raise ValueError(f"{name} ({v}) must be <= max_forward ({self.max_forward})")
        return self


class CollisionMasks(_Model):
    """MuJoCo contype/conaffinity of robot collision geoms. Terrain and objects use MuJoCo's 1/1.

    With the defaults (contype 2, conaffinity 1) robot geoms collide with terrain and objects
    but never with each other.
    """

    contype: int = Field(2, ge=0)
    conaffinity: int = Field(1, ge=0)


class MujocoConfig(_Model):
    timestep: float = Field(0.002, gt=0.0)
    integrator: Literal["Euler", "implicit", "implicitfast", "RK4"] = "implicitfast"
    collision: CollisionMasks = CollisionMasks()
    friction: Vec3 = (1.0, 0.005, 0.0001)
    floor_size: float = Field(50.0, gt=0.0, description="half-size of the optional floor plane (m)")


# --------------------------------------------------------------------------- robot


class RobotConfig(_Model):
    """One robot. Build models with ``strider_plan.robots.build_pinocchio / build_placo / build_mjmodel``."""

    name: str
    urdf: PackageFile
    base: BaseConfig
    torso: FrameConfig
    imu: FrameConfig
    groups: JointGroups
    feet: FeetConfig
    hands: HandsConfig
    q0: dict[str, float]
    pelvis_height: float = Field(gt=0.0, description="pelvis height above flat soles at q0, level pelvis (m)")
    pd: dict[str, Gains] = Field(description="kp/kd by group name, joint name or glob over joint names; later entries override")
    armature: dict[str, float] = Field(default_factory=dict, description="reflected rotor inertia (kg m^2), same keys as pd; default 0")
    action_scale: float = Field(gt=0.0)
    filter: FilterConfig
    step_model: StepModelConfig
    mujoco: MujocoConfig = MujocoConfig()

    # ---- joint orders

    @property
    def lower_joints(self) -> list[str]:
        """Legs then waist: the lower-body action order (15 for G1)."""
        return [*self.groups.legs, *self.groups.waist]

    @property
    def upper_joints(self) -> list[str]:
        """Arms: the upper-body action order (14 for G1)."""
        return list(self.groups.arms)

    @property
    def joints(self) -> list[str]:
        """All actuated joints, lower then upper: the order of every per-joint vector."""
        return [*self.lower_joints, *self.upper_joints]

    @property
    def nj(self) -> int:
        return len(self.groups.legs) + len(self.groups.waist) + len(self.groups.arms)

    def joint_index(self, names: list[str] | None = None) -> np.ndarray:
        """Indices into :attr:`joints` of ``names`` (e.g. ``cfg.joint_index(cfg.upper_joints)``)."""
        pos = {j: i for i, j in enumerate(self.joints)}
        return np.array([pos[n] for n in (names if names is not None else self.joints)], dtype=int)

    # ---- vectors in joint order

    @property
    def q0_vector(self) -> np.ndarray:
        """Nominal posture in :attr:`joints` order."""
        return np.array([self.q0[j] for j in self.joints])

    def _resolve(self, table: Mapping[str, Any], what: str) -> dict[str, Any]:
        groups = {"legs": self.groups.legs, "waist": self.groups.waist, "arms": self.groups.arms}
        out: dict[str, Any] = {}
        for key, val in table.items():
            if key in groups:
                names = groups[key]
            else:
                names = [key] if key in self.joints else fnmatch.filter(self.joints, key)
            if not names:
                raise ValueError(f"{what} key {key!r} is neither a group ({', '.join(groups)}) nor matches a joint")
            for n in names:
                out[n] = val
        return out

    @cached_property
    def joint_gains(self) -> dict[str, Gains]:
        """Resolved kp/kd per joint name."""
        return self._resolve(self.pd, "pd")

    @property
    def kp(self) -> np.ndarray:
        """Proportional gains in :attr:`joints` order."""
        return np.array([self.joint_gains[j].kp for j in self.joints])

    @property
    def kd(self) -> np.ndarray:
        """Derivative gains in :attr:`joints` order."""
        return np.array([self.joint_gains[j].kd for j in self.joints])

    @property
    def armature_vector(self) -> np.ndarray:
        """Reflected rotor inertia in :attr:`joints` order (0 where unset)."""
        arm = self._resolve(self.armature, "armature")
        return np.array([float(arm.get(j, 0.0)) for j in self.joints])

    def with_gains(self, overrides: Mapping[str, Gains | Mapping[str, float]]) -> RobotConfig:
        """Copy with extra pd entries (group, joint or glob -> {kp, kd}) applied after the existing ones.

        A partial entry (only ``kp`` or only ``kd``) keeps the other gain of each matched joint.
        """
        pd = {k: v.model_dump() for k, v in self.pd.items()}
        current = {j: g.model_dump() for j, g in self.joint_gains.items()}
        for key, g in overrides.items():
            vals = g.model_dump() if isinstance(g, Gains) else dict(g)
            for name in self._resolve({key: None}, "pd"):
                current[name] = {**current[name], **vals}
                pd.pop(name, None)
                pd[name] = current[name]
        return RobotConfig.model_validate({**self.model_dump(), "pd": pd})

    # ---- frames

    def operational_frames(self) -> dict[str, FrameConfig]:
        """The frames every model builder adds: ``left_foot``, ``right_foot`` (sole frames),
        ``left_hand``, ``right_hand``, ``trunk`` (torso) and ``imu``."""
        frames = {f"{s}_foot": self.feet.side(s).frame() for s in SIDES}
        frames.update({f"{s}_hand": self.hands.side(s) for s in SIDES})
        frames["trunk"] = self.torso
        frames["imu"] = self.imu
        return frames

    # ---- validation

    @model_validator(mode="after")
    def _check(self) -> RobotConfig:
        joints = self.joints
        dup = sorted({j for j in joints if joints.count(j) > 1})
        if dup:
            raise ValueError(f"joints listed twice in groups: {dup}")
        missing = [j for j in joints if j not in self.q0]
        if missing:
            raise ValueError(f"q0 lacks joints {missing}")
        extra = [j for j in self.q0 if j not in joints]
        if extra:
            raise ValueError(f"q0 names joints that are in no group: {extra}")
        gains = self._resolve(self.pd, "pd")
        ungained = [j for j in joints if j not in gains]
        if ungained:
            raise ValueError(f"pd gives no gains for joints {ungained}")
        self._resolve(self.armature, "armature")
        return self


# --------------------------------------------------------------------------- loading


def packaged_robot_names() -> list[str]:
    """Names of the robot configs shipped with the package (``robots/<name>.yaml``)."""
    return sorted(p.stem for p in ROBOTS_DIR.glob("*.yaml"))


def load_robot_config(name_or_path: str | Path = "g1") -> RobotConfig:
    """Load a robot config by packaged name (``"g1"``) or from a YAML file path.

    Raises :class:`RobotConfigError` naming the file, the field path and what was expected.
    """
    s = str(name_or_path)
    if isinstance(name_or_path, Path) or s.endswith((".yaml", ".yml")) or "/" in s:
        path = Path(s).expanduser()
    else:
        path = ROBOTS_DIR / f"{s}.yaml"
        if not path.is_file():
            raise RobotConfigError(f"unknown robot {s!r}: packaged robots are {packaged_robot_names()}; or pass a YAML path")
    if not path.is_file():
        raise RobotConfigError(f"{path}: robot config file not found")
    return load_yaml_model(path, RobotConfig, "robot config", RobotConfigError)
