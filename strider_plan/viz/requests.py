"""The viewer's JSON requests as pydantic models: types, finite numbers, inside the map, no extra keys.

Every failure raises `RequestError`, whose message (which field, what was expected, what came)
goes back to the client with HTTP 400.
"""

from __future__ import annotations

import json
import math
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, ValidationInfo, field_validator, model_validator

__all__ = ["MAX_BODY", "MAX_ABS_YAW", "RequestError", "parse_json_object", "FootholdRequest", "GoalRequest", "foothold_request", "goal_request", "empty_request"]

#: Largest request body accepted (bytes).
MAX_BODY = 16 * 1024
#: A yaw beyond this (rad) is certainly a unit mistake (degrees sent as radians).
MAX_ABS_YAW = 4 * math.pi

Extent = tuple[float, float, float, float]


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


class _PoseRequest(BaseModel):
    """A point on the map and a yaw; ``context={"extent": (x0, y0, x1, y1)}`` bounds the point."""

    model_config = ConfigDict(extra="forbid", frozen=True, strict=True)

    x: float = Field(allow_inf_nan=False)
    y: float = Field(allow_inf_nan=False)
    yaw: float = Field(0.0, allow_inf_nan=False)

    @field_validator("x", "y", mode="before")
    @classmethod
    def _given(cls, v: Any, info: ValidationInfo) -> Any:
        if v is None:
            raise ValueError(f"'{info.field_name}' is required (a finite number)")
        return v

    @field_validator("yaw", mode="before")
    @classmethod
    def _null_yaw(cls, v: Any) -> Any:
        return 0.0 if v is None else v

    @field_validator("yaw")
    @classmethod
    def _radians(cls, v: float) -> float:
        if abs(v) > MAX_ABS_YAW:
            raise ValueError(f"'yaw' must be in radians with |yaw| ≤ {MAX_ABS_YAW:.2f}, got {v}")
        return v

    @model_validator(mode="after")
    def _inside(self, info: ValidationInfo) -> _PoseRequest:
        x0, y0, x1, y1 = (info.context or {})["extent"]
        if not (x0 <= self.x < x1 and y0 <= self.y < y1):
            raise ValueError(f"point ({self.x:.3f}, {self.y:.3f}) lies outside the map x ∈ [{x0}, {x1}), y ∈ [{y0}, {y1})")
        return self


class FootholdRequest(_PoseRequest):
    """`{"x", "y", "yaw"?, "side"?}`: side is "left", "right", or "auto"/absent/null for the session's alternation (None)."""

    side: Literal["left", "right"] | None = None

    @field_validator("side", mode="before")
    @classmethod
    def _auto(cls, v: Any) -> Any:
        return None if v in (None, "auto") else v


class GoalRequest(_PoseRequest):
    """`{"x", "y", "yaw"?}`: a goal pose for the planner (pelvis x, y, yaw)."""


def _message(model: type[BaseModel], err: ValidationError) -> str:
    """The old messages, one per problem: which field, what was expected, what came."""
    out: list[str] = []
    extra = sorted(str(e["loc"][0]) for e in err.errors() if e["type"] == "extra_forbidden")
    if extra:
        out.append(f"unknown field(s) {extra}; expected only {sorted(model.model_fields)}")
    for e in err.errors():
        key, kind, got = (str(e["loc"][0]) if e["loc"] else ""), e["type"], e.get("input")
        if kind == "extra_forbidden":
            continue
        if kind == "missing":
            out.append(f"'{key}' is required (a finite number)")
        elif kind == "finite_number":
            out.append(f"'{key}' must be finite, got {got!r}")
        elif kind == "literal_error":
            out.append(f'\'{key}\' must be "left", "right" or "auto", got {got!r}')
        elif kind == "value_error":
            out.append(str(e["ctx"]["error"]))
        elif kind.startswith("float"):
            out.append(f"'{key}' must be a number, got {type(got).__name__} {got!r}")
        else:
            out.append(f"'{key}': {e['msg']} (got {got!r})")
    return "; ".join(out)


def _parse(model: type[_PoseRequest], body: dict, extent: Extent) -> Any:
    try:
        return model.model_validate(body, context={"extent": extent})
    except ValidationError as e:
        raise RequestError(_message(model, e)) from None


def foothold_request(body: dict, extent: Extent) -> FootholdRequest:
    """A clicked foothold, checked against the map's extent."""
    return _parse(FootholdRequest, body, extent)


def goal_request(body: dict, extent: Extent) -> GoalRequest:
    """A planner goal, checked against the map's extent."""
    return _parse(GoalRequest, body, extent)


def empty_request(body: dict, what: str) -> None:
    """Requests that take no arguments (undo, clear, save, execute). Save never takes a path."""
    if body:
        raise RequestError(f"{what} takes no fields, got {sorted(body)} (the save path is chosen on the command line)")
