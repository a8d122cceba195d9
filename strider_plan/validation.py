"""Reading and validating the project's YAML files: one loader, readable messages (file, field
path, what was expected) for every kind of file (robot configs, scenarios, model cards, training
configs)."""

from __future__ import annotations

from pathlib import Path
from typing import TypeVar

import yaml
from pydantic import BaseModel, ValidationError

__all__ = ["format_validation_error", "read_yaml_mapping", "load_yaml_model"]

M = TypeVar("M", bound=BaseModel)


def format_validation_error(source: str, what: str, err: ValidationError) -> str:
    """One line per problem: `  field.path: message (got value)`, under `source: invalid <what>`."""
    lines = [f"{source}: invalid {what} ({err.error_count()} error(s))"]
    for e in err.errors():
        loc = ".".join(str(p) for p in e["loc"]) or "<root>"
        msg = e["msg"]
        if e["type"] == "extra_forbidden":
            msg = f"unknown key (not part of the {what} schema)"
        elif e["type"] == "union_tag_invalid":
            msg = f"unknown type {e['input'].get('type')!r}; expected one of {e['ctx']['expected_tags']}"
        got = e.get("input")
        got_s = "" if isinstance(got, (dict, list)) or got is None else f" (got {got!r})"
        lines.append(f"  {loc}: {msg}{got_s}")
    return "\n".join(lines)


def read_yaml_mapping(path: str | Path, what: str, error: type[Exception]) -> dict:
    """The top-level mapping of the YAML file ``path``; ``error`` (naming the file) when it cannot
    be read, is not YAML, or is not a mapping."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise error(f"{path}: cannot read the {what} ({e.strerror or e})") from None
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise error(f"{path}: not valid YAML: {e}") from None
    if not isinstance(data, dict):
        raise error(f"{path}: expected a mapping at the top level of the {what}, got {type(data).__name__}")
    return data


def load_yaml_model(path: str | Path, model: type[M], what: str, error: type[Exception]) -> M:
    """Read ``path`` and validate it as ``model``; every failure raises ``error`` naming the file
    and, for invalid fields, each field path and what was expected."""
    data = read_yaml_mapping(path, what, error)
    try:
        return model.model_validate(data)
    except ValidationError as e:
        raise error(format_validation_error(str(path), what, e)) from None
