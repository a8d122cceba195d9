"""Policy names for the runner: ``hold``, ``replay``, ``expert``, a name under ``policies/``, a path.

A name resolves, in this order, to: a built-in (``hold``, ``replay``); a factory registered at run
time with :func:`register_policy`; a factory declared as an entry point of the group
``strider_plan.policies`` (the one table is ``[project.entry-points."strider_plan.policies"]`` in
``pyproject.toml``: ``expert`` is ``strider_plan.experts.policy:make_policy``), loaded on first use;
a policy folder given as a path or by name under ``policies/``. This layer imports none of the
packages that provide policies.
"""

from __future__ import annotations

from collections.abc import Callable
from importlib.metadata import EntryPoint, entry_points
from pathlib import Path

from strider_plan.robots import RobotConfig
from strider_plan.sim.builtin import BUILTIN
from strider_plan.sim.card import CardError
from strider_plan.sim.loaders import load_policy
from strider_plan.sim.policy import Policy

__all__ = ["register_policy", "resolve_policy", "check_policy", "registered_names", "policy_folder", "POLICIES_DIR", "ENTRY_POINT_GROUP"]

#: Folder of trained policies (one sub-folder with a policy.yaml each), at the repository root.
POLICIES_DIR = Path(__file__).resolve().parents[2] / "policies"

Factory = Callable[..., Policy]  # factory(role, cfg) -> Policy
_REGISTRY: dict[str, Factory] = {}


def register_policy(name: str, factory: Factory) -> None:
    """Make ``name`` resolvable: ``factory(role, cfg)`` returns a Policy for role lower | upper."""
    _REGISTRY[name] = factory


#: Entry-point group of the policy factories other packages declare.
ENTRY_POINT_GROUP = "strider_plan.policies"


def _declared() -> dict[str, EntryPoint]:
    return {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP)}


def registered_names() -> list[str]:
    return sorted({*BUILTIN, *_REGISTRY, *_declared()})


def _find(spec: str) -> tuple[str, object] | None:
    """What a name or path resolves to (kind, target), without building the policy; None: nothing."""
    if spec in BUILTIN:
        return "builtin", BUILTIN[spec]
    if spec in _REGISTRY:
        return "registered", _REGISTRY[spec]
    declared = _declared()
    if spec in declared:
        return "declared", declared[spec]
    folder = policy_folder(spec)
    return ("folder", folder) if folder is not None else None


def policy_folder(spec: str) -> Path | None:
    """The policy folder (or card path) ``spec`` names: a path that exists, else a folder under
    :data:`POLICIES_DIR`; None: neither."""
    if Path(spec).exists():
        return Path(spec)
    if (POLICIES_DIR / spec).is_dir():
        return POLICIES_DIR / spec
    return None


def _unknown(spec: str) -> CardError:
    names = ", ".join(registered_names())
    return CardError(f"policy {spec!r}: not a built-in or declared name ({names}; declared: entry points of {ENTRY_POINT_GROUP!r}), not under {POLICIES_DIR}, not a path")


def check_policy(spec: str) -> None:
    """Raise CardError, naming what exists, when ``spec`` is no policy name, folder or path (checks before a run starts)."""
    if _find(spec) is None:
        raise _unknown(spec)


def resolve_policy(spec: str, role: str, cfg: RobotConfig) -> Policy:
    """A policy from a name or a path (see module docstring); a clear error when none fits."""
    found = _find(spec)
    if found is None:
        raise _unknown(spec)
    kind, target = found
    if kind == "builtin":
        return target(cfg, role)
    if kind == "registered":
        return target(role, cfg)
    if kind == "declared":
        return target.load()(role, cfg)
    return load_policy(target, cfg)
