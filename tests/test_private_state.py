"""No module of the app reads another object's private state (``obj._name``).

A leading underscore says "this module's business": a name another module
relies on gets a public method or property instead, so the two can be
read, and changed, one at a time. Read statically with :mod:`ast` over
``viewer/qt``: an attribute ``X._name`` is allowed only on ``self``,
``cls``, ``super()`` or a class of the same module.
"""

from __future__ import annotations

import ast
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def private_reads(source: str) -> list[tuple[int, str]]:
    """(line, text) of every ``X._name`` whose X is not self, cls, super() or a local class."""
    tree = ast.parse(source)
    own = {n.name for n in ast.walk(tree) if isinstance(n, ast.ClassDef)} | {"self", "cls"}
    out = []
    for node in ast.walk(tree):
        if not isinstance(node, ast.Attribute):
            continue
        name = node.attr
        if not name.startswith("_") or name.startswith("__"):
            continue
        base = node.value
        if isinstance(base, ast.Name) and base.id in own:
            continue
        if isinstance(base, ast.Call) and getattr(base.func, "id", None) == "super":
            continue
        out.append((node.lineno, f"{ast.unparse(base)}.{name}"))
    for node in ast.walk(tree):  # getattr(obj, "_name") is the same read
        if (
            isinstance(node, ast.Call)
            and getattr(node.func, "id", None) in ("getattr", "hasattr")
            and len(node.args) >= 2
            and isinstance(node.args[1], ast.Constant)
            and str(node.args[1].value).startswith("_")
            and not (isinstance(node.args[0], ast.Name) and node.args[0].id in own)
        ):
            out.append((node.lineno, ast.unparse(node)))
    return out


def reads_under(folder: Path) -> list[str]:
    """Every private read in the Python files under ``folder``, as ``path:line: code``."""
    found = []
    for path in sorted(folder.rglob("*.py")):
        rel = path.relative_to(ROOT)
        found += [f"{rel}:{n}: {t}" for n, t in private_reads(path.read_text(encoding="utf-8"))]
    return found


def test_viewer_qt_reads_no_private_state_across_objects():
    found = reads_under(ROOT / "viewer" / "qt")
    assert not found, "private reads:\n" + "\n".join(found)


def test_the_gui_tests_read_no_private_state_either():
    """The GUI tests use the objects' public API, so a private name can change freely."""
    found = reads_under(ROOT / "tests" / "qt")
    assert not found, "private reads:\n" + "\n".join(found)


def test_the_check_sees_a_private_read():
    src = (
        "class A:\n"
        "    def f(self, other):\n"
        "        self._ok = A._also_ok\n"
        "        return other._timer, getattr(other, '_ref'), super()._fine\n"
    )
    assert [t for _, t in private_reads(src)] == ["other._timer", "getattr(other, '_ref')"]
