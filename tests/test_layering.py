"""The import rules of docs/architecture.md, read from the source with ast.

Each subpackage is a layer and may import only from its own layer and the ones
below it; ``app`` uses only public names; nothing in the library imports ``app``.
"""

from __future__ import annotations

import ast
import re
from inspect import ismodule
from pathlib import Path

import pytest

import cukekin
import cukekin.canbus

SRC = Path(cukekin.__file__).parent

# Lower numbers are lower layers. Top-level private modules (errors, typing,
# validation, the compiled core) are the foundation everything may use.
LAYERS = {
    "": 0,
    "model": 1,
    "ik": 2,
    "cucumber": 3,
    "collision": 4,
    "motion": 5,
    "calibration": 5,
    "canbus": 6,
    "view": 6,
    "rail": 6,
    "vision": 7,
    "app": 8,
}


def _package_of(module: str) -> str:
    """'cukekin.motion._cycloid' -> 'motion'; 'cukekin._errors' -> ''."""
    parts = module.split(".")
    if len(parts) < 2 or parts[1].startswith("_"):
        return ""
    return parts[1]


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _imports(path: Path, text: str | None = None) -> list[tuple[str, list[str]]]:
    """Absolute names of the modules a file imports, with the names taken from each."""
    module = _module_name(path)
    is_package = path.name == "__init__.py"
    base = module.split(".") if is_package else module.split(".")[:-1]
    found: list[tuple[str, list[str]]] = []
    source = path.read_text() if text is None else text
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom):
            names = [alias.name for alias in node.names]
            if node.level:
                anchor = base[: len(base) - node.level + 1]
                target = ".".join(anchor + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            found.append((target, names))
        elif isinstance(node, ast.Import):
            found.extend((alias.name, []) for alias in node.names)
    return [(t, n) for t, n in found if t == "cukekin" or t.startswith("cukekin.")]


SOURCES = sorted(SRC.rglob("*.py"))


def _violations(path: Path, text: str | None = None) -> list[str]:
    module = _module_name(path)
    if module in ("cukekin", "cukekin.__main__"):
        return []
    own = _package_of(module)
    bad: list[str] = []
    for target, names in _imports(path, text):
        if target == "cukekin":
            # `from .. import x`: only app may use the facade, and only its public names
            if own != "app" or not all(n in cukekin.__all__ or n == "canbus" for n in names):
                bad.append(f"{module} imports {names} from the cukekin facade")
            continue
        other = _package_of(target)
        if LAYERS[other] > LAYERS[own]:
            bad.append(f"{module} ({own or 'foundation'}) imports {target}, a higher layer")
    return bad


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(SRC)))
def test_imports_point_down(path: Path) -> None:
    assert _violations(path) == []


@pytest.mark.parametrize(
    "path", [p for p in SOURCES if _package_of(_module_name(p)) == "app"], ids=str
)
def test_app_uses_only_public_names(path: Path) -> None:
    for target, names in _imports(path):
        if target.startswith("cukekin.app"):
            continue
        assert target in ("cukekin", "cukekin.canbus"), f"{path.name} imports {target}"
        public = cukekin.__all__ if target == "cukekin" else cukekin.canbus.__all__
        assert all(name in public or name == "canbus" for name in names), (target, names)


def test_nothing_imports_app() -> None:
    for path in SOURCES:
        module = _module_name(path)
        if _package_of(module) == "app" or module == "cukekin.__main__":
            continue
        for target, _ in _imports(path):
            assert not target.startswith("cukekin.app"), f"{module} imports {target}"


def _core_imports(path: Path, text: str | None = None) -> list[str]:
    """What a file imports of the compiled core that is not one of its submodules."""
    from cukekin import _core

    allowed = {f"cukekin._core.{name}" for name, v in vars(_core).items() if ismodule(v)}
    found = []
    for target, names in _imports(path, text):
        if target == "cukekin._core":
            found += [f"{target}.{n}" for n in names if not hasattr(_core, n)]
        elif target.startswith("cukekin._core.") and target not in allowed:
            found.append(target)
        elif re.fullmatch(r"cukekin\._\w+_core", target) or (
            target == "cukekin" and any(re.fullmatch(r"_\w+_core", n) for n in names)
        ):
            found.append(target)  # the five modules before cukekin._core
    return found


@pytest.mark.parametrize("path", SOURCES, ids=lambda p: str(p.relative_to(SRC)))
def test_the_compiled_core_is_one_module_imported_by_its_submodules(path: Path) -> None:
    assert _core_imports(path) == []


def test_the_core_rule_catches_an_old_module_name() -> None:
    path = SRC / "model" / "_kinematics.py"
    assert _core_imports(path, path.read_text() + "\nfrom .._kin_core import DHKernel\n")
    assert _core_imports(path, path.read_text() + "\nfrom .._core.pin import Model\n")
    assert _core_imports(path, path.read_text() + "\nfrom .._core import pin\n")
    assert _core_imports(path) == []


def test_the_rule_catches_an_upward_import() -> None:
    path = SRC / "model" / "_dh.py"
    assert _violations(path, path.read_text() + "\nfrom ..motion import Trajectory\n")
    canbus = SRC / "canbus" / "_streamer.py"
    assert _violations(canbus, canbus.read_text() + "\nfrom ..app import cli\n")
    motion = SRC / "motion" / "_cycloid.py"
    assert _violations(motion, motion.read_text() + "\nfrom ..canbus import Codec\n")


