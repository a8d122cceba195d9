"""Reach-aware stance selection: where to stand so that the hands reach an object's grasp.

Candidate stance pairs are laid out around the object (approach headings toward it from the
robot, standing distances, lateral offsets); each pair's footholds go through the footstep
planner's own :class:`~strider_plan.planning.step_model.StepChecker` (each foot judged as a step
target with the other as its stance foot: step model ∧ (C1 ∨ C2) ∧ C3 on the same height map, so
a stance chosen here is one the planner accepts) and must keep the soles clear of the object.
From every surviving pair the whole-body IK poses the robot with both feet fixed, the hands at
the grasp frames and the task's posture as a soft preference; the pose's thighs and shins must
clear the terrain (:mod:`.clearance`: a knee bent into the table the object stands on is a
rejection, ``legs``), and so must the swinging leg of each foot's last step into the stance
(the foot held above its target at the swing apex, standing posture). Among the reachable pairs
(hands within the IK's tolerances, posture in the command range, CoM supported, legs clear) the
one of least effort wins:

    effort = Σ ((posture − nominal) / scale)² + joint_weight · ‖q − q0‖² + miss_weight · (hand residual / tol)²,

nominal = standing (h = cfg.pelvis_height, r = p = ψ = 0). If no pair reaches, the result is
"unreachable" and names the nearest miss (the pair of smallest hand residual) — never a silent
bad posture.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..footholds.filter import FilterParams
from ..frames import rot_z, wrap_angle
from ..planning.plan import FootPose, Stance
from ..planning.step_model import StepChecker, StepModel, reason_names
from ..robots import RobotConfig
from ..scenario import ObjectSpec
from ..terrain.heightmap import HeightMap
from .clearance import LegClearance, LegClearanceParams, leg_clearance
from .grasp import Grasp, GraspParams, grasp_frames, object_pose
from .solver import HandTarget, IKResult, IKTargets, Posture, Residual, WholeBodyIK, pose, support_centroid, torso_hand_targets

__all__ = ["ReachParams", "StanceCandidate", "ReachResult", "select_stance", "foot_T", "sole_clear"]


@dataclass(frozen=True)
class ReachParams:
    #: Distances (m) from the object's centre back to the stance centre, along the approach: out to
    #: 0.55 m, where an object on a table is reached by leaning over it with the knees clear of it.
    distances: tuple[float, ...] = (0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50, 0.55)
    #: Lateral offsets (m) of the stance centre from the approach line (one-hand grasps: toward
    #: the grasping hand's side, i.e. the object ends up on that side).
    lateral: tuple[float, ...] = (0.05, 0.10, 0.15, 0.20)
    #: Approach headings relative to the bearing from the robot to the object (rad).
    headings: tuple[float, ...] = (-0.3, 0.0, 0.3)
    #: Half the distance between the feet (m); None: the q0 stance's.
    half_width: float | None = None
    #: Sole clearance from the object's footprint (m).
    object_clearance: float = 0.02
    #: Effort scales: height (m), angles (rad), and the joint-space weight.
    height_scale: float = 0.10
    angle_scale: float = 0.30
    joint_weight: float = 0.05
    #: Weight of (hand residual / hand tolerance)² in the effort: among equal postures, prefer the
    #: stance from which the hands reach best.
    miss_weight: float = 1.0
    grasp: GraspParams = GraspParams()
    #: At most this many filter-accepted candidates get an IK solve, the closest first (see reach_ahead).
    max_ik_candidates: int = 24
    #: Ranking point in front of the stance centre (m), about where G1's hands work.
    reach_ahead: float = 0.30
    #: Reachable stances (least effort first) checked by executing posture + torso-frame hands.
    execution_checks: int = 6
    #: Thigh/shin clearance against the terrain, of the reach pose and of the swing into the stance.
    legs: LegClearanceParams = LegClearanceParams()
    #: Check the swing into the stance: each foot held this high (m) above its stance foothold
    #: at the standing posture, the other foot supporting; None: the step model's swing_clearance
    #: (eq. 11's apex on clear ground, the lowest a planned swing lifts).
    swing_lift: float | None = None


@dataclass
class StanceCandidate:
    stance: Stance
    heading: float
    filter_ok: bool
    clear_of_object: bool
    #: Why the planner's step checker rejects the pair ("left: c1, c2"), empty when accepted.
    filter_reasons: str = ""
    ik: IKResult | None = None
    #: Leg clearance of the reach pose, and of the swing into the stance (None: not checked).
    legs: LegClearance | None = None
    swing_legs: LegClearance | None = None
    effort: float = math.inf
    #: Hand targets in the torso frame as the policies execute them (see torso_hand_targets),
    #: the IK result of that execution and each hand's world residual to the grasp.
    hands_torso: dict[str, np.ndarray] | None = None
    executed: IKResult | None = None
    world_residuals: dict[str, Residual] | None = None
    #: Reachable, and still so when posture + torso-frame hand targets are executed.
    executable: bool = False
    #: CoM xy (world) of the reaching pose: the balance the execution must hold.
    com_xy: np.ndarray | None = None
    #: Pelvis orientation of the reaching pose (world).
    pelvis_R: np.ndarray | None = None

    @property
    def legs_clear(self) -> bool:
        return (self.legs is None or self.legs.ok) and (self.swing_legs is None or self.swing_legs.ok)

    @property
    def reachable(self) -> bool:
        return self.filter_ok and self.clear_of_object and self.ik is not None and self.ik.feasible and self.legs_clear

    def hand_miss(self) -> float:
        """Largest hand residual (m) of this candidate, inf when the IK was not run."""
        if self.ik is None:
            return math.inf
        return max((r.position for r in self.ik.hand_residuals().values()), default=0.0)


@dataclass
class ReachResult:
    reachable: bool
    object: str
    grasp: Grasp | None
    best: StanceCandidate | None
    #: The reachable choice, or the nearest miss when unreachable.
    candidates: list[StanceCandidate] = field(default_factory=list)
    message: str = ""

    @property
    def stance(self) -> Stance | None:
        return self.best.stance if self.best is not None else None

    @property
    def posture(self) -> Posture | None:
        return self.best.ik.posture if self.best is not None and self.best.ik is not None else None


def foot_T(f: FootPose) -> np.ndarray:
    """World 4x4 of a foot pose (yaw only)."""
    return pose(rot_z(f.yaw), np.array([f.x, f.y, f.z]))


def sole_clear(cfg: RobotConfig, f: FootPose, obj_T: np.ndarray, obj_size: np.ndarray, clearance: float) -> bool:
    """Whether the sole rectangle stays ``clearance`` away from the object's footprint (SAT test)."""
    s = cfg.feet.sole
    sole_c = np.array([f.x, f.y]) + rot_z(f.yaw)[:2, :2] @ np.array([(s.l_f - s.l_r) / 2, 0.0])
    sole_h = np.array([(s.l_f + s.l_r) / 2, s.w])
    ob_c = obj_T[:2, 3]
    ob_h = obj_size[:2] / 2 + clearance
    axes_a = rot_z(f.yaw)[:2, :2]
    axes_b = obj_T[:2, :2]
    d = ob_c - sole_c
    for ax in (*axes_a.T, *axes_b.T):
        ra = np.sum(np.abs(axes_a.T @ ax) * sole_h)
        rb = np.sum(np.abs(axes_b.T @ ax) * ob_h)
        if abs(d @ ax) > ra + rb:
            return True
    return False


