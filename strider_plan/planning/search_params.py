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
    #: lateral distance from the nominal stance width, per metre stepped backward.
    w_step: float = 1.0
    w_height: float = 1.0
    w_yaw: float = 0.5
    w_width: float = 4.0
    w_backward: float = 1.0
    #: Comfort cost per metre of forward step (stance-foot frame) beyond the step model's
    #: `comfort_forward` (0 or a model without it: none).
    w_long: float = 20.0
    #: Cost per metre of swing apex above the step model's base clearance.
    w_swing: float = 2.0
    #: Cost per metre that the terrain rises above a placed foot just ahead of its sole, along
    #: the direction it travelled, beyond `toe_tolerance` (`planning.toe`).
    w_toe: float = 8.0
    #: Shifts of the sole along the travel direction at which the rise is sampled (m;
    #: `planning.toe`, whole map cells).
    toe_ahead: tuple[float, ...] = (0.01, 0.03, 0.05)
    #: Rise ahead of the toe that costs nothing (m; the filter's ε).
    toe_tolerance: float = 0.02
    #: Candidates of an expansion whose toe cost is priced (the best by the rest of their estimated f).
    toe_candidates: int = 256
    #: Weighted-A* inflation of the lattice planner's heuristic (1 = optimal step cost).
    astar_weight: float = 5.0
    #: A foot's walk to the goal (cost-to-go) longer than this times the straight line (plus two
    #: grid cells) is a detour: the lattice heuristic's heading then follows the walk, not the goal yaw.
    detour_ratio: float = 1.05
    #: Added to the straight-line distance of a foot the cost-to-go grid cuts off from the goal (m).
    cut_off_distance: float = 10.0
    #: Cost per metre that a foot comes closer than wall_margin (m, cell centres) to an obstacle
    #: (a wall: `cost_to_go`), so the search ranks footholds whose swings clear it first.
    w_wall: float = 10.0
    wall_margin: float = 0.25
    #: Added to the ranking (not the cost) of candidates whose swing crosses an obstacle of the
    #: goal's cost-to-go field.
    cross_penalty: float = 1000.0
    #: Yaw error of a foot (rad) that the heuristics' turning bound (`turn_bound`) leaves free.
    turn_tolerance: float = 0.3
    #: Greedy weight of the guided search's path-progress heuristic.
    guided_weight: float = 3.0
    #: Penalty per metre of a foot's deviation from its lane beside the body path (guided only).
    w_lane: float = 2.0
    #: Penalty per radian between a foot's yaw and the body path's heading beside it (guided), or
    #: the goal yaw (lattice).
    w_heading: float = 0.5
    #: Penalty per radian² of the same angle.
    w_heading_sq: float = 0.3
    #: Over this last stretch of the body path (m) the walking direction the guided search
    #: follows turns into the goal yaw.
    heading_blend: float = 0.5
    #: Heading that sets the lanes and the heading penalty of the guided search: "tangent" (the
    #: path's walking direction) or "state" (OMPL's state yaw).
    lane_heading: str = "tangent"
    #: Guided candidates farther than this from their lane are dropped (m).
    corridor_halfwidth: float = 0.5
    #: Candidates pushed per expansion (best by f), after the swing check.
    keep_per_expansion: int = 6
    #: Candidates run through the filter in the first chunk (later chunks double), best-first by
    #: their pre-filter cost.
    eval_chunk: int = 96
    #: Swing checks in an expansion's first batch (at least the candidates still wanted).
    swing_first_batch: int = 6
    #: Growth factor of the swing-check batch after a batch in which some candidates failed it.
    swing_batch_growth: int = 4
    #: Duplicate detection grid for placed feet (m, rad).
    dedupe_xy: float = 0.02
    dedupe_yaw: float = 0.05
    #: Expansions without a node nearer the goal (by the heuristic) after which the heuristic's weight grows by
    #: `plateau_growth`, up to `plateau_max` times its own (0: never; `search._Inflation`).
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