def _import_graph(package: str, inject: dict[str, str] | None = None) -> dict[str, set[str]]:
    """Module -> the modules of the same subpackage it imports (anywhere in the file: an
    import inside a function or under ``if TYPE_CHECKING:`` still makes a circle)."""
    modules = {
        _module_name(p): p
        for p in SOURCES
        if _package_of(_module_name(p)) == package and _module_name(p) != "cukekin"
    }
    graph: dict[str, set[str]] = {m: set() for m in modules}
    for module, path in modules.items():
        text = path.read_text() + (inject or {}).get(module, "")
        for target, names in _imports(path, text):
            submodules = [f"{target}.{name}" for name in names if f"{target}.{name}" in modules]
            # ``from . import _sub`` imports the submodule; the package is only its parent
            for candidate in submodules or [target]:
                if candidate in modules and candidate != module:
                    graph[module].add(candidate)
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The import circles: strongly connected parts of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for succ in sorted(graph[node]):
            if succ not in index:
                visit(succ)
                low[node] = min(low[node], low[succ])
            elif succ in on_stack:
                low[node] = min(low[node], index[succ])
        if low[node] == index[node]:
            part: list[str] = []
            while True:
                top = stack.pop()
                on_stack.discard(top)
                part.append(top)
                if top == node:
                    break
            if len(part) > 1:
                found.append(sorted(part))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


# Imports inside a function that close a circle on purpose: a base class naming what is
# built on it, with no registry between them (a registry once dodged each). Arm.locked
# returns a LockedArm, a subclass of Arm; Arm.ik_solver the NumericIK that solves for an Arm.
# Sound because the import runs at call time, when both modules are loaded, while at import
# time the edges point one way (the subclass and the solver import _arm); every other import
# of the pair's modules, and any other circle, deferred or not, still fails.
SANCTIONED_DEFERRED = {
    ("cukekin.model._arm", "cukekin.model._locked"),
    ("cukekin.model._arm", "cukekin.model._numeric_ik"),
}


def _placed_imports(path: Path) -> tuple[set[str], set[str]]:
    """The same-package modules a file imports at module level, and inside functions."""
    tree = ast.parse(path.read_text())
    deferred_nodes = {
        id(node)
        for function in ast.walk(tree)
        if isinstance(function, (ast.FunctionDef, ast.AsyncFunctionDef))
        for node in ast.walk(function)
        if isinstance(node, (ast.Import, ast.ImportFrom))
    }
    module = _module_name(path)
    base = module.split(".")[:-1] if path.name != "__init__.py" else module.split(".")
    top: set[str] = set()
    deferred: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.level:
            anchor = base[: len(base) - node.level + 1]
            target = ".".join(anchor + ([node.module] if node.module else []))
            (deferred if id(node) in deferred_nodes else top).add(target)
    return top, deferred


def _without_sanctioned(graph: dict[str, set[str]]) -> dict[str, set[str]]:
    return {
        m: {t for t in targets if (m, t) not in SANCTIONED_DEFERRED} for m, targets in graph.items()
    }


# Every subpackage, imports inside functions and under TYPE_CHECKING included.
@pytest.mark.parametrize("package", [p for p in LAYERS if p])
def test_no_import_circles_inside_a_subpackage(package: str) -> None:
    assert _cycles(_without_sanctioned(_import_graph(package))) == []


@pytest.mark.parametrize("edge", sorted(SANCTIONED_DEFERRED), ids=str)
def test_a_sanctioned_edge_is_only_ever_a_deferred_import(edge: tuple[str, str]) -> None:
    importer, target = edge
    path = SRC / Path(*importer.split(".")[1:]).with_suffix(".py")
    top, deferred = _placed_imports(path)
    assert target in deferred and target not in top
    # and it does close a circle (else it needs no sanction: drop it from the list)
    assert importer in _import_graph(_package_of(target))[target]


def test_the_circle_rule_still_catches_a_deferred_circle() -> None:
    inject = {"cukekin.model._dh": "\ndef f():\n    from ._urdf import to_urdf\n"}
    assert _cycles(_without_sanctioned(_import_graph("model", inject)))


def test_the_circle_rule_catches_a_circle() -> None:
    # _dh.py is imported by _urdf.py: an import back from _dh closes a circle.
    graph = _import_graph("model", {"cukekin.model._dh": "\nfrom ._urdf import to_urdf\n"})
    assert ["cukekin.model._dh", "cukekin.model._urdf"] in _cycles(graph)
    assert _cycles(_without_sanctioned(_import_graph("model"))) == []


def test_every_file_the_source_cites_exists() -> None:
    # A docstring once cited tests/reference_cucumber_kinematics.py, which did not exist.
    root = SRC.parent.parent
    if not (root / "tests").is_dir():  # an installed wheel: the checkout is not here
        pytest.skip("not a checkout")
    cited = {
        match
        for path in SOURCES
        for match in re.findall(r"\b(?:tests|docs)/[\w/]+\.(?:py|md)\b", path.read_text())
    }
    assert cited and sorted(c for c in cited if not (root / c).is_file()) == []


def test_no_test_module_imports_another() -> None:
    # test_chain.py once imported its Pinocchio oracle from test_any_urdf.py: shared test
    # code lives in helper modules (tests/robots.py, tests/reference_kinematics.py, ...).
    tests = Path(__file__).parent
    offenders = []
    for path in sorted(tests.glob("test_*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            elif isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            offenders += [
                f"{path.name}: {name}" for name in names if name.split(".")[-1].startswith("test_")
            ]
    assert offenders == []
