"""Whole-body IK on placo: feet, CoM support, posture (h, r, p, ψ), hands, joint limits.

One :class:`WholeBodyIK` wraps a ``placo.KinematicsSolver`` on the robot of a config
(``strider_plan.robots.build_placo``). A call to :meth:`WholeBodyIK.solve` takes
:class:`IKTargets` and iterates placo's QP step from the current configuration (warm start) until
the step is below ``IKParams.step_tol`` or ``max_iterations``; it returns an :class:`IKResult`
with the configuration, every task's residual measured by FK afterwards and a feasibility verdict.

Posture conventions (docs/command.md):

* ``h``: pelvis origin height above the *support* foot's sole (``IKTargets.support``);
* ``roll``, ``pitch``: torso (``trunk`` frame) roll/pitch in its gravity-aligned heading frame;
* ``yaw``: torso yaw relative to the pelvis yaw.

The targets are expressed to placo as: a pelvis z position task, a torso orientation task toward
``Rz(heading + yaw) Ry(pitch) Rx(roll)`` and a soft level-pelvis task toward ``Rz(heading)``.

Tasks and their roles (weights in :class:`IKWeights`):

* feet: ``hard`` equality (the stance foot stays, the swing foot is at its target), or soft with
  ``IKWeights.foot`` when ``IKParams.hard_feet`` is off;
* CoM: inside the support polygon (convex hull of the supporting soles shrunk by
  ``IKParams.com_margin``), a soft inequality so a warm start outside it does not make the QP
  infeasible; the verdict checks it;
* hands: a pose in the world or in the torso frame, or held near q0 by the joint regularisation;
* joint limits: hard (placo), velocity limits as a per-iteration trust region (``IKParams.dt``);
* regularisation to q0, a knee bias (``IKParams.knee_min``: the knees' lower limit is raised so
  the legs stay off the straight-knee singularity) and a damping term on the step.

The weights put hands and feet far above posture: posture is what gives way when a hand target
is hard to reach, and the reached posture is the one to command (posture "clamped to reach").
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np
import placo

from ..frames import geodesic_angle, mat_from_rpy, rot_z, rpy_from_mat, wrap_angle, yaw_of_mat
from ..polygon import convex_hull
from ..robots import SIDES, RobotConfig, pin_joint_q_idx, pin_q0
from ..robots.urdf import UrdfInfo, cached_urdf_path, urdf_tree_with_frames

Side = Literal["left", "right"]
Support = Literal["left", "right", "both"]
HandFrame = Literal["world", "torso"]

__all__ = [
    "Posture",
    "PostureLimits",
    "HandTarget",
    "IKTargets",
    "IKWeights",
    "IKParams",
    "Residual",
    "IKResult",
    "WholeBodyIK",
    "pose",
    "support_polygon",
    "measure_posture",
]


def pose(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    """4x4 homogeneous transform from a rotation and a translation."""
    T = np.eye(4)
    T[:3, :3] = R
    T[:3, 3] = p
    return T


@dataclass(frozen=True)
class Posture:
    """Posture command (h, r, p, ψ): channels 3-6 of the 15-D command."""

    height: float
    roll: float = 0.0
    pitch: float = 0.0
    yaw: float = 0.0

    def as_array(self) -> np.ndarray:
        return np.array([self.height, self.roll, self.pitch, self.yaw])

    @classmethod
    def from_array(cls, a: np.ndarray) -> Posture:
        return cls(*(float(v) for v in a))


@dataclass(frozen=True)
class PostureLimits:
    """The posture command range the lower policy accepts; IK posture outside it is infeasible.

    Defaults: height from 0.45 m (the lower-body experts clamp commanded heights below it,
    ``experts.config`` ``min_height``: their deepest balanced squat; the simulator's fall line is
    0.35 m) to 0.80 m (above the standing height), torso roll ±0.4, pitch −0.3..0.9 (forward
    bend), relative yaw ±0.8 rad.
    """

    height: tuple[float, float] = (0.45, 0.80)
    roll: tuple[float, float] = (-0.4, 0.4)
    pitch: tuple[float, float] = (-0.3, 0.9)
    yaw: tuple[float, float] = (-0.8, 0.8)
    #: Slack before a reached posture counts as out of range (m / rad).
    tol: float = 0.005

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = zip(self.height, self.roll, self.pitch, self.yaw)
        return np.array(lo), np.array(hi)

    def clamp(self, p: Posture) -> Posture:
        lo, hi = self.bounds()
        return Posture.from_array(np.clip(p.as_array(), lo, hi))

    def violation(self, p: Posture) -> np.ndarray:
        """Per channel excess beyond the range (0 inside)."""
        lo, hi = self.bounds()
        a = p.as_array()
        return np.maximum(0.0, np.maximum(lo - a, a - hi))


@dataclass(frozen=True)
class HandTarget:
    """A hand (wrist flange) pose target ``T`` (4x4) in the world or in the torso (``trunk``) frame."""

    T: np.ndarray
    frame: HandFrame = "world"


@dataclass
class IKTargets:
    """What one IK solve should reach. Foot poses are world 4x4 transforms of the foot (sole) frames."""

    left_foot: np.ndarray
    right_foot: np.ndarray
    #: Feet in contact: the CoM polygon's soles. The height reference is ``height_ref``.
    support: Support = "both"
    posture: Posture | None = None
    #: Foot whose sole the height ``posture.height`` is measured from (default: the lower support foot).
    height_ref: Side | None = None
    #: Pelvis heading (world yaw); default: the mean yaw of the two feet.
    heading: float | None = None
    hands: dict[str, HandTarget] = field(default_factory=dict)
    #: Optional soft pelvis xy target (world), e.g. while walking.
    pelvis_xy: np.ndarray | None = None
    #: Keep the CoM over the support polygon (off while walking: a gait is not quasi-static).
    com_constraint: bool = True
    #: Optional soft CoM xy target (world), e.g. the support polygon's centroid: where a balancing
    #: lower policy keeps the CoM (see :func:`support_centroid`).
    com_xy: np.ndarray | None = None
    #: Joint regularisation target in ``cfg.joints`` order (default q0): e.g. the planned pose of
    #: a reach, so that what the tasks leave free resolves as planned.
    joint_reference: np.ndarray | None = None
    #: Pelvis orientation target (3x3, world) instead of the level heading frame, e.g. a planned pose's.
    pelvis_R: np.ndarray | None = None
    #: Feet as hard equalities for this solve (None: IKParams.hard_feet). Planning poses use hard
    #: feet so that the plan is exact at its footholds; tracking uses soft feet (no infeasible QP
    #: when a foot target jumps further than one iteration's trust region).
    hard_feet: bool | None = None

    def foot(self, side: str) -> np.ndarray:
        return self.left_foot if side == "left" else self.right_foot


@dataclass(frozen=True)
class IKWeights:
    """Soft-task weights (placo weights the squared task error)."""

    #: Feet, position and orientation (only when IKParams.hard_feet is False).
    foot: float = 1.0e4
    #: Hand position (per m) and orientation (per rad).
    hand_position: float = 1000.0
    hand_orientation: float = 100.0
    #: Pelvis height above the support sole.
    height: float = 30.0
    #: Torso orientation toward Rz(heading + yaw) Ry(pitch) Rx(roll).
    torso: float = 10.0
    #: Level pelvis at the heading.
    pelvis_level: float = 1.0
    #: Pelvis xy (walking).
    pelvis_xy: float = 1.0
    #: CoM inside the support polygon (soft inequality).
    com_polygon: float = 1000.0
    #: CoM xy toward IKTargets.com_xy (soft: a reach may shift the CoM inside the support polygon).
    com_xy: float = 10.0
    #: Regularisation of all joints toward q0.
    posture_reg: float = 1e-2
    #: Damping of the step (Levenberg-Marquardt-like), relative to the task weights above.
    damping: float = 0.3


@dataclass(frozen=True)
class IKParams:
    weights: IKWeights = IKWeights()
    hard_feet: bool = False
    #: Iterations of placo's QP step per solve, at most.
    max_iterations: int = 150
    #: Convergence: largest |Δq| of one iteration (rad or m).
    step_tol: float = 1e-3
    #: Velocity limits × dt bound one iteration's step (trust region), s.
    dt: float = 0.005
    #: Knee bias: smallest knee bend the IK may use (rad), off the straight-leg singularity.
    knee_min: float = 0.15
    #: The support polygon is shrunk by this margin (m) for the CoM constraint.
    com_margin: float = 0.02
    #: Feasibility tolerances of the verdict.
    foot_position_tol: float = 0.005
    foot_orientation_tol: float = np.deg2rad(2.0)
    hand_position_tol: float = 0.01
    hand_orientation_tol: float = np.deg2rad(5.0)
    #: Joint-limit slack counted as a violation (rad).
    joint_limit_tol: float = 1e-3
    #: Posture command range; a second pass clamps to it (see WholeBodyIK.solve).
    posture_limits: PostureLimits = PostureLimits()
    #: Posture weights are multiplied by this in the clamping pass, so posture wins over hands.
    clamp_boost: float = 1000.0

    def with_(self, **changes: object) -> IKParams:
        return replace(self, **changes)


@dataclass(frozen=True)
class Residual:
    """Position (m) and orientation (rad) error of one pose task."""

    position: float
    orientation: float

    def to_json(self) -> dict:
        return {"position_m": self.position, "orientation_deg": float(np.rad2deg(self.orientation))}


@dataclass
class IKResult:
    q: np.ndarray
    #: Joint angles in ``cfg.joints`` order.
    joints: np.ndarray
    #: Pose residuals by task name: left_foot, right_foot, left_hand, right_hand.
    residuals: dict[str, Residual]
    #: Posture reached (h, r, p, ψ) and its error against the requested posture.
    posture: Posture
    posture_error: np.ndarray
    #: Signed distance of the CoM xy inside the (unshrunk) support polygon (m; < 0 outside).
    com_margin: float
    feasible: bool
    reasons: list[str]
    iterations: int
    solve_time_s: float

    @property
    def max_position_residual(self) -> float:
        return max((r.position for r in self.residuals.values()), default=0.0)

    @property
    def max_orientation_residual(self) -> float:
        return max((r.orientation for r in self.residuals.values()), default=0.0)

    def hand_residuals(self) -> dict[str, Residual]:
        return {k: v for k, v in self.residuals.items() if k.endswith("_hand")}


# --------------------------------------------------------------------------- geometry helpers


def support_polygon(cfg: RobotConfig, feet: dict[str, np.ndarray], support: Support) -> np.ndarray:
    """Counter-clockwise convex hull (k, 2) of the sole rectangles of the supporting feet."""
    s = cfg.feet.sole
    corners = np.array([[-s.l_r, -s.w, 0], [s.l_f, -s.w, 0], [s.l_f, s.w, 0], [-s.l_r, s.w, 0]])
    sides = SIDES if support == "both" else (support,)
    pts = np.concatenate([(feet[sd][:3, :3] @ corners.T).T[:, :2] + feet[sd][:2, 3] for sd in sides])
    return convex_hull(pts)


def support_centroid(cfg: RobotConfig, feet: dict[str, np.ndarray], support: Support) -> np.ndarray:
    """Centroid (vertex mean) of the support polygon: the CoM target of a balanced stance."""
    return np.mean(support_polygon(cfg, feet, support), axis=0)


def polygon_margin(poly: np.ndarray, p: np.ndarray) -> float:
    """Signed distance of ``p`` inside a counter-clockwise convex polygon (negative outside)."""
    a = poly
    b = np.roll(poly, -1, axis=0)
    e = b - a
    n = np.stack([-e[:, 1], e[:, 0]], axis=1) / np.linalg.norm(e, axis=1, keepdims=True)  # inward
    return float(np.min(np.sum((p - a) * n, axis=1)))


def measure_posture(T_pelvis: np.ndarray, T_trunk: np.ndarray, sole_z: float) -> Posture:
    """(h, r, p, ψ) of a pelvis/torso pose pair above a sole height (docs/command.md)."""
    rpy = rpy_from_mat(T_trunk[:3, :3])
    yaw_rel = wrap_angle(rpy[2] - yaw_of_mat(T_pelvis[:3, :3]))
    return Posture(float(T_pelvis[2, 3] - sole_z), float(rpy[0]), float(rpy[1]), float(yaw_rel))


# --------------------------------------------------------------------------- solver


def kinematic_placo_robot(cfg: RobotConfig) -> placo.RobotWrapper:
    """placo robot of ``cfg`` without visual or collision geometry (IK needs neither).

    The same derived URDF as ``strider_plan.robots.build_placo`` (operational frames added as
    fixed links) with its ``<visual>``/``<collision>`` elements dropped: placo otherwise parses
    every mesh, which takes seconds, where this loads in milliseconds.
    """
    src = cfg.urdf.resolve()
    UrdfInfo.read(src).check_config(cfg)
    root = urdf_tree_with_frames(src, cfg.operational_frames()).getroot()
    for link in root.findall("link"):
        for tag in ("visual", "collision"):
            for el in link.findall(tag):
                link.remove(el)
    import xml.etree.ElementTree as ET

    path = cached_urdf_path(ET.tostring(root, encoding="unicode"), f"{cfg.name}_placo_kinematic")
    return placo.RobotWrapper(str(path), int(placo.Flags.ignore_collisions))


class WholeBodyIK:
    """placo whole-body IK of one robot; keeps its configuration between solves (warm start)."""

    def __init__(self, cfg: RobotConfig, params: IKParams = IKParams()) -> None:
        self.cfg = cfg
        self.params = params
        self.robot = kinematic_placo_robot(cfg)
        self.model = self.robot.model
        self._jq = pin_joint_q_idx(cfg, self.model)
        self.q0 = pin_q0(cfg, self.model)
        lo, hi = self.model.lowerPositionLimit, self.model.upperPositionLimit
        self._lo, self._hi = lo[self._jq], hi[self._jq]
        self._build()
        self.reset()
        #: Each hand's torso-frame pose at q0: where the upper policy holds a hand no task moves.
        self.hands_q0_torso = {sd: np.linalg.inv(self.frame("trunk")) @ self.frame(f"{sd}_hand") for sd in SIDES}

    def free_hand_targets(self, busy: set[str] | dict | tuple | list) -> dict[str, HandTarget]:
        """Torso-frame q0 targets of the hands not in ``busy``: a plan must hold them as executed."""
        return {sd: HandTarget(self.hands_q0_torso[sd].copy(), "torso") for sd in SIDES if sd not in busy}

    # ---- setup

    def _build(self) -> None:
        w, p = self.params.weights, self.params
        s = placo.KinematicsSolver(self.robot)
        s.mask_fbase(False)
        s.enable_joint_limits(True)
        s.enable_velocity_limits(True)
        s.dt = p.dt
        self.solver = s
        eye = np.eye(4)
        self._feet = {}
        for side in SIDES:
            t = s.add_frame_task(f"{side}_foot", eye)
            self._feet[side] = t
        self._hand_world = {sd: s.add_frame_task(f"{sd}_hand", eye) for sd in SIDES}
        self._hand_torso = {sd: s.add_relative_frame_task("trunk", f"{sd}_hand", eye) for sd in SIDES}
        self._height = s.add_position_task("pelvis", np.zeros(3))
        self._height.mask.set_axises("z")
        self._pelvis_xy = s.add_position_task("pelvis", np.zeros(3))
        self._pelvis_xy.mask.set_axises("xy")
        self._com = s.add_com_task(np.zeros(3))
        self._com.mask.set_axises("xy")
        self._com.configure("com_xy", "soft", 0.0)
        self._torso = s.add_orientation_task("trunk", np.eye(3))
        self._pelvis_ori = s.add_orientation_task("pelvis", np.eye(3))
        self._joints = s.add_joints_task()
        self._joints.set_joints({j: float(self.cfg.q0[j]) for j in self.cfg.joints})
        self._joints.configure("posture_reg", "soft", w.posture_reg)
        self._ref_now: np.ndarray | None = None
        knees = [j for j in self.cfg.joints if "knee" in j]
        for j in knees:  # knee bias: a minimum bend keeps the legs off the straight-knee singularity
            lo, hi = self.robot.get_joint_limits(j)
            self.robot.set_joint_limits(j, max(lo, p.knee_min), hi)
        s.add_regularization_task(w.damping)
        self._poly = s.add_com_polygon_constraint([np.zeros(2)] * 3, p.com_margin)
        self._poly.configure("com_polygon", "soft", w.com_polygon)

    def reset_standing(self, xy: np.ndarray, yaw: float, z: float = 0.0) -> None:
        """Warm start from q0 standing at pelvis ``xy`` with heading ``yaw`` on soles at height ``z``."""
        q = pin_q0(self.cfg, self.model, xy, yaw)
        q[2] += z
        self.reset(q)

    def reset(self, q: np.ndarray | None = None) -> None:
        """Set the warm-start configuration (default: standing q0 at the origin)."""
        self.robot.state.q = (self.q0 if q is None else np.asarray(q, dtype=float)).copy()
        self.robot.state.qd = np.zeros(self.model.nv)
        self.robot.update_kinematics()

    @property
    def q(self) -> np.ndarray:
        return self.robot.state.q.copy()

    def frame(self, name: str) -> np.ndarray:
        """World 4x4 pose of a frame at the current configuration."""
        return self.robot.get_T_world_frame(name)

    def joints_of(self, q: np.ndarray) -> np.ndarray:
        return np.asarray(q)[self._jq]

    # ---- solving

    def _configure(self, tg: IKTargets, boost: tuple[float, float] = (1.0, 1.0)) -> tuple[float, Posture | None]:
        w, p = self.params.weights, self.params
        mode = "hard" if (p.hard_feet if tg.hard_feet is None else tg.hard_feet) else "soft"
        for side in SIDES:
            t = self._feet[side]
            t.T_world_frame = tg.foot(side)
            t.configure(f"{side}_foot", mode, w.foot, w.foot)
        sides = SIDES if tg.support == "both" else (tg.support,)
        ref = tg.height_ref or min(sides, key=lambda sd: tg.foot(sd)[2, 3])
        sole_z = float(tg.foot(ref)[2, 3])
        heading = tg.heading
        if heading is None and tg.pelvis_R is not None:  # a planned pelvis: the posture's yaw is relative to it
            heading = float(yaw_of_mat(np.asarray(tg.pelvis_R)))
        if heading is None:
            yl, yr = yaw_of_mat(tg.left_foot[:3, :3]), yaw_of_mat(tg.right_foot[:3, :3])
            heading = float(yr + 0.5 * wrap_angle(yl - yr))
        post = tg.posture
        if post is not None:
            self._height.target_world = np.array([0.0, 0.0, sole_z + post.height])
            self._height.configure("height", "soft", w.height * boost[0])
            self._torso.R_world_frame = mat_from_rpy([post.roll, post.pitch, heading + post.yaw])
            self._torso.configure("torso", "soft", w.torso * boost[1])
        else:
            self._height.configure("height", "soft", 0.0)
            self._torso.configure("torso", "soft", 0.0)
        self._pelvis_ori.R_world_frame = rot_z(heading) if tg.pelvis_R is None else np.asarray(tg.pelvis_R)
        self._pelvis_ori.configure("pelvis_level", "soft", w.pelvis_level)
        if tg.pelvis_xy is not None:
            self._pelvis_xy.target_world = np.array([tg.pelvis_xy[0], tg.pelvis_xy[1], 0.0])
            self._pelvis_xy.configure("pelvis_xy", "soft", w.pelvis_xy)
        else:
            self._pelvis_xy.configure("pelvis_xy", "soft", 0.0)
        ref = self.cfg.q0_vector if tg.joint_reference is None else np.asarray(tg.joint_reference, dtype=float)
        if self._ref_now is None or not np.array_equal(ref, self._ref_now):
            self._joints.set_joints(dict(zip(self.cfg.joints, map(float, ref))))
            self._ref_now = ref.copy()
        if tg.com_xy is not None:
            self._com.target_world = np.array([tg.com_xy[0], tg.com_xy[1], 0.0])
            self._com.configure("com_xy", "soft", w.com_xy)
        else:
            self._com.configure("com_xy", "soft", 0.0)
        for side in SIDES:
            ht = tg.hands.get(side)
            world, torso = self._hand_world[side], self._hand_torso[side]
            if ht is not None and ht.frame == "world":
                world.T_world_frame = ht.T
                world.configure(f"{side}_hand", "soft", w.hand_position, w.hand_orientation)
            else:
                world.configure(f"{side}_hand", "soft", 0.0, 0.0)
            if ht is not None and ht.frame == "torso":
                torso.T_a_b = ht.T
                torso.configure(f"{side}_hand_torso", "soft", w.hand_position, w.hand_orientation)
            else:
                torso.configure(f"{side}_hand_torso", "soft", 0.0, 0.0)
        feet = {sd: tg.foot(sd) for sd in SIDES}
        poly = support_polygon(self.cfg, feet, tg.support)
        if not tg.com_constraint:  # a zero-weight soft inequality makes placo's QP degenerate: widen it
            c = np.mean(poly, axis=0)
            poly = np.array([c + d for d in ([-1e3, -1e3], [1e3, -1e3], [1e3, 1e3], [-1e3, 1e3])])
        self._poly.polygon = [np.asarray(v) for v in poly[::-1]]  # placo expects clockwise order
        self._poly_ccw = poly
        return sole_z, post

    def _iterate(self, n_max: int, reasons: list[str]) -> int:
        for it in range(1, n_max + 1):
            try:
                dq = self.solver.solve(True)
            except RuntimeError as e:  # QPError: infeasible hard constraints
                reasons.append(f"qp: {e}")
                return it
            self.robot.update_kinematics()
            if float(np.max(np.abs(dq))) < self.params.step_tol:
                return it
        return n_max

    def solve(self, targets: IKTargets, *, max_iterations: int | None = None, clamp_posture: bool = True) -> IKResult:
        """Iterate the QP from the current configuration; measure residuals by FK.

        Pass 1 lets posture give way to hands and feet. If the reached posture leaves the command
        range (``IKParams.posture_limits``) and ``clamp_posture``, pass 2 targets the clamped
        posture with boosted weight: the hands then show how far they are from reach.
        """
        p = self.params
        t0 = time.perf_counter()
        n_max = p.max_iterations if max_iterations is None else max_iterations
        reasons: list[str] = []
        sole_z, post = self._configure(targets)
        it = self._iterate(n_max, reasons)
        if clamp_posture and not reasons:
            reached = measure_posture(self.frame("pelvis"), self.frame("trunk"), sole_z)
            over = p.posture_limits.violation(reached) > p.posture_limits.tol
            if np.any(over):
                # pin the violating channels at the range's edge; the others keep their request
                want = (targets.posture or reached).as_array().copy()
                want[over] = p.posture_limits.clamp(reached).as_array()[over]
                boost = (p.clamp_boost if over[0] else 1.0, p.clamp_boost if np.any(over[1:]) else 1.0)
                self._configure(replace(targets, posture=Posture.from_array(want)), boost=boost)
                it += self._iterate(n_max, reasons)
        elapsed = time.perf_counter() - t0
        return self._evaluate(targets, sole_z, post, it, elapsed, reasons)

    def _evaluate(self, tg: IKTargets, sole_z: float, post: Posture | None, it: int, elapsed: float, reasons: list[str]) -> IKResult:
        p = self.params
        q = self.q
        res: dict[str, Residual] = {}
        for side in SIDES:
            T = self.frame(f"{side}_foot")
            Tt = tg.foot(side)
            res[f"{side}_foot"] = Residual(float(np.linalg.norm(T[:3, 3] - Tt[:3, 3])), float(geodesic_angle(T[:3, :3], Tt[:3, :3])))
        T_trunk = self.frame("trunk")
        for side, ht in tg.hands.items():
            T = self.frame(f"{side}_hand")
            Tt = ht.T if ht.frame == "world" else T_trunk @ ht.T
            res[f"{side}_hand"] = Residual(float(np.linalg.norm(T[:3, 3] - Tt[:3, 3])), float(geodesic_angle(T[:3, :3], Tt[:3, :3])))
        reached = measure_posture(self.frame("pelvis"), T_trunk, sole_z)
        perr = np.zeros(4) if post is None else reached.as_array() - post.as_array()
        perr[1:] = wrap_angle(perr[1:])
        com = self.robot.com_world()[:2]
        margin = polygon_margin(self._poly_ccw, com)
        for side in SIDES:
            r = res[f"{side}_foot"]
            if r.position > p.foot_position_tol or r.orientation > p.foot_orientation_tol:
                reasons.append(f"{side}_foot residual {r.position * 100:.1f} cm / {np.rad2deg(r.orientation):.1f} deg")
        for side in tg.hands:
            r = res[f"{side}_hand"]
            if r.position > p.hand_position_tol or r.orientation > p.hand_orientation_tol:
                reasons.append(f"{side}_hand residual {r.position * 100:.1f} cm / {np.rad2deg(r.orientation):.1f} deg")
        over = p.posture_limits.violation(reached)
        if np.any(over > p.posture_limits.tol):
            names = [n for n, o in zip(("height", "roll", "pitch", "yaw"), over) if o > p.posture_limits.tol]
            reasons.append(f"posture out of the command range: {names} {np.round(reached.as_array(), 3).tolist()}")
        if margin < 0.0 and tg.com_constraint:
            reasons.append(f"CoM {-margin * 100:.1f} cm outside the support polygon")
        j = q[self._jq]
        viol = np.maximum(self._lo - j, j - self._hi)
        if np.any(viol > p.joint_limit_tol):
            bad = [self.cfg.joints[i] for i in np.flatnonzero(viol > p.joint_limit_tol)]
            reasons.append(f"joint limits exceeded: {bad}")
        self._last_reasons = reasons
        return IKResult(
            q=q,
            joints=j.copy(),
            residuals=res,
            posture=reached,
            posture_error=perr,
            com_margin=margin,
            feasible=not reasons,
            reasons=reasons,
            iterations=it,
            solve_time_s=elapsed,
        )


def torso_hand_targets(
    ik: WholeBodyIK, base: IKTargets, hands_world: dict[str, np.ndarray], rounds: int = 6, tol: float = 1e-3, com_xy: np.ndarray | None = None
) -> tuple[dict[str, np.ndarray], IKResult, dict[str, Residual]]:
    """Torso-frame hand targets that put the hands at ``hands_world`` *as the policies execute them*.

    The lower policy receives the posture (h, r, p, ψ) and balances the CoM over its support; the
    upper policy tracks hand poses in the torso frame. So the IK is solved the way it plays back —
    ``base`` (feet, support, posture) with the CoM at ``com_xy`` (default the support centroid;
    a reach passes the CoM its plan leaned to) and the hands as torso-frame targets — and the torso-frame targets are updated from the resulting torso pose until
    the world hands stop moving (a fixed point; ``rounds`` at most). Start from a solve with the
    world hand targets (the warm start of ``ik``). Hand targets already in ``base.hands`` for other
    hands (a free hand at its torso-frame q0 pose, as commanded) are kept. Returns the targets, the
    last IK result and the world residuals of each hand.
    """
    feet = {s: base.foot(s) for s in SIDES}
    tg = replace(base, com_xy=support_centroid(ik.cfg, feet, base.support) if com_xy is None else np.asarray(com_xy))
    if tg.joint_reference is None:  # what the tasks leave free resolves as in the warm start (the plan)
        tg = replace(tg, joint_reference=ik.joints_of(ik.q))
    if tg.pelvis_R is None:
        tg = replace(tg, pelvis_R=ik.frame("pelvis")[:3, :3].copy())
    tg = replace(tg, heading=None, hard_feet=False)  # posture yaw relative to the planned pelvis; feet as in tracking
    T_trunk = ik.frame("trunk")
    # round 0 commands the hands where the plan (the warm start) put them: at the plan's
    # configuration every executed task then holds, so the world error is the plan's residual
    reached = {s: ik.frame(f"{s}_hand") for s in hands_world}
    res: IKResult | None = None
    world: dict[str, Residual] = {}
    hands_t: dict[str, np.ndarray] = {}
    best: tuple[float, dict, IKResult, dict] | None = None
    for k in range(rounds):
        hands_t = {s: np.linalg.inv(T_trunk) @ (reached[s] if k == 0 else H) for s, H in hands_world.items()}
        hands = {s: h for s, h in tg.hands.items() if s not in hands_t}  # e.g. a free hand held at q0
        hands.update({s: HandTarget(T, "torso") for s, T in hands_t.items()})
        res = ik.solve(replace(tg, hands=hands), clamp_posture=False)
        T_new = ik.frame("trunk")
        world = {}
        for s, H in hands_world.items():
            T = ik.frame(f"{s}_hand")
            world[s] = Residual(float(np.linalg.norm(T[:3, 3] - H[:3, 3])), float(geodesic_angle(T[:3, :3], H[:3, :3])))
        err = max(r.position for r in world.values())
        if best is None or err < best[0]:
            best = (err, hands_t, res, world)
        moved = float(np.linalg.norm(T_new[:3, 3] - T_trunk[:3, 3])) + float(geodesic_angle(T_new[:3, :3], T_trunk[:3, :3]))
        T_trunk = T_new
        if moved < tol and k > 0:
            break
    assert best is not None
    _, hands_t, res, world = best
    return hands_t, res, world
