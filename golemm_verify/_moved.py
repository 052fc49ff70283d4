"""Import paths of modules that moved into the layer folders, kept working (issue 17).

Before the layers had folders, the oracle's modules sat at the top level
(``golemm_verify.world``, ``golemm_verify.solve``, ``golemm_verify.world_file``,
``golemm_verify.testing``, ...), and the README, the docs, the test kit and
users' code import them from there.  :data:`MOVED` maps each old dotted path to
its new one; :class:`MovedModuleFinder`, installed by ``golemm_verify/__init__.py``,
answers an import of an old path (or of anything below it, such as
``golemm_verify.worlds.grid``) with the *same module object* as the new path, so
``from golemm_verify.solve import solve_wvf`` and monkeypatching through the old
name keep working, and no copy of any module exists.

>>> import golemm_verify.solve, golemm_verify.core.solve
>>> golemm_verify.solve is golemm_verify.core.solve
True
>>> resolve("golemm_verify.worlds.grid")
'golemm_verify.core.worlds.grid'
>>> resolve("golemm_verify.core.world") is None
True
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys

#: Old dotted path -> new dotted path (a package's submodules follow it).
MOVED: dict[str, str] = {
    "golemm_verify._jit": "golemm_verify.core._jit",
    "golemm_verify.arithmetic": "golemm_verify.core.arithmetic",
    "golemm_verify.errors": "golemm_verify.core.errors",
    "golemm_verify.world": "golemm_verify.core.world",
    "golemm_verify.worlds": "golemm_verify.core.worlds",
    "golemm_verify.rewards": "golemm_verify.core.rewards",
    "golemm_verify.reachability": "golemm_verify.core.reachability",
    "golemm_verify.diameter": "golemm_verify.core.diameter",
    "golemm_verify.solve": "golemm_verify.core.solve",
    "golemm_verify.fastsolve": "golemm_verify.core.fastsolve",
    "golemm_verify.fastsolve.symmetry": "golemm_verify.core.symmetry",
    "golemm_verify.policies": "golemm_verify.core.policies",
    "golemm_verify.world_file": "golemm_verify.files.world_file",
    "golemm_verify.interfaces.answers": "golemm_verify.files.answers",
    "golemm_verify.learning.sweep": "golemm_verify.files.sweep",
    "golemm_verify.learning._sweep_demo": "golemm_verify.files._sweep_demo",
    "golemm_verify.strategies": "golemm_verify.instances.strategies",
    "golemm_verify.proof_algebra": "golemm_verify.claims.proof_algebra",
    "golemm_verify.reports": "golemm_verify.claims.reports",
    "golemm_verify.testing": "golemm_verify.interfaces.testing",
    "golemm_verify.pytest_plugin": "golemm_verify.interfaces.pytest_plugin",
    "golemm_verify.crosscheck": "golemm_verify.interfaces.crosscheck",
    "golemm_verify.crosscheck.cli": "golemm_verify.cli.crosscheck",
    "golemm_verify.claims.cli": "golemm_verify.cli.check",
    "golemm_verify.claims.scopes": "golemm_verify.scopes.catalogue",
    "golemm_verify.claims.exhaustive": "golemm_verify.scopes.exhaustive",
    "golemm_verify.learning.cli": "golemm_verify.cli.learn",
    "golemm_verify.interfaces.cli": "golemm_verify.cli.compare",
}


def resolve(name: str) -> str | None:
    """The new dotted path of an old one (the longest moved prefix decides), or None if ``name`` did not move."""
    parts = name.split(".")
    for k in range(len(parts), 1, -1):
        new = MOVED.get(".".join(parts[:k]))
        if new is not None:
            return ".".join([new, *parts[k:]])
    return None


class MovedModuleFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Imports an old path as the module at its new path (one module object under both names)."""

    def find_spec(self, fullname, path=None, target=None):
        new = resolve(fullname)
        if new is None:
            return None
        real = importlib.util.find_spec(new)
        if real is None:
            return None
        return importlib.util.spec_from_loader(fullname, self, is_package=real.submodule_search_locations is not None)

    def create_module(self, spec):
        module = importlib.import_module(resolve(spec.name))
        spec.loader_state = module.__spec__
        return module

    def exec_module(self, module) -> None:
        # the import system has just set the alias's spec on the real module: give it back its own
        module.__spec__ = module.__spec__.loader_state


def install() -> None:
    """Put the finder first on ``sys.meta_path`` (once)."""
    if not any(isinstance(f, MovedModuleFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, MovedModuleFinder())
