"""Field checks of the rail's records: private, read-only arrays of the right kind and shape."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._errors import InvalidArgumentError, ShapeError
from .._validate import as_float_array, describe, frozen


def floats(
    record: Any, name: str, shape: tuple[int | None, ...], *, finite: bool = True
) -> np.ndarray:
    """Field ``name`` of ``record``: a private read-only float64 array of ``shape`` (None: any)."""
    value = as_float_array(getattr(record, name), name, finite=finite)
    _shape(value, name, shape)
    out = frozen(np.array(value, dtype=np.float64, copy=True))
    object.__setattr__(record, name, out)
    return out


def integers(record: Any, name: str, shape: tuple[int | None, ...], dtype: type) -> np.ndarray:
    """Field ``name`` of ``record`` as a private read-only integer array of ``shape``."""
    raw = getattr(record, name)
    try:
        value = np.asarray(raw)
    except (ValueError, TypeError):  # ragged
        raise InvalidArgumentError(name, "integers", describe(raw)) from None
    if value.dtype.kind not in "iu" and not (value.size == 0 and value.dtype.kind in "fb"):
        raise InvalidArgumentError(name, "integers", describe(raw))
    _shape(value, name, shape)
    out: np.ndarray = frozen(np.array(value, dtype=dtype, copy=True))
    if not np.array_equal(out, value):
        raise InvalidArgumentError(name, f"integers within {np.dtype(dtype).name}", "others")
    object.__setattr__(record, name, out)
    return out


def _shape(value: np.ndarray, name: str, shape: tuple[int | None, ...]) -> None:
    if value.ndim != len(shape) or any(
        want is not None and got != want for got, want in zip(value.shape, shape, strict=True)
    ):
        wanted = "(" + ", ".join("*" if s is None else str(s) for s in shape) + ")"
        raise ShapeError(name, f"shape {wanted}", f"shape {value.shape}")
