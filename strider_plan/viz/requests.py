"""Schema checks of the viewer's JSON requests: types, finite numbers, inside the map, no extra keys.

Every failure raises `RequestError`, whose message goes back to the client with HTTP 400.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from typing import Literal

#: Largest request body accepted (bytes).
MAX_BODY = 16 * 1024


class RequestError(ValueError):
    """A malformed request: HTTP 400 with this message."""


def _reject_constant(name: str) -> float:
    raise RequestError(f"{name} is not a finite number")


def parse_json_object(raw: bytes) -> dict:
    """Decode a request body that must be one JSON object (an empty body reads as {})."""
    if len(raw) > MAX_BODY:
        raise RequestError(f"request body of {len(raw)} bytes exceeds {MAX_BODY}")
    if not raw.strip():
        return {}
    try:
        data = json.loads(raw.decode("utf-8"), parse_constant=_reject_constant)
    except UnicodeDecodeError:
        raise RequestError("request body is not UTF-8") from None
    except json.JSONDecodeError as e:
        raise RequestError(f"request body is not valid JSON: {e.msg} at line {e.lineno} column {e.colno}") from None
    if not isinstance(data, dict):
        raise RequestError(f"expected a JSON object, got {type(data).__name__}")
    return data


def _only(body: dict, allowed: set[str]) -> None:
    extra = sorted(set(body) - allowed)
    if extra:
        raise RequestError(f"unknown field(s) {extra}; expected only {sorted(allowed)}")


def _number(body: dict, key: str, default: float | None = None) -> float:
    if key not in body or body[key] is None:
        if default is None:
            raise RequestError(f"'{key}' is required (a finite number)")
        return default
    v = body[key]
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise RequestError(f"'{key}' must be a number, got {type(v).__name__} {v!r}")
    if not math.isfinite(v):
        raise RequestError(f"'{key}' must be finite, got {v!r}")
    return float(v)


def _inside(x: float, y: float, extent: tuple[float, float, float, float]) -> None:
    x0, y0, x1, y1 = extent
    if not (x0 <= x < x1 and y0 <= y < y1):
        raise RequestError(f"point ({x:.3f}, {y:.3f}) lies outside the map x ∈ [{x0}, {x1}), y ∈ [{y0}, {y1})")


#: A yaw beyond this (rad) is certainly a unit mistake (degrees sent as radians).
MAX_ABS_YAW = 4 * math.pi


def _yaw(body: dict) -> float:
    yaw = _number(body, "yaw", 0.0)
    if abs(yaw) > MAX_ABS_YAW:
        raise RequestError(f"'yaw' must be in radians with |yaw| ≤ {MAX_ABS_YAW:.2f}, got {yaw}")
    return yaw


@dataclass(frozen=True)
class FootholdRequest:
    x: float
    y: float
    yaw: float
    side: Literal["left", "right"] | None  # None: the session's alternation picks it


def foothold_request(body: dict, extent: tuple[float, float, float, float]) -> FootholdRequest:
    """`{"x", "y", "yaw"?, "side"?}`: side is "left", "right", or "auto"/absent for alternation."""
    _only(body, {"x", "y", "yaw", "side"})
    x, y = _number(body, "x"), _number(body, "y")
    _inside(x, y, extent)
    side = body.get("side", "auto")
    if side is None:
        side = "auto"
    if side not in ("left", "right", "auto"):
        raise RequestError(f'\'side\' must be "left", "right" or "auto", got {side!r}')
    return FootholdRequest(x, y, _yaw(body), None if side == "auto" else side)


@dataclass(frozen=True)
class GoalRequest:
    x: float
    y: float
    yaw: float


def goal_request(body: dict, extent: tuple[float, float, float, float]) -> GoalRequest:
    """`{"x", "y", "yaw"?}`: a goal pose for the planner (pelvis x, y, yaw)."""
    _only(body, {"x", "y", "yaw"})
    x, y = _number(body, "x"), _number(body, "y")
    _inside(x, y, extent)
    return GoalRequest(x, y, _yaw(body))


def empty_request(body: dict, what: str) -> None:
    """Requests that take no arguments (undo, clear, save, execute). Save never takes a path."""
    if body:
        raise RequestError(f"{what} takes no fields, got {sorted(body)} (the save path is chosen on the command line)")
