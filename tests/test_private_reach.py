"""No package reaches into another package's private members (read from the source with ast).

``collision`` once read ``arm._units`` and ``getattr(arm, "_urdf")`` of the model
layer's Arm: a rename there broke it silently. A private name (``_x``, not a dunder)
read off anything but ``self`` or ``cls`` is a reach; it is allowed when the name is
one the reaching module's own package defines on its classes (a package's modules
share their objects' internals, as collision/_path.py does its checker's), and refused
when only another package of the library defines it. A name no package of ours
defines (a third-party object's, a namedtuple's ``_replace``) is not this rule's.
"""

from __future__ import annotations

import ast
from collections import defaultdict
from pathlib import Path

import pytest

import cukekin

SRC = Path(cukekin.__file__).parent
SOURCES = sorted(SRC.rglob("*.py"))


def _package(path: Path) -> str:
    """'collision' for src/cukekin/collision/_checker.py; '' for a top-level module."""
    parts = path.relative_to(SRC).parts
    return parts[0] if len(parts) > 1 else ""


def _private(name: str) -> bool:
    return name.startswith("_") and not name.startswith("__")


def _defined(tree: ast.Module) -> set[str]:
    """The private names a module's classes define: methods, class and ``self.`` attributes."""
    names: set[str] = set()
    for cls in (n for n in ast.walk(tree) if isinstance(n, ast.ClassDef)):
        for node in ast.walk(cls):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                names.add(node.name)
            elif isinstance(node, ast.Attribute) and isinstance(node.ctx, ast.Store):
                if isinstance(node.value, ast.Name) and node.value.id in ("self", "cls"):
                    names.add(node.attr)
            elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
                names.add(node.target.id)
            elif isinstance(node, ast.Assign):
                names.update(t.id for t in node.targets if isinstance(t, ast.Name))
    return {n for n in names if _private(n)}


def _reaches(tree: ast.Module) -> list[tuple[int, str, str]]:
    """(line, source, private name) of each private member read off another object."""
    found = []
    for node in ast.walk(tree):
        name = None
        if isinstance(node, ast.Attribute) and _private(node.attr):
            if not (isinstance(node.value, ast.Name) and node.value.id in ("self", "cls")):
                name = node.attr
        elif (
            isinstance(node, ast.Call)
            and isinstance(node.func, ast.Name)
            and node.func.id in ("getattr", "hasattr", "setattr")
            and len(node.args) > 1
            and isinstance(node.args[1], ast.Constant)
            and isinstance(node.args[1].value, str)
            and _private(node.args[1].value)
        ):
            name = node.args[1].value
        if name is not None:
            found.append((int(getattr(node, "lineno", 0)), ast.unparse(node), name))
    return found


TREES = {path: ast.parse(path.read_text()) for path in SOURCES}
DEFINED: dict[str, set[str]] = defaultdict(set)
for _path, _tree in TREES.items():
    DEFINED[_package(_path)] |= _defined(_tree)


def _violations(path: Path, text: str | None = None) -> list[str]:
    tree = TREES[path] if text is None else ast.parse(text)
    own = _package(path)
    bad = []
    for line, source, name in _reaches(tree):
        if name in DEFINED[own]:
            continue
        owners = sorted(
            p or "cukekin" for p, names in DEFINED.items() if p != own and name in names
        )
        if owners:
            bad.append(f"{path.relative_to(SRC)}:{line}: {source} (private to {', '.join(owners)})")
    return bad


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(SRC)))
def test_no_package_reaches_into_another_packages_private_members(path: Path) -> None:
    assert _violations(path) == []


def test_the_rule_catches_a_reach() -> None:
    checker = SRC / "collision" / "_checker.py"
    text = checker.read_text()
    assert _violations(checker, text + "\ndef f(arm):\n    return arm._units\n")
    assert _violations(checker, text + "\ndef f(arm):\n    return getattr(arm, '_urdf', None)\n")
    assert _violations(checker, text + "\ndef f(c):\n    return c._arm._q\n")
    # Its own package's internals and a third party's names are not this rule's.
    assert not _violations(checker, text + "\ndef f(c):\n    return c._core, c._replace\n")
    assert _violations(checker) == []
