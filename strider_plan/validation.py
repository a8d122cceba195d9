"""Readable messages for pydantic validation errors: file, field path, what was expected."""

from __future__ import annotations

from pydantic import ValidationError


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
