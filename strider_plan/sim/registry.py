"""Policy names for the runner: ``hold``, ``replay``, ``expert``, a name under ``policies/``, a path.

``expert`` (and any other name) can be registered by another module with :func:`register_policy`;
``strider_plan.experts`` is imported on the first lookup of an unregistered name, so its
registrations take effect. It may also expose ``make_policy(role, cfg, **kw) -> Policy``, which
``expert`` falls back to.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from pathlib import Path

from strider_plan.robots import RobotConfig
from strider_plan.sim.builtin import BUILTIN
from strider_plan.sim.card import CardError
from strider_plan.sim.loaders import load_policy
from strider_plan.sim.policy import Policy

__all__ = ["register_policy", "resolve_policy", "registered_names", "POLICIES_DIR"]

#: Folder of trained policies (one sub-folder with a policy.yaml each), at the repository root.
POLICIES_DIR = Path(__file__).resolve().parents[2] / "policies"

Factory = Callable[..., Policy]  # factory(role, cfg) -> Policy
_REGISTRY: dict[str, Factory] = {}


def register_policy(name: str, factory: Factory) -> None:
    """Make ``name`` resolvable: ``factory(role, cfg)`` returns a Policy for role lower | upper."""
    _REGISTRY[name] = factory


def registered_names() -> list[str]:
    return sorted({*BUILTIN, *_REGISTRY})


def _experts_module():
    try:
        return importlib.import_module("strider_plan.experts")
    except ModuleNotFoundError as e:
        if e.name == "strider_plan.experts":
            return None
        raise


def resolve_policy(spec: str, role: str, cfg: RobotConfig) -> Policy:
    """A policy from a name or a path (see module docstring); a clear error when none fits."""
    if spec in BUILTIN:
        return BUILTIN[spec](cfg, role)
    if spec not in _REGISTRY:
        mod = _experts_module()
        if spec not in _REGISTRY and spec == "expert":
            make = getattr(mod, "make_policy", None) if mod is not None else None
            if make is None:
                raise CardError(
                    "policy 'expert': strider_plan.experts registers no 'expert' policy (it should call strider_plan.sim.registry.register_policy('expert', factory) or define make_policy(role, cfg))"
                )
            return make(role, cfg)
    if spec in _REGISTRY:
        return _REGISTRY[spec](role, cfg)
    p = Path(spec)
    if p.exists():
        return load_policy(p, cfg)
    if (POLICIES_DIR / spec).is_dir():
        return load_policy(POLICIES_DIR / spec, cfg)
    raise CardError(f"policy {spec!r}: not a built-in ({', '.join(registered_names())}), not under {POLICIES_DIR}, not a path")
