"""Pickles made before the IK classes moved to the model layer still load.

Such a pickle names ``cukekin.ik._solution``, ``cukekin.ik._options`` and
``cukekin.ik._batched_numeric``. The objects' reductions did not change in the
move, so today's pickles with the old module names are the old pickles: text
pickles (protocol 0) spell each global as ``c<module>\\n<name>\\n``.
"""

from __future__ import annotations

import pickle
import subprocess
import sys
from typing import Any

import numpy as np
import pytest

import cukekin as ck

_OLD = {
    "cukekin.model._ik_solution": "cukekin.ik._solution",
    "cukekin.model._ik_options": "cukekin.ik._options",
    "cukekin.model._numeric_ik": "cukekin.ik._batched_numeric",
}


def _old_pickle(obj: object) -> bytes:
    """``obj``'s text pickle with the modules named as before the move."""
    data = pickle.dumps(obj, protocol=0)
    for new, old in _OLD.items():
        data = data.replace(f"c{new}\n".encode(), f"c{old}\n".encode())
    return data


def _objects() -> list[Any]:
    arm = ck.CucumberArm()
    targets = np.array([[0.7, 0.2, 0.67], [5.0, 0.0, 0.0]])
    solution = arm.ik(targets, pitch=0.0)
    generic = ck.Arm.from_urdf(arm.urdf)
    numeric = generic.ik_solver.solve(targets)
    return [solution, solution[0], ck.IKOptions(max_iterations=77), generic.ik_solver, numeric]


@pytest.mark.parametrize("index", range(5))
def test_a_pickle_naming_the_old_modules_loads(index: int) -> None:
    obj = _objects()[index]
    data = _old_pickle(obj)
    assert any(old.encode() in data for old in _OLD.values())  # the old names are in it
    assert not any(f"c{new}\n".encode() in data for new in _OLD)
    loaded = pickle.loads(data)
    assert type(loaded) is type(obj)
    assert pickle.dumps(loaded, protocol=0) == pickle.dumps(obj, protocol=0)


def test_the_old_names_are_the_model_classes() -> None:
    from cukekin.ik import _batched_numeric, _options, _solution

    assert _solution.IKSolution is ck.IKSolution and _solution.IKStatus is ck.IKStatus
    assert _options.IKOptions is ck.IKOptions and _batched_numeric.NumericIK is ck.NumericIK


def test_an_old_pickle_loads_in_a_fresh_process() -> None:
    # Nothing imported before pickle.loads: unpickling imports cukekin.ik._solution itself.
    data = _old_pickle(_objects()[0])
    script = "import pickle, sys; s = pickle.loads(sys.stdin.buffer.read()); print(s.q.shape)"
    result = subprocess.run(
        [sys.executable, "-c", script], input=data, capture_output=True, timeout=120
    )
    assert result.returncode == 0, result.stderr.decode()
    assert result.stdout.decode().split() == ["(2,", "4)"]
