"""Upper-body motion clips: torso-frame hand poses over time, with optional posture commands.

Clip file format (``.npz``, written by :meth:`Clip.save`, read by :func:`load_clip`):

==============  ==========  ====================================================================
key             shape       meaning
==============  ==========  ====================================================================
``format``      ()          the string ``"strider_clip"``
``version``     ()          format version, 1
``robot``       ()          robot config name the poses were made for (e.g. ``"g1"``)
``t``           (T,)        sample times (s), strictly increasing, starting at 0
``left_pos``    (T, 3)      left hand (wrist flange) position in the torso frame (m)
``left_quat``   (T, 4)      left hand orientation in the torso frame, quaternion **wxyz**
``right_pos``   (T, 3)      right hand, likewise
``right_quat``  (T, 4)      right hand, likewise
``posture``     (T, 4)      optional: posture command (h, r, p, ψ) per sample; NaN = no command
                            for that channel (the task's posture holds)
==============  ==========  ====================================================================

The torso frame is the robot config's ``torso`` frame (``trunk`` in the models). The paper
retargets AMASS through FK; :func:`clip_from_joint_trajectory` converts any joint trajectory the
same way (Pinocchio FK). Procedural clips (:func:`procedural_clip`: ``bullet_dodge``,
``reach_return``, ``wave``) are hand *position* paths around the nominal (q0) hand poses, made
feasible by solving them through the whole-body IK and converting the joint result by FK, so
every pose in them is reachable by construction.

Sampling interpolates positions linearly and orientations along the geodesic; a clip loops when
sampled past its end (``loop=True``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import pinocchio as pin

from ..frames import mat_to_quat_wxyz, quat_to_mat
from ..robots import SIDES, RobotConfig, build_pinocchio, load_robot_config, pin_q

__all__ = [
    "CLIP_FORMAT",
    "ClipError",
    "Clip",
    "ClipSample",
    "ProceduralParams",
    "load_clip",
    "clip_from_joint_trajectory",
    "procedural_clip",
    "PROCEDURAL_CLIPS",
]

CLIP_FORMAT = "strider_clip"
CLIP_VERSION = 1
PROCEDURAL_CLIPS = ("bullet_dodge", "reach_return", "wave")


class ClipError(ValueError):
    """A clip file that cannot be used; the message names the file and the key."""


@dataclass(frozen=True)
class ClipSample:
    """One instant of a clip: torso-frame hand poses (4x4) and the posture command (NaN = none)."""

    hands: dict[str, np.ndarray]
    posture: np.ndarray


@dataclass
class Clip:
    name: str
    robot: str
    t: np.ndarray
    pos: dict[str, np.ndarray]
    rot: dict[str, np.ndarray]  # (T, 3, 3)
    posture: np.ndarray | None = None

    def __post_init__(self) -> None:
        n = len(self.t)
        if n < 1 or np.any(np.diff(self.t) <= 0) or abs(self.t[0]) > 1e-9:
            raise ClipError(f"clip {self.name!r}: t must start at 0 and increase strictly")
        for s in SIDES:
            if self.pos[s].shape != (n, 3) or self.rot[s].shape != (n, 3, 3):
                raise ClipError(f"clip {self.name!r}: {s} hand arrays must have {n} samples")
        if self.posture is not None and self.posture.shape != (n, 4):
            raise ClipError(f"clip {self.name!r}: posture must be ({n}, 4)")

    @property
    def duration(self) -> float:
        return float(self.t[-1])

    def sample(self, time: float, loop: bool = True) -> ClipSample:
        """Hand poses and posture at ``time`` (s); loops past the end when ``loop``, else holds."""
        T = self.duration
        if T <= 0:
            i, s = 0, 0.0
        else:
            tt = time % T if loop and time > T else min(max(time, 0.0), T)
            i = int(np.clip(np.searchsorted(self.t, tt, side="right") - 1, 0, len(self.t) - 2))
            s = float((tt - self.t[i]) / (self.t[i + 1] - self.t[i]))
        hands = {}
        for side in SIDES:
            if len(self.t) == 1:
                p, R = self.pos[side][0], self.rot[side][0]
            else:
                p = (1 - s) * self.pos[side][i] + s * self.pos[side][i + 1]
                R0, R1 = self.rot[side][i], self.rot[side][i + 1]
                R = R0 @ pin.exp3(s * pin.log3(R0.T @ R1))
            H = np.eye(4)
            H[:3, :3], H[:3, 3] = R, p
            hands[side] = H
        if self.posture is None:
            post = np.full(4, np.nan)
        elif len(self.t) == 1:
            post = self.posture[0].copy()
        else:
            post = (1 - s) * self.posture[i] + s * self.posture[i + 1]
        return ClipSample(hands, post)

    def save(self, path: str | Path) -> None:
        data = {
            "format": np.array(CLIP_FORMAT),
            "version": np.array(CLIP_VERSION),
            "robot": np.array(self.robot),
            "t": self.t,
        }
        for s in SIDES:
            data[f"{s}_pos"] = self.pos[s]
            data[f"{s}_quat"] = mat_to_quat_wxyz(self.rot[s])
        if self.posture is not None:
            data["posture"] = self.posture
        np.savez(Path(path), **data)


def load_clip(path: str | Path) -> Clip:
    """Read a clip ``.npz`` (format above); :class:`ClipError` names the file and the bad key."""
    path = Path(path)
    try:
        z = np.load(path, allow_pickle=False)
    except (OSError, ValueError) as e:
        raise ClipError(f"{path}: cannot read clip ({e})") from None
    need = ["format", "t", *(f"{s}_{k}" for s in SIDES for k in ("pos", "quat"))]
    missing = [k for k in need if k not in z.files]
    if missing:
        raise ClipError(f"{path}: missing keys {missing} (expected {need} and optional 'posture')")
    if str(z["format"]) != CLIP_FORMAT:
        raise ClipError(f"{path}: 'format' is {str(z['format'])!r}, expected {CLIP_FORMAT!r}")
    t = np.asarray(z["t"], dtype=float)
    pos, rot = {}, {}
    for s in SIDES:
        p, q = np.asarray(z[f"{s}_pos"], float), np.asarray(z[f"{s}_quat"], float)
        if p.shape != (len(t), 3):
            raise ClipError(f"{path}: '{s}_pos' has shape {p.shape}, expected ({len(t)}, 3)")
        if q.shape != (len(t), 4):
            raise ClipError(f"{path}: '{s}_quat' has shape {q.shape}, expected ({len(t)}, 4) wxyz")
        pos[s], rot[s] = p, quat_to_mat(q)
    post = np.asarray(z["posture"], float) if "posture" in z.files else None
    robot = str(z["robot"]) if "robot" in z.files else ""
    try:
        return Clip(path.stem, robot, t, pos, rot, post)
    except ClipError as e:
        raise ClipError(f"{path}: {e}") from None


def clip_from_joint_trajectory(
    cfg: RobotConfig,
    t: np.ndarray,
    joints: np.ndarray,
    names: Sequence[str] | None = None,
    *,
    posture: np.ndarray | None = None,
    name: str = "converted",
    model: pin.Model | None = None,
) -> Clip:
    """Torso-frame hand poses of a joint trajectory by Pinocchio FK (the AMASS-retargeting path).

    ``joints`` is (T, n) in ``names`` order (default ``cfg.joints``); joints not named stay at q0.
    The base pose does not matter: hands are expressed in the torso frame.
    """
    model = build_pinocchio(cfg) if model is None else model
    data = model.createData()
    names = list(cfg.joints if names is None else names)
    unknown = [n for n in names if n not in cfg.joints]
    if unknown:
        raise ValueError(f"unknown joints {unknown}")
    joints = np.asarray(joints, dtype=float)
    if joints.ndim != 2 or joints.shape != (len(t), len(names)):
        raise ValueError(f"joints must be ({len(t)}, {len(names)}), got {joints.shape}")
    base = cfg.q0_vector
    sel = [cfg.joints.index(n) for n in names]
    fid = {f: model.getFrameId(f) for f in ("trunk", "left_hand", "right_hand")}
    pos = {s: np.empty((len(t), 3)) for s in SIDES}
    rot = {s: np.empty((len(t), 3, 3)) for s in SIDES}
    for k in range(len(t)):
        vec = base.copy()
        vec[sel] = joints[k]
        pin.framesForwardKinematics(model, data, pin_q(cfg, model, vec))
        T_t = data.oMf[fid["trunk"]]
        for s in SIDES:
            rel = T_t.actInv(data.oMf[fid[f"{s}_hand"]])
            pos[s][k], rot[s][k] = rel.translation, rel.rotation
    return Clip(name, cfg.name, np.asarray(t, dtype=float) - float(t[0]), pos, rot, posture)


# --------------------------------------------------------------------------- procedural clips


@dataclass(frozen=True)
class ProceduralParams:
    """Shapes of the procedural clips (torso-frame offsets from the q0 hand poses, m / rad / s)."""

    rate: float = 50.0
    #: reach_return: both hands out and back along this offset.
    reach_offset: tuple[float, float, float] = (0.22, 0.0, 0.18)
    reach_duration: float = 3.0
    #: wave: right hand raised by this offset, then swung laterally.
    wave_raise: tuple[float, float, float] = (0.10, -0.08, 0.38)
    wave_amplitude: float = 0.08
    wave_frequency: float = 1.2
    wave_duration: float = 4.0
    #: bullet_dodge: arms swing wide (amplitudes per axis) while the torso leans (posture).
    dodge_swing: tuple[float, float, float] = (0.12, 0.12, 0.20)
    dodge_period: float = 1.5
    dodge_roll: float = 0.20
    dodge_pitch: float = 0.15
    dodge_yaw: float = 0.45
    dodge_duration: float = 3.0


def _paths(name: str, p: ProceduralParams) -> tuple[np.ndarray, dict[str, np.ndarray], np.ndarray | None]:
    """Time, per-hand position offsets (T, 3) and the posture command of a procedural clip."""
    if name == "reach_return":
        t = np.arange(0.0, p.reach_duration + 1e-9, 1.0 / p.rate)
        s = np.sin(np.pi * t / p.reach_duration) ** 2
        off = np.outer(s, p.reach_offset)
        return t, {"left": off, "right": off.copy()}, None
    if name == "wave":
        t = np.arange(0.0, p.wave_duration + 1e-9, 1.0 / p.rate)
        ramp = np.clip(np.minimum(t, p.wave_duration - t) / 0.6, 0.0, 1.0)
        ramp = ramp * ramp * (3 - 2 * ramp)
        raise_ = np.outer(ramp, p.wave_raise)
        raise_[:, 1] += ramp * p.wave_amplitude * np.sin(2 * np.pi * p.wave_frequency * t)
        return t, {"left": np.zeros_like(raise_), "right": raise_}, None
    if name == "bullet_dodge":
        t = np.arange(0.0, p.dodge_duration + 1e-9, 1.0 / p.rate)
        w = 2 * np.pi * t / p.dodge_period
        ramp = np.clip(np.minimum(t, p.dodge_duration - t) / 0.4, 0.0, 1.0)
        ax, ay, az = p.dodge_swing

        def swing(phase: np.ndarray, out: float) -> np.ndarray:
            # forward/back, outward (out = +1 left, -1 right) and up, in anti-phase between arms
            return np.stack([ax * np.sin(phase), out * ay * (1 - np.cos(phase)) / 2, az * np.sin(phase / 2) ** 2], axis=1)

        left = swing(w, 1.0) * ramp[:, None]
        right = swing(w + np.pi, -1.0) * ramp[:, None]
        posture = np.stack(
            [np.full_like(t, np.nan), p.dodge_roll * np.sin(w) * ramp, p.dodge_pitch * np.sin(w / 2) ** 2 * ramp, p.dodge_yaw * np.sin(w) * ramp],
            axis=1,
        )
        return t, {"left": left, "right": right}, posture
    raise ValueError(f"unknown procedural clip {name!r}; known: {list(PROCEDURAL_CLIPS)}")


def procedural_clip(name: str, cfg: RobotConfig | str = "g1", params: ProceduralParams = ProceduralParams()) -> Clip:
    """A procedural clip, made feasible through the whole-body IK then converted by FK (cached)."""
    cfg_name = cfg if isinstance(cfg, str) else cfg.name
    return _procedural_cached(name, cfg_name, params)


@lru_cache(maxsize=16)
def _procedural_cached(name: str, cfg_name: str, params: ProceduralParams) -> Clip:
    from ..wbik.solver import HandTarget, IKTargets, WholeBodyIK  # the IK imports placo: on demand

    cfg = load_robot_config(cfg_name)
    t, offsets, posture = _paths(name, params)
    ik = WholeBodyIK(cfg)
    feet = {s: ik.frame(f"{s}_foot") for s in SIDES}
    T_t = ik.frame("trunk")
    nominal = {s: np.linalg.inv(T_t) @ ik.frame(f"{s}_hand") for s in SIDES}
    joints = np.empty((len(t), cfg.nj))
    for k in range(len(t)):
        hands = {}
        for s in SIDES:
            H = nominal[s].copy()
            H[:3, 3] = H[:3, 3] + offsets[s][k]
            hands[s] = HandTarget(H, "torso")
        # position-led: orientation follows what the wrist can do (weights of IKParams), then FK
        res = ik.solve(IKTargets(feet["left"], feet["right"], hands=hands), max_iterations=40)
        joints[k] = res.joints
    upper = cfg.upper_joints
    idx = cfg.joint_index(upper)
    return clip_from_joint_trajectory(cfg, t, joints[:, idx], upper, posture=posture, name=name)
