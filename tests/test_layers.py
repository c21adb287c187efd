"""The data flows one way: no module imports from a layer above its own.

assets -> scene (rendering beside it) -> sampling -> sim -> dataset -> generate -> learn ->
plan -> bench -> cli; ``errors``, ``frames``, ``paths`` and ``config`` lie under everything.
Imports are read from the source (``ast``), including those inside functions, so a hidden
circle (a scene module reaching into the simulation at run time) is found too.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import graspsim

PACKAGE = Path(graspsim.__file__).parent
LAYERS = (
    ("errors", "frames", "paths", "config", "__init__"),
    ("assets",),
    ("scene", "render", "views"),
    ("sampling",),
    ("sim",),
    ("dataset",),
    ("generate",),
    ("learn",),
    ("plan",),
    ("bench",),
    ("cli", "__main__"),
)
LEVEL = {name: level for level, names in enumerate(LAYERS) for name in names}


def _part(module: str) -> str:
    """The top-level part of ``graspsim.<part>...`` (a subpackage or a module)."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def _imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            if node.module == "graspsim":
                names |= {f"graspsim.{alias.name}" for alias in node.names}
            elif node.module.startswith("graspsim."):
                names.add(node.module)
        elif isinstance(node, ast.Import):
            names |= {a.name for a in node.names if a.name.startswith("graspsim.")}
    return names


SOURCES = sorted(PACKAGE.rglob("*.py"))


def test_every_part_of_the_package_has_a_layer():
    parts = {path.relative_to(PACKAGE).parts[0].removesuffix(".py") for path in SOURCES}
    assert parts - {"_data"} <= set(LEVEL), sorted(parts - set(LEVEL))


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(PACKAGE)))
def test_no_module_imports_from_a_layer_above_it(path):
    own = path.relative_to(PACKAGE).parts[0].removesuffix(".py")
    above = sorted(name for name in _imports(path) if LEVEL.get(_part(name), -1) > LEVEL[own])
    assert not above, f"{own} (layer {LEVEL[own]}) imports {above}"
