"""The SIMD path (cukekin/_simd.py, src/core/common/simd.hpp): chosen once, forced by CUKEKIN_SIMD.

Every kernel is built for AVX-512F, AVX2 and baseline x86-64, and each path must give
the same bits. ``make test`` runs the kernel test files once more under
``CUKEKIN_SIMD=avx2`` and ``CUKEKIN_SIMD=scalar`` (``make simd-paths``); the checks
here run every path in subprocesses and compare their outputs bit for bit.
"""

from __future__ import annotations

import os
import subprocess
import sys
import textwrap
import types
from pathlib import Path

import numpy as np
import pytest

import cukekin as ck
from cukekin import _core

ORDER = ["scalar", "avx2", "avx512"]
CPU = _core.simd_cpu()
PATHS = ORDER[: ORDER.index(CPU) + 1]

# Outputs of every dispatched kernel on inputs that reach their vector loops, block
# tails and scalar fallbacks (huge angles, unreachable targets), saved for comparison.
KERNELS = textwrap.dedent(
    """
    import sys
    import numpy as np
    import cukekin as ck

    rng = np.random.default_rng(7)
    arm = ck.CucumberArm()
    q = rng.uniform(-3.0, 3.0, (1001, 4))
    q[::97] *= 1e7  # beyond the vectorised sine's range
    lower, upper = np.array(arm.lower), np.array(arm.upper)
    inside = rng.uniform(lower, upper, (803, 4))
    targets = np.concatenate([arm.tool_position(inside), rng.uniform(-2.0, 2.0, (200, 3))])
    dh = ck.Arm(arm.dh)
    urdf = ck.Arm.from_urdf(ck.to_urdf(arm.dh), tool_frame="tool")
    move = ck.cycloidal(np.zeros(4), q[:3], 2.0, np.linspace(0.0, 2.0, 257))
    sol = arm.ik(targets)
    out = {
        "fk": arm.fk(q), "jacobian": arm.jacobian(q), "position": arm.tool_position(q),
        "dh_fk": dh.fk(q), "dh_jacobian": dh.jacobian(q),
        "chain_fk": urdf.fk(q), "chain_jacobian": urdf.jacobian(q),
        "targets": targets, "ik_q": sol.q, "ik_status": sol.status, "ik_one": arm.ik(targets[5]).q,
        "cycloid_q": move.q, "cycloid_dq": move.dq, "cycloid_ddq": move.ddq,
    }
    # The kernels' finiteness reports (the first non-finite row), on every path alike.
    bad = q.copy()
    bad[[700, 333, 64], [1, 3, 0]] = [np.inf, np.nan, -np.inf]
    frame = urdf.tool_frame_id
    dh_kernel = ck.model._kinematics.dh_kernel(dh.dh)
    out["first_bad"] = np.array([
        arm._kin.fk(bad, np.empty((1001, 4, 4))), arm._kin.jacobian(bad, np.empty((1001, 6, 4))),
        arm._kin.position(bad, np.empty((1001, 3))), dh_kernel.fk(bad, np.empty((1001, 4, 4))),
        dh_kernel.jacobian(bad, np.empty((1001, 6, 4))),
        urdf._core.fk(frame, bad, np.empty((1001, 4, 4))),
        urdf._core.jacobian(frame, bad, np.empty((1001, 6, 4))),
        arm._kin.fk(q, np.empty((1001, 4, 4))),
    ])
    paths = {ck.simd_path(), ck._core.simd_path()}
    assert paths == {ck.simd_path()}, paths
    checker = ck.CollisionChecker(arm, ck.plant_row(plants=4, fruit_per_plant=2, seed=3).scene)
    rows = np.ascontiguousarray(np.concatenate([inside, q[:200]]))
    for margin in (0.0, 0.02):  # the fused kernel's verdicts: free, open, proven colliding
        verdicts = np.empty(len(rows), np.uint8)
        checker._core.fused_verdicts(rows, margin, True, verdicts)
        out[f"verdicts_{margin}"] = verdicts
    np.savez(sys.argv[1], path=ck.simd_path(), **out)
    """
)


def _python(code: str, *args: str, simd: str | None) -> subprocess.CompletedProcess[str]:
    env = dict(os.environ)
    env.pop("CUKEKIN_SIMD", None)
    if simd is not None:
        env["CUKEKIN_SIMD"] = simd
    return subprocess.run(
        [sys.executable, "-c", code, *args], env=env, capture_output=True, text=True, check=False
    )


def test_the_core_runs_one_path_and_it_is_the_one_asked_for() -> None:
    path = ck.simd_path()
    assert path in ORDER
    assert _core.simd_path() == path
    # One extension module, one path: no submodule chooses its own.
    submodules = [v for v in vars(_core).values() if isinstance(v, types.ModuleType)]
    assert len(submodules) == 6 and not any(hasattr(sub, "simd_path") for sub in submodules)
    asked = os.environ.get("CUKEKIN_SIMD", "auto")
    # Under `make simd-paths` this proves the kernel tests really ran the forced path.
    assert path == (CPU if asked == "auto" else ORDER[min(ORDER.index(asked), ORDER.index(CPU))])


