"""The package's layers: no import cycle, and no lower layer imports a higher one.

core (errors, validation, seeding, io, jit, progress, workers) ← plant ← control ← loop ←
study ← interop (gym, fmu: the tools of the field) ← campaign ← cli. Every ``import``/``from …
import`` in the source counts, including deferred imports inside functions and imports
under ``if TYPE_CHECKING``.
"""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx
import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "seacrane"
LAYERS = ("core", "plant", "control", "loop", "study", "interop", "campaign", "cli")
INTEROP = {"gym", "fmu"}
CORE = {"errors", "validation", "seeding", "io", "jit", "progress", "workers", "__init__"}


def _module(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _layer(module: str) -> str:
    parts = module.split(".")
    if len(parts) == 1:
        return "core"
    head = parts[1]
    if head in LAYERS:
        return head
    if head in INTEROP:
        return "interop"
    if head in ("cli", "__main__"):  # python -m seacrane is the command line
        return "cli"
    if head in CORE:
        return "core"
    raise AssertionError(f"{module}: not in a layer; add it to a subpackage or to CORE")


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    package = _module(path).rsplit(".", 0 if path.name == "__init__.py" else 1)[0]
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.startswith("seacrane")}
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")
                base = ".".join(anchor[: len(anchor) - node.level + 1] + ([base] if base else []))
            if base.startswith("seacrane"):
                for a in node.names:  # "from seacrane.plant import model" names a module
                    candidate = f"{base}.{a.name}"
                    out.add(candidate if _exists(candidate) else base)
    return out


def _exists(module: str) -> bool:
    path = SRC.parent.joinpath(*module.split("."))
    return path.with_suffix(".py").exists() or (path / "__init__.py").exists()


def _graph() -> nx.DiGraph:
    g = nx.DiGraph()
    for path in sorted(SRC.rglob("*.py")):
        mod = _module(path)
        g.add_node(mod)
        for imp in _imports(path):
            if imp != mod:
                g.add_edge(mod, imp)
    return g


def test_every_module_is_in_a_layer():
    for mod in _graph().nodes:
        assert _layer(mod) in LAYERS


def test_no_lower_layer_imports_a_higher_one():
    bad = []
    for a, b in _graph().edges:
        if LAYERS.index(_layer(b)) > LAYERS.index(_layer(a)):
            bad.append(f"{a} ({_layer(a)}) imports {b} ({_layer(b)})")
    assert not bad, "\n".join(bad)


def test_no_import_cycles():
    g = _graph()
    # a package's __init__ importing nothing is the rule here; cycles between modules are bugs
    cycles = list(nx.simple_cycles(g))
    assert not cycles, f"import cycles: {cycles[:5]}"


@pytest.mark.parametrize("layer", LAYERS[1:-1])
def test_each_layer_is_a_folder(layer):
    for folder in INTEROP if layer == "interop" else (layer,):  # interop: one per tool
        assert (SRC / folder / "__init__.py").exists()
