"""The layer rules, read from the source: which part of ``viewer`` may import what.

* Only ``viewer.qt`` imports Qt (PySide6, its shiboken6, pyqtgraph).
* ``viewer.scene``, ``viewer.render`` and ``viewer.analysis`` import neither
  Qt nor VTK (vtk, vtkmodules, pyvista); the one exception is file reading,
  ``viewer.scene.sources``, which may import VTK (never Qt).
* Those three never import ``viewer.qt`` or ``viewer.reference``: the
  renderer and its analysis run without a window and without VTK.

The import graph is read statically (``ast``) from every module of the
package, with the imports inside functions (the lazy ones) and
``importlib.import_module("...")`` with a literal name, so a rule is held
even on a path no test happens to run.
"""

from __future__ import annotations

import ast
from pathlib import Path

import viewer

PACKAGE = Path(viewer.__file__).parent
QT = ("PySide6", "shiboken6", "pyqtgraph")
VTK = ("vtk", "vtkmodules", "pyvista")
CORE = ("viewer.scene", "viewer.render", "viewer.analysis")
APP_ONLY = ("viewer.qt", "viewer.reference")
#: modules of the core allowed to import VTK, and why
VTK_EXCEPTIONS = {"viewer.scene.sources": "reads mesh files with pyvista"}


def _within(name: str, packages: tuple[str, ...]) -> bool:
    return any(name == p or name.startswith(p + ".") for p in packages)


def module_name(path: Path) -> str:
    """``viewer/scene/sources.py`` -> ``viewer.scene.sources``; a package is its folder."""
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports_of(source: str, module: str, is_package: bool = False) -> list[tuple[int, str]]:
    """Every module ``source`` imports, anywhere in it: (line, absolute dotted name).

    ``from a import b`` yields ``a`` and ``a.b`` (``b`` may be a submodule);
    relative imports are resolved against ``module``.
    """
    package = module if is_package else module.rpartition(".")[0]
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                parent = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join([*parent, *([base] if base else [])])
            found.append((node.lineno, base))
            found += [(node.lineno, f"{base}.{alias.name}") for alias in node.names]
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Attribute | ast.Name)
            and (getattr(node.func, "attr", None) or getattr(node.func, "id", None))
            in ("import_module", "__import__")
            and node.args
            and isinstance(node.args[0], ast.Constant)
            and isinstance(node.args[0].value, str)
        ):
            found.append((node.lineno, node.args[0].value))
    return found


def violations(module: str, imports: list[tuple[int, str]]) -> list[str]:
    """The layer rules ``module``'s imports break, one message per import."""
    out = []
    for line, name in imports:
        where = f"{module} (line {line}) imports {name}"
        if _within(name, QT) and not _within(module, ("viewer.qt",)):
            out.append(f"{where}: only viewer.qt may import Qt")
        if not _within(module, CORE):
            continue
        if _within(name, VTK) and module not in VTK_EXCEPTIONS:
            out.append(f"{where}: scene, render and analysis do not import VTK")
        if _within(name, APP_ONLY):
            out.append(f"{where}: scene, render and analysis do not import the app or VTK")
    return out


def package_imports() -> dict[str, list[tuple[int, str]]]:
    """The imports of every module of the installed ``viewer`` package."""
    graph = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        name = module_name(path)
        graph[name] = imports_of(path.read_text("utf-8"), name, path.name == "__init__.py")
    return graph


def test_the_package_keeps_its_layers():
    graph = package_imports()
    assert "viewer.scene.sources" in graph and "viewer.qt" in graph  # the walk found them
    assert any(_within(n, QT) for imps in graph.values() for _, n in imps)  # and Qt in qt
    broken = [msg for module, imps in graph.items() for msg in violations(module, imps)]
    assert not broken, "layer rules broken:\n" + "\n".join(broken)


def test_the_exception_is_still_needed():
    # if sources.py stops importing VTK, the exception should go too
    imps = package_imports()["viewer.scene.sources"]
    assert any(_within(n, VTK) for _, n in imps)


def test_relative_and_lazy_imports_are_resolved():
    src = "from . import plyfile\nfrom ..qt.window import Window\ndef f():\n    from .. import qt\n"
    names = [n for _, n in imports_of(src, "viewer.scene.sources")]
    assert names == [
        "viewer.scene",
        "viewer.scene.plyfile",
        "viewer.qt.window",
        "viewer.qt.window.Window",
        "viewer",
        "viewer.qt",
    ]
    assert next(n for _, n in imports_of("from .mesh import Mesh", "viewer.scene", True)) == (
        "viewer.scene.mesh"
    )


def test_a_broken_rule_fails_with_the_module_and_the_import():
    src = (
        "import numpy as np\n"
        "def draw():\n"
        "    import PySide6.QtGui\n"  # lazy, inside a function
        "    from ..reference import render_reference\n"
        "    importlib.import_module('pyvista')\n"
    )
    msgs = violations("viewer.render.fake", imports_of(src, "viewer.render.fake"))
    assert msgs[0] == (
        "viewer.render.fake (line 3) imports PySide6.QtGui: only viewer.qt may import Qt"
    )
    assert any("line 4) imports viewer.reference:" in m for m in msgs)
    assert any("line 5) imports pyvista:" in m for m in msgs)
    # the named exception lets VTK into file reading, never Qt
    assert violations("viewer.scene.sources", imports_of("import pyvista", "x")) == []
    assert violations("viewer.scene.sources", imports_of("import shiboken6", "x"))
    assert violations("viewer.scene.mesh", imports_of("from vtkmodules import util", "x"))
    # outside the core only the Qt rule holds; inside viewer.qt, none
    assert violations("viewer.pictures", imports_of("import pyvista", "x")) == []
    assert violations("viewer.bench", imports_of("import pyqtgraph", "x"))
    assert violations("viewer.qt.window", imports_of("import PySide6, pyvista", "x")) == []
