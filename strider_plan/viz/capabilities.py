"""Adapters to the planner, the whole-body IK and the MuJoCo runner, used where they are installed.

Each adapter reports whether its component can be used; where it cannot, `Unavailable` carries a
message the page shows as it is ("the footstep planner ... is not available yet").
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass


class Unavailable(RuntimeError):
    """A component the request needs is not part of this install (yet): HTTP 503 with this message."""


@dataclass(frozen=True)
class Capability:
    name: str
    available: bool
    message: str


def probe(module: str, attrs: tuple[str, ...], what: str) -> Capability:
    try:
        mod = importlib.import_module(module)
    except ModuleNotFoundError as e:
        if e.name is not None and module.startswith(e.name):
            return Capability(what, False, f"{what} ({module}) is not available yet")
        raise
    missing = [a for a in attrs if not hasattr(mod, a)]
    if missing:
        return Capability(what, False, f"{what} ({module}) is not available yet: it has no {', '.join(missing)}")
    return Capability(what, True, "")
