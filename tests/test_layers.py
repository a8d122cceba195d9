"""Imports run one way: no module imports a layer above its own (docs/architecture.md lists the layers).

Every module of ``strider_plan`` is parsed (ast, nothing imported); each ``import`` / ``from … import``
of a ``strider_plan`` module, at the top of the file or inside a function, is checked against the
layer table below. Within one layer any import is allowed.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "strider_plan"

#: The layers, bottom first: a module belongs to the longest prefix that names it.
LAYERS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("base", ("strider_plan.frames", "strider_plan.polygon", "strider_plan.validation", "strider_plan.errors", "strider_plan.jobs", "strider_plan.commands.layout")),
    ("data", ("strider_plan.robots", "strider_plan.scenario", "strider_plan.terrain")),
    ("draw", ("strider_plan.draw",)),
    ("footholds", ("strider_plan.footholds",)),
    ("planning", ("strider_plan.planning", "strider_plan.bench.plan_suite")),
    ("wbik", ("strider_plan.wbik",)),
    ("commands", ("strider_plan.commands",)),
    ("sim", ("strider_plan.sim",)),
    ("experts", ("strider_plan.experts",)),
    ("learning", ("strider_plan.learning",)),
    ("reproduce", ("strider_plan.reproduce",)),
    ("viz", ("strider_plan.viz",)),
    ("bench", ("strider_plan.bench",)),
    ("cli", ("strider_plan", "strider_plan.cli", "strider_plan.demo")),
)


def layer_of(module: str) -> int:
    best, length = -1, -1
    for i, (_, prefixes) in enumerate(LAYERS):
        for p in prefixes:
            if (module == p or module.startswith(p + ".")) and len(p) > length:
                best, length = i, len(p)
    assert best >= 0, f"{module} is in no layer of tests/test_layers.py"
    return best


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _submodule_or(module: str, name: str) -> str:
    """``module.name`` where that is a module of the package (``from strider_plan import experts``), else ``module``."""
    rel = Path(*f"{module}.{name}".split(".")[1:])
    return f"{module}.{name}" if (PACKAGE / rel).is_dir() or (PACKAGE / rel).with_suffix(".py").is_file() else module


def imported(source: str, mod: str, is_package: bool = False) -> list[tuple[str, int]]:
    """The strider_plan modules that module ``mod``'s source imports, with their lines (relative imports resolved)."""
    package = mod if is_package else mod.rpartition(".")[0]
    out = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            out += [(a.name, node.lineno) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            out += [(_submodule_or(target, a.name), node.lineno) for a in node.names]
    return list(dict.fromkeys((m, line) for m, line in out if m == "strider_plan" or m.startswith("strider_plan.")))


def test_every_module_has_a_layer() -> None:
    for path in PACKAGE.rglob("*.py"):
        layer_of(module_name(path))


def test_no_module_imports_a_layer_above_its_own() -> None:
    upward = []
    for path in sorted(PACKAGE.rglob("*.py")):
        mod = module_name(path)
        own = layer_of(mod)
        for target, line in imported(path.read_text(), mod, path.name == "__init__.py"):
            if layer_of(target) > own:
                upward.append(f"{path.relative_to(PACKAGE.parent)}:{line}: {mod} ({LAYERS[own][0]}) imports {target} ({LAYERS[layer_of(target)][0]})")
    assert not upward, "imports that run up the layers:\n" + "\n".join(upward)


def test_the_check_sees_an_upward_import() -> None:
    """Relative and absolute imports, at the top or in a function, are resolved to their layer."""
    src = "from ..sim.runner import run\nimport numpy\n\ndef f():\n    from strider_plan.draw import topview\n    from . import step_model\n"
    found = imported(src, "strider_plan.planning.x")
    assert found == [("strider_plan.sim.runner", 1), ("strider_plan.draw.topview", 5), ("strider_plan.planning.step_model", 6)]
    assert [layer_of(m) > layer_of("strider_plan.planning.x") for m, _ in found] == [True, False, False]