@pytest.fixture(scope="module")
def outputs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, dict[str, np.ndarray]]:
    folder = tmp_path_factory.mktemp("simd")
    got = {}
    for path in PATHS:
        file = folder / f"{path}.npz"
        run = _python(KERNELS, str(file), simd=path)
        assert run.returncode == 0, run.stderr
        with np.load(file) as saved:
            got[path] = {k: saved[k] for k in saved.files}
    return got


def test_each_path_is_the_one_forced(outputs: dict[str, dict[str, np.ndarray]]) -> None:
    assert {p: str(o["path"]) for p, o in outputs.items()} == {p: p for p in PATHS}


@pytest.mark.parametrize("path", PATHS[:-1])
def test_every_kernel_gives_the_same_bits_on_every_path(
    outputs: dict[str, dict[str, np.ndarray]], path: str
) -> None:
    widest = outputs[PATHS[-1]]
    for name, value in outputs[path].items():
        if name == "path":
            continue
        assert value.dtype == widest[name].dtype, name
        assert value.tobytes() == widest[name].tobytes(), f"{name} differs on {path}"


def test_the_forced_path_is_finite_and_right(outputs: dict[str, dict[str, np.ndarray]]) -> None:
    arm = ck.CucumberArm()
    for got in outputs.values():
        ok = got["ik_status"] == 0
        assert ok.sum() > 100 and np.isnan(got["ik_q"][~ok]).all()
        assert np.abs(arm.tool_position(got["ik_q"][ok]) - got["targets"][ok]).max() < 1e-9
        assert np.isfinite(got["fk"]).all() and np.isfinite(got["chain_jacobian"]).all()
        assert np.abs(got["chain_fk"] - got["fk"]).max() < 1e-6
        assert got["first_bad"].tolist() == [64] * 7 + [-1]


def test_an_unknown_value_is_refused_at_import_naming_the_variable() -> None:
    run = _python("import cukekin", simd="avx9000")
    assert run.returncode != 0
    assert "InvalidArgumentError" in run.stderr
    assert "CUKEKIN_SIMD" in run.stderr and "auto, avx512, avx2, scalar" in run.stderr


def test_the_variable_is_read_once_at_import() -> None:
    code = (
        "import os, cukekin as ck; before = ck.simd_path(); os.environ['CUKEKIN_SIMD'] = "
        "'scalar'; from cukekin import _core; print(before, ck.simd_path(), "
        "_core.simd_path())"
    )
    run = _python(code, simd=None)
    assert run.returncode == 0, run.stderr
    assert run.stdout.split() == [CPU, CPU, CPU]


def test_case_and_blanks_are_forgiven() -> None:
    run = _python("import cukekin as ck; print(ck.simd_path())", simd=" Scalar ")
    assert run.returncode == 0, run.stderr
    assert run.stdout.strip() == "scalar"


def test_blanks_around_the_value_are_read_alike_by_python_and_the_core() -> None:
    code = (
        "import cukekin as ck; from cukekin import _core, _simd; "
        "print(_simd.REQUESTED, ck.simd_path(), _core.simd_path())"
    )
    for value in ("\nscalar", "\n avx2\r\n", "\tScalar\f"):
        run = _python(code, simd=value)
        assert run.returncode == 0, run.stderr
        asked = value.strip().lower()
        assert run.stdout.split() == [asked, asked, asked], repr(value)


def test_without_pinocchio_the_import_names_the_pin_to_install() -> None:
    run = _python("import sys; sys.modules['pinocchio'] = None; import cukekin", simd=None)
    assert run.returncode != 0
    assert "MissingDependency" in run.stderr and "pip install pin==4.1.0" in run.stderr


def test_the_makefiles_simd_tests_name_tests_that_exist() -> None:
    # `make simd-paths` (and `make asan`) run these node ids under each forced path: a
    # renamed test would leave them running nothing ("not found") and fail `make test`.
    root = Path(__file__).parents[1]
    text = (root / "Makefile").read_text().replace("\\\n", " ")
    line = next(row for row in text.splitlines() if row.startswith("SIMD_TESTS :="))
    ids = line.split(":=", 1)[1].split()
    assert ids
    for node in ids:
        path, _, name = node.partition("::")
        assert (root / path).is_file(), node
        if name:
            assert f"\ndef {name}(" in (root / path).read_text(), node


def test_the_fused_kernel_proves_rows_both_ways_on_every_path(
    outputs: dict[str, dict[str, np.ndarray]],
) -> None:
    for got in outputs.values():  # FUSED_FREE and FUSED_HIT among them, nothing else
        assert {0, 2} <= set(got["verdicts_0.0"].tolist()) <= {0, 1, 2}
