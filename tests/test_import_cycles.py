"""The ``viewer`` package imports without a cycle, lazy imports included.

The graph is read from the source with :mod:`ast`, not by importing it, so
an import inside a function (a *lazy* one, run when first called) counts
as much as one at the top of a module: a cycle through a lazy import
works only as long as nobody calls the function during the other
module's import, and it makes the modules impossible to read one after
the other. Imports under ``if TYPE_CHECKING:`` are left out: they never
run, and they are how a type hint names a class without importing it.

An edge goes from a module to each module it names: ``import a.b`` and
``from a import b`` (when ``a/b.py`` or ``a/b/`` exists) name ``a.b``,
``from a import name`` names ``a``. Importing ``a.b`` runs the package
``a``'s ``__init__`` first, so that is an edge too, unless ``a`` is a
package of the importing module itself (then it is already being
imported: ``a/__init__.py`` importing ``.c``, which imports ``.b``, is
fine).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def module_names(package: Path) -> dict[str, Path]:
    """Every module of ``package`` (a directory) by its dotted name."""
    out = {}
    base = package.parent
    for path in sorted(package.rglob("*.py")):
        parts = list(path.relative_to(base).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _type_checking_only(node: ast.If) -> bool:
    t = node.test
    return (isinstance(t, ast.Name) and t.id == "TYPE_CHECKING") or (
        isinstance(t, ast.Attribute) and t.attr == "TYPE_CHECKING"
    )


def _imports(tree: ast.AST):
    """Every Import / ImportFrom node that can run (not under ``if TYPE_CHECKING``)."""
    stack = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.If) and _type_checking_only(node):
            stack.extend(node.orelse)
            continue
        if isinstance(node, (ast.Import, ast.ImportFrom)):
            yield node
        stack.extend(ast.iter_child_nodes(node))


def import_graph(package: Path) -> dict[str, set[str]]:
    """module -> the modules of ``package`` it imports (anywhere in its body)."""
    modules = module_names(package)
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for name, path in modules.items():
        is_package = path.name == "__init__.py"
        here = name if is_package else name.rpartition(".")[0]
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
        for node in _imports(tree):
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            else:
                if node.level:
                    parts = here.split(".")
                    base = ".".join(parts[: len(parts) - node.level + 1])
                    source = f"{base}.{node.module}" if node.module else base
                else:
                    source = node.module or ""
                targets = []
                for a in node.names:
                    sub = f"{source}.{a.name}"
                    targets.append(sub if sub in modules else source)
            own = {name.rsplit(".", k)[0] for k in range(name.count(".") + 1)}  # its packages
            for t in targets:
                # "import viewer.a.b.c" where c is a function's module: the longest module prefix
                while t and t not in modules:
                    t = t.rpartition(".")[0]
                while t and t not in own:  # the module and the packages run on the way to it
                    if t in modules:
                        graph[name].add(t)
                    t = t.rpartition(".")[0]
    return graph


def find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of ``graph`` as [a, b, ..., a], or None (depth-first, three colours)."""
    WHITE, GREY, BLACK = 0, 1, 2
    colour = dict.fromkeys(graph, WHITE)
    path: list[str] = []

    def visit(node: str) -> list[str] | None:
        colour[node] = GREY
        path.append(node)
        for nxt in sorted(graph[node]):
            if colour[nxt] == GREY:  # back edge: the path from nxt to here, and round
                return [*path[path.index(nxt) :], nxt]
            if colour[nxt] == WHITE:
                found = visit(nxt)
                if found:
                    return found
        path.pop()
        colour[node] = BLACK
        return None

    for start in sorted(graph):
        if colour[start] == WHITE:
            found = visit(start)
            if found:
                return found
    return None


def assert_no_cycle(graph: dict[str, set[str]]) -> None:
    cycle = find_cycle(graph)
    if cycle is not None:
        raise AssertionError("import cycle: " + " -> ".join(cycle))


def test_viewer_has_no_import_cycle():
    graph = import_graph(ROOT / "viewer")
    assert len(graph) > 50  # the whole package was read
    assert_no_cycle(graph)


def test_the_graph_sees_lazy_and_relative_imports():
    g = import_graph(ROOT / "viewer")
    assert "viewer.qt.main_window" in g["viewer.qt.app"]  # inside run_app: a lazy import
    assert "viewer.qt.theme" in g["viewer.qt.app"]  # from . import theme: a module
    assert "viewer.scene" in g["viewer.qt.controller"]  # from ..scene import Scene: the package


def _write(root: Path, files: dict[str, str]) -> Path:
    for rel, text in files.items():
        p = root / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text, encoding="utf-8")
    return root / "pkg"


def test_a_synthetic_lazy_cycle_is_found(tmp_path):
    pkg = _write(
        tmp_path,
        {
            "pkg/__init__.py": "",
            "pkg/a.py": "from .sub import b\n",
            "pkg/sub/__init__.py": "",
            "pkg/sub/b.py": "def f():\n    from ..c import thing\n",
            "pkg/c.py": "import pkg.a\nthing = 1\n",
            "pkg/d.py": "import typing\nif typing.TYPE_CHECKING:\n    from . import a\n",
        },
    )
    graph = import_graph(pkg)
    assert graph["pkg.d"] == set()  # a type-only import is no edge
    cycle = find_cycle(graph)
    assert cycle == ["pkg.a", "pkg.sub.b", "pkg.c", "pkg.a"]
    with pytest.raises(AssertionError, match=r"pkg\.a -> pkg\.sub\.b -> pkg\.c -> pkg\.a$"):
        assert_no_cycle(graph)


def test_a_cycle_through_a_packages_init_is_found(tmp_path):
    # reg/__init__ imports feat.panel, which imports reg.base: running reg/__init__ again
    pkg = _write(
        tmp_path,
        {
            "pkg/__init__.py": "",
            "pkg/reg/__init__.py": "from ..feat.panel import Panel\n",
            "pkg/reg/base.py": "",
            "pkg/feat/__init__.py": "",
            "pkg/feat/panel.py": "from ..reg.base import x\n",
        },
    )
    graph = import_graph(pkg)
    assert graph["pkg.feat.panel"] == {"pkg.reg.base", "pkg.reg"}
    assert find_cycle(graph) == ["pkg.feat.panel", "pkg.reg", "pkg.feat.panel"]


def test_no_cycle_in_a_synthetic_tree(tmp_path):
    pkg = _write(
        tmp_path,
        {"pkg/__init__.py": "from . import a\n", "pkg/a.py": "from . import b\n", "pkg/b.py": ""},
    )
    assert find_cycle(import_graph(pkg)) is None
