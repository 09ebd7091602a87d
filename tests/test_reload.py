"""``importlib.reload`` of the compiled core's submodules (cukekin/_reload.py)."""

from __future__ import annotations

import importlib
import subprocess
import sys
import types

import numpy as np
import pytest

import cukekin as ck
from cukekin import _core
from cukekin._reload import CoreSubmoduleFinder

SUBMODULES = ("ik", "kin", "robot", "col", "motion", "plan")


@pytest.mark.parametrize("name", SUBMODULES)
def test_a_core_submodule_reloads_as_itself(name: str) -> None:
    # It raised AttributeError: module 'cukekin._core' has no attribute '__path__'.
    module = importlib.import_module(f"cukekin._core.{name}")
    names = sorted(vars(module))
    assert importlib.reload(module) is module
    assert sys.modules[f"cukekin._core.{name}"] is module
    assert getattr(_core, name) is module
    assert sorted(vars(module)) == sorted({*names, "__loader__"})
    assert importlib.util.find_spec(f"cukekin._core.{name}") is not None


def test_the_core_works_after_its_modules_are_reloaded() -> None:
    arm = ck.CucumberArm()
    q = np.array([0.2, 0.5, -0.4, -0.1])
    before = arm.fk(q)
    for name in SUBMODULES:
        importlib.reload(getattr(_core, name))
    assert importlib.reload(_core) is _core
    np.testing.assert_array_equal(ck.CucumberArm().fk(q), before)
    checker = ck.CollisionChecker(arm, ck.Scene())
    assert bool(checker.free(q))


def test_the_finder_answers_only_for_the_core_submodules() -> None:
    fake = types.ModuleType("cukekin._core.ik")  # not the module in sys.modules
    assert CoreSubmoduleFinder().find_spec("cukekin._core.ik", [], fake) is None
    assert CoreSubmoduleFinder().find_spec("cukekin._core.ik", [], None) is None  # first import
    assert CoreSubmoduleFinder().find_spec("cukekin.model", None, ck.model) is None
    with pytest.raises(ModuleNotFoundError, match=r"cukekin\._core\.nothere"):
        importlib.import_module("cukekin._core.nothere")


def test_reloading_the_package_keeps_one_finder() -> None:
    # In a fresh interpreter: reloading cukekin itself re-runs its __init__.
    code = (
        "import importlib, sys, cukekin, cukekin._core.col as col\n"
        "importlib.reload(cukekin); importlib.reload(col); importlib.reload(cukekin)\n"
        "finders = [f for f in sys.meta_path if type(f).__name__ == 'CoreSubmoduleFinder']\n"
        "assert len(finders) == 1, finders\n"
        "assert importlib.reload(col) is col is cukekin._core.col\n"
        "print('ok')\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=120, check=False
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"
