"""The footstep search's parameters in one typed place, and the step lattice and the step cost
they define (read by the search, `planning.search`, and by each node's expansion,
`planning.expansion`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["SearchParams", "lattice", "long_cost", "pre_cost"]


@dataclass(frozen=True)
class SearchParams:
    #: Lattice spacing of candidate offsets in the stance-foot frame (m): forward and lateral.
    dx_step: float = 0.025
    dy_step: float = 0.03
    #: Candidate yaw changes as fractions of the step model's max_yaw.
    yaw_fractions: tuple[float, ...] = (-1.0, -0.5, 0.0, 0.5, 1.0)
    #: Step cost: w_step per step, plus per metre of |dz|, per radian of |dyaw|, per metre of
    #: lateral distance from the nominal stance width, per metre stepped backward, per metre of
    #: swing apex above the base clearance. w_yaw was 0.2: a yawed stance foot turns the wide
    #: part of the (elliptical) reach into reach along x, and at 0.2 / rad (with w_heading 0.1)
    #: turning a foot 0.4 rad cost 0.17 while it saved a shuffle or, with the comfort cost, up to
    #: 2 (stairs_box: a 0.40 rad yawed foot on the landing to cross the gap; gap.yaml: 0.2 rad
    #: feet over four steps). At 0.5 (and w_heading 0.5) the lattice search crosses gap.yaml in
    #: one straight step and stairs_box's feet turn at most 0.2 rad; 1.0 made A* on stairs_box
    #: search past its time limit for the one straight gap crossing.
    w_step: float = 1.0
    w_height: float = 1.0
    w_yaw: float = 0.5
    #: w_width was 1.0 (0.09 for a 0.32 m-wide step): with the comfort cost the plans then
    #: used lateral offsets 0.16-0.34 m freely, and the MuJoCo experts fell more (same expert
    #: code, seed 0: bullet_dodge fell at 10.9 s at 1.0, walked all 15 steps at 4.0;
    #: stairs_box 8.5 s vs 21.9 s; stepping_stones crossed every stone with both).
    w_width: float = 4.0
    w_backward: float = 1.0
    #: Comfort cost per metre of forward step (stance-foot frame) beyond the step model's
    #: `comfort_forward` (0 or a model without it: none). It must exceed the rate at which the
    #: inflated heuristics reward progress (a step of length L moves its foot 2L: A* 2 · 5 /
    #: (2 · 0.40) = 12.5 per metre, the guided search ≈ 10), or greedy search still chains
    #: maximal steps; at 20 a 0.40 m step costs 3 instead of 1, so flat ground is walked at the
    #: comfortable length and long steps are left to gaps and stones that need them.
    w_long: float = 20.0
    #: Cost per metre of swing apex above the step model's base clearance (prefers footholds
    #: that need no high swing, e.g. away from the next riser).
    w_swing: float = 2.0
    #: Cost per metre that the terrain rises above a placed foot just ahead of its sole, along
    #: the direction it travelled (beyond `toe_tolerance`): a foot parked with its toe against a
    #: riser cannot lift off for its next step without an apex above the step model's limit
    #: (eq. 11's parabola is low near lift-off), so such footholds are dead ends the search would
    #: otherwise find by backtracking (on the bench's stairs it expanded 40 nodes where every
    #: candidate failed the swing check).
    w_toe: float = 8.0
    #: Shifts of the sole along the travel direction at which the rise is sampled (m;
    #: `planning.toe`, whole map cells).
    toe_ahead: tuple[float, ...] = (0.01, 0.03, 0.05)
    #: Rise ahead of the toe that costs nothing (m): the filter's ε, so slopes and rough ground
    #: are not penalised.
    toe_tolerance: float = 0.02
    #: Candidates of an expansion whose toe cost is priced (the best by the rest of their
    #: estimated f; wider than the first filter chunk so a riser can push them past it).
    toe_candidates: int = 256
    #: Weighted-A* inflation of the lattice planner's heuristic (1 = optimal step cost). On the
    #: bench suite 5 expanded half the nodes of 3 (3269 vs 6104) for no more steps (1488 vs
    #: 1496): the end-game plateau of the elliptical reach (landing both feet exactly on a yawed
    #: goal stance) took weight 3 over a thousand expansions.
    astar_weight: float = 5.0
    #: A foot's walk to the goal (cost-to-go) longer than this times the straight line (plus two
    #: grid cells) is a detour: the lattice heuristic's heading then follows the walk, not the goal yaw.
    detour_ratio: float = 1.05
    #: Added to the straight-line distance of a foot the cost-to-go grid cuts off from the goal
    #: (m; the grid is a relaxation up to its cells, so such a foot is penalised, not pruned).
    cut_off_distance: float = 10.0
    #: Cost per metre that a foot comes closer than wall_margin (m, cell centres) to an obstacle
    #: (a wall: `cost_to_go`), so the search ranks footholds whose swings clear it first.
    w_wall: float = 10.0
    wall_margin: float = 0.25
    #: Added to the ranking (not the cost) of candidates whose swing crosses an obstacle of the
    #: goal's cost-to-go field: round a wall's end the best-ranked candidates were those beyond
    #: it, and nearly every one failed the swing check, batch after growing batch.
    cross_penalty: float = 1000.0
    #: Yaw error of a foot (rad) that the heuristics' turning bound (`turn_bound`) leaves free.
    turn_tolerance: float = 0.3
    #: Greedy weight of the guided search's path-progress heuristic.
    guided_weight: float = 3.0
    #: Penalty per metre of a foot's deviation from its lane beside the body path (guided only).
    w_lane: float = 2.0
    #: Penalty per radian between a foot's yaw and the body path's heading beside it (guided), or
    #: the goal yaw (lattice): without it nothing keeps the feet facing the way they walk (0.1
    #: before the comfort cost; see w_yaw).
    w_heading: float = 0.5
    #: Penalty per radian² of the same angle: mild for the small turns a bending corridor needs,
    #: strong for feet walking crabwise (on yawed stairs a 0.85 rad offset otherwise persisted
    #: for a dozen steps, each then a sideways shuffle).
    w_heading_sq: float = 0.3
    #: Over this last stretch of the body path (m) the walking direction the guided search
    #: follows turns into the goal yaw.
    heading_blend: float = 0.5
    #: Heading that sets the lanes and the heading penalty of the guided search: "tangent" (the
    #: path's walking direction) or "state" (OMPL's state yaw).
    lane_heading: str = "tangent"
    #: Guided candidates farther than this from their lane are dropped (m).
    corridor_halfwidth: float = 0.5
    #: Candidates pushed per expansion (best by f), after the swing check. On the bench suite 8
    #: planned as well as 16 (the guided search: 1495 vs 1496 steps; A*: no timeout, 1818 vs
    #: 2973 expansions, 1.7 % more steps) for half the swing checks and children; 6 plans the
    #: suite in the same step counts (20.3 a plan, rrtconnect) for ~4 % less CPU (one core:
    #: p50 49.4 vs 51.4 ms) and leaves the MuJoCo outcomes of bullet_dodge, stepping_stones and
    #: stairs_box unchanged.
    keep_per_expansion: int = 6
    #: Candidates run through the filter in the first chunk (later chunks double), best-first by
    #: their pre-filter cost. The plans do not depend on it (the survivors are the first that
    #: pass, in order); in three expansions of four the first 6 in order pass both checks, but
    #: 16, 32, 64 and 96 planned the bench subset's uneven courses in the same CPU (within 3 %).
    eval_chunk: int = 96
    #: Swing checks in an expansion's first batch (at least the candidates still wanted). The
    #: plans do not depend on it (the survivors are the first clear ones in order). 12 was chosen
    #: by timing when most swings ran the full check; since the flat and end certificates
    #: (`swing.FlatSwings`) the full check is the exception and its cost grows with the batch:
    #: on ten median bench problems 6 (just the wanted) ran 3.2 % fewer instructions in all than
    #: 12 (callgrind, identical plans), where timing under load could not tell them apart.
    swing_first_batch: int = 6
    #: Growth factor of the swing-check batch after a batch in which some candidates failed it.
    swing_batch_growth: int = 4
    #: Duplicate detection grid for placed feet (m, rad).
    dedupe_xy: float = 0.02
    dedupe_yaw: float = 0.05
    #: Expansions without a node nearer the goal (by the heuristic) after which the heuristic's
    #: weight grows by `plateau_growth`, up to `plateau_max` times its own (0: never;
    #: `search._Inflation`).
    plateau: int = 32
    plateau_growth: float = 2.0
    plateau_max: float = 4.0
    #: Hard cap on expansions per search (a search that hits it reports `timeout`).
    max_expansions: int = 20000


def lattice(model: object, params: SearchParams) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Candidate offsets (dx, |dy| toward the swing side, dyaw) in the stance-foot frame, inside the step model."""
    dx = np.arange(-model.max_backward, model.max_forward + 1e-9, params.dx_step)  # type: ignore[attr-defined]
    dy = np.arange(model.lateral_min, model.lateral_max + 1e-9, params.dy_step)  # type: ignore[attr-defined]
    dyaw = np.array(params.yaw_fractions) * model.max_yaw  # type: ignore[attr-defined]
    a, b, c = (v.ravel() for v in np.meshgrid(dx, dy, dyaw, indexing="ij"))
    inside = model.reach_ok(a, b, c, np.zeros(a.shape))  # type: ignore[attr-defined]  (the ellipse cuts the box's corners)
    return a[inside], b[inside], c[inside]


def long_cost(dx: np.ndarray | float, model: object, params: SearchParams) -> np.ndarray:
    """Comfort cost of forward steps `dx` (stance frame): w_long per metre beyond comfort_forward."""
    comfort = getattr(model, "comfort_forward", None)
    if comfort is None or not params.w_long:
        return np.zeros(np.shape(dx))
    return params.w_long * np.maximum(0.0, np.asarray(dx, dtype=float) - comfort)


def pre_cost(dx: np.ndarray | float, dy_side: np.ndarray | float, dyaw: np.ndarray | float, model: object, params: SearchParams) -> np.ndarray:
    """The step cost known before the filter runs, from stance-frame offsets (`dy_side` toward
    the swing side): everything but the height change, which the expansion adds once the map's
    height is read (w_height per metre of |dz|)."""
    return (
        params.w_step
        + params.w_yaw * np.abs(dyaw)
        + params.w_width * np.abs(dy_side - model.nominal_width)  # type: ignore[attr-defined]
        + params.w_backward * np.maximum(0.0, -np.asarray(dx))
        + long_cost(dx, model, params)
    )
