"""The package's layers (``golemm_verify/__init__.py``): each folder imports only from the folders below it,
and no module imports itself back through others (an import circle).

Every import statement counts, also those inside functions (a lazy import that reaches upward is still a
layer broken), read with :mod:`ast` from the source files, so nothing is executed.
"""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx
import pytest

PACKAGE = Path(__file__).resolve().parent.parent / "golemm_verify"

#: Layers from the bottom up; a module may import its own layer and the layers of lower rank.  Modules that
#: share a rank may not import each other (claims, learning and interfaces stand side by side).
RANKS = {
    "core": 0,
    "files": 1,
    "instances": 2,
    "claims": 3,
    "learning": 3,
    "interfaces": 3,
    "scopes": 4,
    "cli": 5,
}
#: The package's own top-level modules: the alias table of moved paths (imports nothing of ours), the
#: package's ``__init__`` (the alias table and the public names, from core) and ``python -m golemm_verify``.
TOP_LEVEL = {"golemm_verify._moved": -1, "golemm_verify": 0.5, "golemm_verify.__main__": 6}


def _modules(root: Path) -> dict[str, tuple[Path, bool]]:
    out = {}
    for path in root.rglob("*.py"):
        parts = list(path.relative_to(root.parent).with_suffix("").parts)
        is_package = parts[-1] == "__init__"
        if is_package:
            parts = parts[:-1]
        out[".".join(parts)] = (path, is_package)
    return out


def _targets(module: str, is_package: bool, node, known) -> list[str]:
    """The modules of ours that one import statement names (resolved to the longest known module)."""
    if isinstance(node, ast.Import):
        names = [alias.name for alias in node.names]
    else:
        if node.level:
            base = module.split(".") if is_package else module.split(".")[:-1]
            base = base[: len(base) - (node.level - 1)]
            source = ".".join(base + ([node.module] if node.module else []))
        else:
            source = node.module or ""
        names = [f"{source}.{alias.name}" if f"{source}.{alias.name}" in known else source for alias in node.names]
    out = []
    for name in names:
        if name.split(".")[0] != "golemm_verify":
            continue
        while name not in known and "." in name:
            name = name.rsplit(".", 1)[0]
        out.append(name)
    return out


def import_graph(root: Path = PACKAGE) -> nx.DiGraph:
    """Module -> module for every import statement of ours in the package under ``root``."""
    known = _modules(root)
    graph = nx.DiGraph()
    graph.add_nodes_from(known)
    for module, (path, is_package) in known.items():
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                for target in _targets(module, is_package, node, known):
                    if target != module:
                        graph.add_edge(module, target)
    return graph


def layer_of(module: str) -> tuple[str, int]:
    if module in TOP_LEVEL:
        return module, TOP_LEVEL[module]
    folder = module.split(".")[1]
    if folder not in RANKS:
        raise KeyError(f"{module} is in no layer: put it in one of {', '.join(RANKS)}")
    return folder, RANKS[folder]


def layer_violations(graph: nx.DiGraph) -> list[str]:
    out = []
    for source, target in graph.edges:
        if target == "golemm_verify" and source.startswith("golemm_verify."):
            continue  # the package itself (its version, its public names) is importable from anywhere
        (layer, rank), (target_layer, target_rank) = layer_of(source), layer_of(target)
        if layer == target_layer:
            continue
        if target_rank >= rank:
            out.append(f"{source} ({layer}) imports {target} ({target_layer})")
    return sorted(out)


def import_circles(graph: nx.DiGraph) -> list[list[str]]:
    """Import circles, a package's ``__init__`` importing its own submodules excepted (that is how a package
    offers its names; a submodule importing its package's ``__init__`` back is a circle)."""
    pruned = graph.copy()
    pruned.remove_edges_from([(a, b) for a, b in graph.edges if b.startswith(a + ".")])
    return [sorted(c) for c in nx.simple_cycles(pruned)]


def test_every_module_is_in_a_layer():
    assert [m for m in import_graph() if m not in TOP_LEVEL and m.split(".")[1] not in RANKS] == []


def test_each_layer_imports_only_from_below():
    assert layer_violations(import_graph()) == []


def test_no_import_circle():
    assert import_circles(import_graph()) == []


# ---------------------------------------------------------------------- the checks can fail
def _plant(tmp_path: Path, files: dict[str, str]) -> Path:
    root = tmp_path / "golemm_verify"
    for rel, text in {"__init__.py": "", **files}.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text)
    return root


def test_an_upward_import_is_reported(tmp_path):
    root = _plant(tmp_path, {
        "core/__init__.py": "", "core/world.py": "def f():\n    from ..claims import base\n",
        "claims/__init__.py": "", "claims/base.py": "from ..core import world\n",
    })
    assert layer_violations(import_graph(root)) == [
        "golemm_verify.core.world (core) imports golemm_verify.claims.base (claims)"]


def test_a_sideways_import_is_reported(tmp_path):
    root = _plant(tmp_path, {"learning/__init__.py": "", "learning/storage.py": "from ..claims.symmetry import f\n",
                             "claims/__init__.py": "", "claims/symmetry.py": "def f(): pass\n"})
    assert layer_violations(import_graph(root)) == [
        "golemm_verify.learning.storage (learning) imports golemm_verify.claims.symmetry (claims)"]


def test_a_circle_is_reported(tmp_path):
    root = _plant(tmp_path, {"core/__init__.py": "", "core/solve.py": "from .fastsolve import solver\n",
                             "core/fastsolve/__init__.py": "from .solver import x\n",
                             "core/fastsolve/solver.py": "x = 1\ndef g():\n    from ..solve import y\n"})
    circles = import_circles(import_graph(root))
    assert circles == [["golemm_verify.core.fastsolve.solver", "golemm_verify.core.solve"]]


def test_a_module_outside_the_layers_is_refused(tmp_path):
    root = _plant(tmp_path, {"helpers.py": "x = 1\n"})
    with pytest.raises(KeyError, match="in no layer"):
        layer_of(next(m for m in import_graph(root) if m.endswith("helpers")))


# ---------------------------------------------------------------------- moved paths stay importable
def test_old_import_paths_give_the_moved_modules():
    import importlib

    from golemm_verify._moved import MOVED

    for old, new in MOVED.items():
        assert importlib.import_module(old) is importlib.import_module(new), old
    from golemm_verify.world_file import load_world  # the README's and the test kit's documented names
    from golemm_verify.worlds.grid import grid_world

    from golemm_verify.files.world_file import load_world as documented

    assert load_world is documented and load_world.__module__ == "golemm_verify.files.world_format"
    assert grid_world.__module__ == "golemm_verify.core.worlds.grid"


def test_a_moved_module_keeps_its_own_spec():
    import importlib

    old = importlib.import_module("golemm_verify.diameter")
    assert old.__spec__.name == "golemm_verify.core.diameter"
    assert importlib.reload(old) is old
