"""The one flatten -> allocate -> call -> reshape wrapper (cukekin.model._rows)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

import cukekin as ck
from cukekin.model._rows import over_rows


def _double(scale: float, rows: np.ndarray, out: np.ndarray) -> None:
    assert rows.flags.c_contiguous and rows.dtype == np.float64 and rows.ndim == 2
    assert out.shape[0] == rows.shape[0]
    out[...] = scale * rows.sum(axis=1)[:, None, None]


@pytest.mark.parametrize("batch", [(), (1,), (3, 5), (0,), (2, 0, 3)])
def test_over_rows_puts_the_batch_axes_back(batch: tuple[int, ...]) -> None:
    q = np.arange(float(np.prod(batch, dtype=int) * 3)).reshape(*batch, 3)
    out = over_rows(_double, q, (2, 2), 2.0)
    assert out.shape == (*batch, 2, 2)
    np.testing.assert_array_equal(out, np.broadcast_to(2.0 * q.sum(-1)[..., None, None], out.shape))


def test_over_rows_takes_strided_batches_and_zero_joints() -> None:
    q = np.asfortranarray(np.arange(24.0).reshape(4, 6))[:, ::2]
    np.testing.assert_array_equal(over_rows(_double, q, (1, 1), 1.0)[:, 0, 0], q.sum(-1))
    assert over_rows(_double, np.zeros((3, 0)), (1, 1), 1.0).shape == (3, 1, 1)


def test_over_rows_refuses_a_huge_output_naming_q() -> None:
    q = np.broadcast_to(np.zeros(1), (2**20, 1))
    with pytest.raises(ck.InvalidArgumentError, match="q"):
        over_rows(_double, q, (2**12, 2**12), 1.0)


def test_a_batch_too_big_for_memory_gets_our_error_not_numpys() -> None:
    """Review of 18 Dec: numpy's MemoryError leaked from a batch under MAX_ELEMENTS."""
    code = (
        "import resource, sys, numpy as np, cukekin as ck\n"
        "arm = ck.CucumberArm()\n"
        "resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))\n"
        "try:\n"
        "    arm.fk(np.broadcast_to([0.1, 0.2, 0.3, 0.4], (2**25, 4)))\n"
        "except ck.InvalidArgumentError as e:\n"
        "    sys.exit(0 if 'memory' in str(e) and str(e).startswith('q: ') else 1)\n"
        "sys.exit(2)\n"
    )
    run = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