def select_stance(
    ik: WholeBodyIK,
    hm: HeightMap,
    obj: ObjectSpec,
    grasp: str,
    robot_xy: np.ndarray,
    posture: Posture | None = None,
    params: ReachParams = ReachParams(),
    filter_params: FilterParams | None = None,
    checker: StepChecker | None = None,
) -> ReachResult:
    """Choose the stance pair from which ``grasp`` of ``obj`` is reached with least effort.

    ``checker``: the footstep planner's step checker (``FootstepPlanner.checker``) that judges the
    stance feet; None builds the one the planner would (``hm``, ``filter_params`` or the robot's
    filter defaults, the robot's step model)."""
    cfg = ik.cfg
    if checker is None:
        checker = StepChecker(hm, filter_params or FilterParams.from_robot(cfg), StepModel.from_robot(cfg))
    elif checker.hm is not hm:
        raise ValueError("select_stance: the step checker judges another height map than the one given")
    T_o = object_pose(obj)
    o_xy = T_o[:2, 3]
    d = o_xy - np.asarray(robot_xy, dtype=float)[:2]
    bearing = float(np.arctan2(d[1], d[0])) if np.linalg.norm(d) > 1e-6 else float(np.arctan2(T_o[1, 0], T_o[0, 0]))
    q0_feet = {s: ik.frame(f"{s}_foot") for s in ("left", "right")}
    ik.reset()
    half_w = params.half_width
    if half_w is None:
        T_l, T_r = ik.frame("left_foot"), ik.frame("right_foot")
        half_w = float(np.linalg.norm(T_l[:2, 3] - T_r[:2, 3]) / 2)
    del q0_feet
    # one-hand grasps put the object on the grasping hand's side of the stance centre
    lat_sign = {"left": -1.0, "right": 1.0}.get(grasp, 0.0)
    laterals = params.lateral if lat_sign != 0.0 else (0.0,)
    nominal = np.array([cfg.pelvis_height, 0.0, 0.0, 0.0])
    scale = np.array([params.height_scale, params.angle_scale, params.angle_scale, params.angle_scale])
    request = posture or Posture(cfg.pelvis_height)

    cands: list[StanceCandidate] = []
    layout = []
    for dh in params.headings:
        yaw = float(wrap_angle(bearing + dh))
        fwd, lat = rot_z(yaw)[:2, 0], rot_z(yaw)[:2, 1]
        for dist in params.distances:
            for e in laterals:
                c = o_xy - dist * fwd + lat_sign * e * lat
                layout.append((yaw, c + half_w * lat, c - half_w * lat))
    L = np.array([left for _, left, _ in layout])
    R = np.array([r for _, _, r in layout])
    yaws = np.array([y for y, _, _ in layout])
    zL, zR = hm.lookup(L[:, 0], L[:, 1]), hm.lookup(R[:, 0], R[:, 1])
    fl, fr = _pair_checks(checker, L, R, yaws, zL, zR)
    size = np.asarray(obj.size, dtype=float)
    for i, yaw in enumerate(yaws):
        ok = bool(fl.accepted[i] and fr.accepted[i])
        zl = float(fl.z[i]) if ok else float(np.nan_to_num(zL[i]))
        zr = float(fr.z[i]) if ok else float(np.nan_to_num(zR[i]))
        st = Stance(FootPose(float(L[i, 0]), float(L[i, 1]), zl, float(yaw)), FootPose(float(R[i, 0]), float(R[i, 1]), zr, float(yaw)))
        clear = sole_clear(cfg, st.left, T_o, size, params.object_clearance) and sole_clear(cfg, st.right, T_o, size, params.object_clearance)
        why = "; ".join(f"{s}: {', '.join(reason_names(int(ch.reasons[i])))}" for s, ch in (("left", fl), ("right", fr)) if not ch.accepted[i])
        cands.append(StanceCandidate(st, float(yaw), ok, clear, why))

    g_by_heading: dict[float, Grasp] = {}
    # the IK runs on the most promising candidates only: ranked by the horizontal distance from a
    # point reach_ahead in front of the stance centre to the object
    ok = [c for c in cands if c.filter_ok and c.clear_of_object]

    def _proxy(c: StanceCandidate) -> float:
        mid = np.array([(c.stance.left.x + c.stance.right.x) / 2, (c.stance.left.y + c.stance.right.y) / 2])
        return float(np.linalg.norm(mid + params.reach_ahead * rot_z(c.heading)[:2, 0] - o_xy))

    for c in sorted(ok, key=_proxy)[: params.max_ik_candidates]:
        g = g_by_heading.setdefault(c.heading, grasp_frames(obj, grasp, c.heading, params.grasp))
        mid = np.array([(c.stance.left.x + c.stance.right.x) / 2, (c.stance.left.y + c.stance.right.y) / 2])
        ik.reset_standing(mid, c.heading, min(c.stance.left.z, c.stance.right.z))
        feet = {"left": foot_T(c.stance.left), "right": foot_T(c.stance.right)}
        tg = IKTargets(
            feet["left"],
            feet["right"],
            support="both",
            posture=request,
            heading=c.heading,
            hands={**ik.free_hand_targets(g.hands), **{s: HandTarget(T) for s, T in g.hands.items()}},
            com_xy=support_centroid(cfg, feet, "both"),
            hard_feet=False,
        )
        ik.solve(tg)  # soft feet from the standing warm start, then exact footholds
        c.ik = ik.solve(replace(tg, hard_feet=True))
        c.legs = leg_clearance(cfg, ik.frame, hm, max(c.stance.left.z, c.stance.right.z), params.legs)
        dev = (c.ik.posture.as_array() - nominal) / scale
        miss = c.hand_miss() / ik.params.hand_position_tol
        c.effort = float(dev @ dev + params.joint_weight * np.sum((c.ik.joints - cfg.q0_vector) ** 2) + params.miss_weight * miss * miss)

    reach = sorted((c for c in cands if c.reachable), key=lambda c: c.effort)
    lift = cfg.step_model.swing_clearance if params.swing_lift is None else params.swing_lift
    for c in reach[: params.execution_checks]:  # the least-effort reachable stances, as executed
        g = g_by_heading[c.heading]
        assert c.ik is not None
        c.swing_legs = _swing_in_clearance(ik, hm, c, lift, params.legs)
        if not c.swing_legs.ok:
            continue
        ik.reset(c.ik.q)
        # executed at the posture as commanded: the reached one inside the command range
        commanded = ik.params.posture_limits.clamp(c.ik.posture)
        base = IKTargets(foot_T(c.stance.left), foot_T(c.stance.right), support="both", posture=commanded, heading=c.heading, hands=ik.free_hand_targets(g.hands))
        c.com_xy = ik.robot.com_world()[:2].copy()  # where the plan leans the CoM
        c.pelvis_R = ik.frame("pelvis")[:3, :3].copy()
        c.hands_torso, c.executed, c.world_residuals = torso_hand_targets(ik, base, g.hands, com_xy=c.com_xy)
        p = ik.params
        c.executable = c.executed.feasible and all(r.position <= p.hand_position_tol and r.orientation <= p.hand_orientation_tol for r in c.world_residuals.values())
        if c.executable:
            return ReachResult(True, obj.name, g, c, cands, f"reachable from stance effort {c.effort:.2f}")
    checked = [c for c in reach if c.world_residuals is not None]
    if checked:
        # reachable by the IK, but no checked stance keeps the hands within tolerance when executed
        # as posture + torso-frame targets: take the one whose execution comes closest, and say so
        best = min(checked, key=lambda c: max(r.position for r in c.world_residuals.values()))
        ex = ", ".join(f"{k} {r.position * 100:.1f} cm / {np.rad2deg(r.orientation):.1f} deg" for k, r in best.world_residuals.items())
        return ReachResult(
            True,
            obj.name,
            g_by_heading[best.heading],
            best,
            cands,
            f"reachable from stance effort {best.effort:.2f}; as executed (posture + torso-frame hands, planned CoM and pelvis) the hands miss by {ex}",
        )
    tried = [c for c in cands if c.ik is not None]
    if not tried:
        n_f = sum(not c.filter_ok for c in cands)
        n_o = sum(not c.clear_of_object for c in cands)
        return ReachResult(
            False, obj.name, None, None, cands, f"unreachable: no stance around '{obj.name}' passes the foothold filter ({n_f} of {len(cands)} rejected) and clears the object ({n_o} overlap it)"
        )
    near = min(tried, key=lambda c: (not c.reachable, c.hand_miss()))
    s = near.stance
    why = "; ".join(near.ik.reasons) if near.ik is not None else ""
    if not near.legs_clear:
        why = "; ".join(x for x in (why, _legs_reason(near)) if x)
    if near.reachable and near.world_residuals is not None:
        why = "as executed (posture + torso-frame hands): " + ", ".join(f"{k}_hand residual {r.position * 100:.1f} cm / {np.rad2deg(r.orientation):.1f} deg" for k, r in near.world_residuals.items())
    return ReachResult(
        False,
        obj.name,
        g_by_heading.get(near.heading),
        near,
        cands,
        f"unreachable: '{obj.name}' ({grasp}) — nearest miss from stance left ({s.left.x:.2f}, {s.left.y:.2f}) right ({s.right.x:.2f}, {s.right.y:.2f}) yaw {near.heading:.2f}: {why}",
    )


