"""The checked-in type stubs of the compiled core are what nanobind's stubgen makes now.

One tree, ``src/cukekin/_core/``: ``__init__.pyi`` and one stub per submodule.
Regenerate it with ``make stubs`` after changing a binding.
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import cukekin
from cukekin import _core

STUBS = Path(cukekin.__file__).parent / "_core"
SUBMODULES = sorted(name for name, value in vars(_core).items() if isinstance(value, ModuleType))


def test_the_core_has_one_submodule_per_family() -> None:
    assert SUBMODULES == ["col", "ik", "kin", "motion", "plan", "robot"]
    for name in SUBMODULES:  # importable by name, as a package's modules are
        assert sys.modules[f"cukekin._core.{name}"] is getattr(_core, name)


def test_each_submodule_has_a_module_spec() -> None:
    # importlib.util.find_spec raises ValueError for a module in sys.modules whose __spec__
    # is None: the submodules (made by the extension, not by an import) carry their own.
    for name in SUBMODULES:
        spec = importlib.util.find_spec(f"cukekin._core.{name}")
        assert spec is not None
        assert (spec.name, spec.parent) == (f"cukekin._core.{name}", "cukekin._core")


def test_the_stub_tree_matches_the_module(tmp_path: Path) -> None:
    command = [sys.executable, "-m", "nanobind.stubgen", "-q", "-r", "-m", "cukekin._core"]
    subprocess.run([*command, "-O", str(tmp_path)], check=True)
    fresh = {p.relative_to(tmp_path / "_core"): p.read_text() for p in tmp_path.rglob("*.pyi")}
    kept = {p.relative_to(STUBS): p.read_text() for p in STUBS.rglob("*.pyi")}
    assert sorted(map(str, fresh)) == sorted(["__init__.pyi", *(f"{m}.pyi" for m in SUBMODULES)])
    assert sorted(kept) == sorted(fresh), "the stub files differ: run `make stubs`"
    for name, text in fresh.items():
        assert kept[name] == text, f"_core/{name} is stale: run `make stubs`"