def _pair_checks(checker: StepChecker, L: np.ndarray, R: np.ndarray, yaws: np.ndarray, zL: np.ndarray, zR: np.ndarray):
    """The planner's step check of each stance pair: the left foot as a step target beside the
    right one and the right beside the left (either may be the last step into the stance).

    The check runs per heading (a stance foot is one pose); the swing part is left out: where a
    foot comes from is the transfer's business, which the planner checks step by step."""
    from ..planning.step_model import StepCheck, side_sign

    n = len(yaws)
    out = []
    for side, tgt, stn, z_st in (("left", L, R, zR), ("right", R, L, zL)):
        acc, rsn, z = np.zeros(n, bool), np.zeros(n, np.uint8), np.full(n, np.nan)
        for i in range(n):
            st = np.array([stn[i, 0], stn[i, 1], np.nan_to_num(z_st[i]), yaws[i]])
            chk = checker.check(st, st, side_sign(side), tgt[i : i + 1, 0], tgt[i : i + 1, 1], yaws[i : i + 1], with_swing=False)
            acc[i], rsn[i], z[i] = chk.accepted[0], chk.reasons[0], chk.z[0]
        out.append(StepCheck(acc, rsn, z, z, z, z, z, z))
    return out[0], out[1]


def _swing_in_clearance(ik: WholeBodyIK, hm: HeightMap, c: StanceCandidate, lift: float, params: LegClearanceParams) -> LegClearance:
    """Leg clearance of each foot's last step into the stance: that foot held ``lift`` above its
    foothold, the other supporting, standing posture; the worse of the two swinging legs."""
    cfg = ik.cfg
    worst = LegClearance(float("inf"), "", True)
    sole_z = max(c.stance.left.z, c.stance.right.z)
    for side in ("left", "right"):
        other = "right" if side == "left" else "left"
        feet = {"left": foot_T(c.stance.left), "right": foot_T(c.stance.right)}
        feet[side] = feet[side].copy()
        feet[side][2, 3] += lift
        mid = np.array([(c.stance.left.x + c.stance.right.x) / 2, (c.stance.left.y + c.stance.right.y) / 2])
        ik.reset_standing(mid, c.heading, min(c.stance.left.z, c.stance.right.z))
        tg = IKTargets(
            feet["left"],
            feet["right"],
            support=other,
            posture=Posture(cfg.pelvis_height),
            heading=c.heading,
            height_ref=other,
            com_xy=support_centroid(cfg, feet, other),
            hard_feet=False,
        )
        ik.solve(tg)
        ik.solve(replace(tg, hard_feet=True))
        lc = leg_clearance(cfg, ik.frame, hm, sole_z, params, sides=(side,))
        if lc.clearance < worst.clearance:
            worst = lc
    return worst


def _legs_reason(c: StanceCandidate) -> str:
    parts = []
    for what, lc in (("reach pose", c.legs), ("swing into the stance", c.swing_legs)):
        if lc is not None and not lc.ok:
            parts.append(f"legs: {lc.link} {lc.clearance * 100:.1f} cm from the terrain in the {what}")
    return "; ".join(parts)
