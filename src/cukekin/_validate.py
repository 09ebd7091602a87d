"""Argument coercion shared by every public entry point.

Each helper turns what a caller passed into a float64 array, a float or an
int, or raises an :class:`InvalidArgumentError` subclass naming the argument;
no numpy error, ``OverflowError`` or ``TypeError`` gets through (an object
whose own ``__array__`` or ``__float__`` raises propagates it: that is the
caller's). Accepted everywhere: Python and numpy real scalars of any width and
byte order, 0-d arrays of them (as scalars), arrays and nested sequences of
them (object arrays too, when every element is a real number), all within
float64's range (``2**1100`` is refused, never turned into an infinity).
Refused: ``bool``, complex, strings, bytes, ``None``, ragged sequences.

Arrays come back native-endian float64; :func:`as_float_array` may return a
view of the caller's buffer, so functions that keep an argument use
:func:`frozen_copy` or :func:`as_vector`, which own their data.
"""

from __future__ import annotations

import contextlib
import functools
import math
import numbers
import os
import stat
import tempfile
from typing import Any, TypeVar, cast

import numpy as np

from ._errors import InvalidArgumentError, NonFiniteError, ShapeError, quantity
from ._typing import ArrayLike, FloatArray

__all__ = [
    "CGROUP_LIMITS",
    "MAX_ELEMENTS",
    "MAX_LENGTH",
    "MIN_LENGTH",
    "TRANSFORM_EPS_FACTOR",
    "as_flag",
    "as_float",
    "as_float_array",
    "as_float_array_or_bool",
    "as_int",
    "as_length",
    "as_transform",
    "as_vector",
    "check_finite",
    "check_rotations",
    "describe",
    "frozen",
    "frozen_copy",
    "sealed",
    "read_bytes_capped",
    "read_text_capped",
    "refuse_beyond_memory",
    "result_array",
    "size_of",
    "rotation_tolerance",
    "write_text_atomic",
]

MIN_LENGTH = 1e-6
"""[m] Smallest link length accepted: one micrometre."""
MAX_LENGTH = 1e6
"""[m] Largest link length accepted: squares and sums of any chain's lengths
stay far inside float64, so geometry never overflows."""

MAX_ELEMENTS = 2**32
"""Most numbers one array argument may hold (32 GiB of float64): a larger one (a
broadcast view of 2**40 rows) is refused before anything reads it."""

TRANSFORM_EPS_FACTOR = 1024
"""Epsilons of ``max|R R^T - I|`` a rotation may be off (:func:`rotation_tolerance`)."""

_FLOAT64 = np.dtype(np.float64)
_ArrayT = TypeVar("_ArrayT", bound=np.ndarray)


def frozen(array: _ArrayT) -> _ArrayT:
    """Lock an array this module allocated and return a read-only view of it.

    The array itself is made read-only, so the view cannot be switched back to
    writable (numpy allows that only while the owner is writable); but the owner,
    reached through ``view.base``, owns its data and takes
    ``setflags(write=True)`` again. For an array that must stay what it is (a
    result's certificate), use :func:`sealed`. Never pass a caller's array here:
    it would be locked too; use :func:`frozen_copy`. These three are the house's
    only read-only helpers.
    """
    array.setflags(write=False)
    view = array.view()
    return view


def as_flag(value: Any, name: str) -> bool:
    """A flag argument: ``True`` or ``False`` (numpy's bool too), else refused.

    ``1``, ``"yes"``, ``None`` or an array are mistakes, not flags (an array's
    truth value would raise numpy's ``ValueError``, a string's be always true).

    Args:
        value: What the caller passed.
        name: The argument's name, for the error.

    Raises:
        InvalidArgumentError: ``value`` is not a bool.
    """
    if type(value) is bool:
        return value
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    raise InvalidArgumentError(name, "True or False", describe(value))


def sealed(array: np.ndarray) -> np.ndarray:
    """A read-only copy of ``array`` whose data an immutable ``bytes`` object owns.

    Nothing along its ``.base`` chain can be made writable again (numpy refuses
    ``setflags(write=True)`` on an array over a read-only buffer), unlike
    :func:`frozen`'s owner. Costs one copy of the data.

    Args:
        array: Any array of a plain dtype (numbers, bools, strings), any layout.

    Returns:
        A C-contiguous read-only array of ``array``'s shape, dtype and values.
    """
    data = array.tobytes()  # C order, a copy
    return np.frombuffer(data, dtype=array.dtype).reshape(array.shape)


def frozen_copy(value: ArrayLike, dtype: type[np.generic] | None = None) -> np.ndarray:
    """A locked private copy of ``value``: never a view of the caller's buffer."""
    return frozen(np.array(value, dtype=dtype, copy=True))


def read_bytes_capped(
    path: object, argument: str, expected: str, *, cap: int, cap_name: str
) -> bytes:
    """The bytes of the file at ``path``, refused beyond ``cap`` bytes: the one capped reader.

    Reads at most ``cap + 1`` bytes, so ``/dev/zero``, a huge or a sparse file
    costs no more than the cap. The file is opened without blocking, and a FIFO,
    a socket or a folder is refused at once (a FIFO with no writer would block
    ``open`` and ``read`` forever, where Ctrl-C cannot stop it).

    Args:
        path: a ``str`` or ``os.PathLike`` naming the file.
        argument: the caller's argument name, for the error.
        expected: what the caller wanted, in a few words ("a readable scene file").
        cap: the most bytes accepted.
        cap_name: the public constant that holds ``cap`` ("MAX_SCENE_BYTES").

    Returns:
        The file's bytes.

    Raises:
        InvalidArgumentError: ``path`` is no path or has a NUL byte, the file
            cannot be read, is a FIFO, socket or folder, or is longer than ``cap``; the
            message names ``argument``, the file and (when too long) ``cap_name``.
    """
    if not isinstance(path, (str, os.PathLike)):
        raise InvalidArgumentError(argument, f"{expected} (a str or os.PathLike)", describe(path))
    name = os.fspath(path)
    shown = repr(name)
    if ("\x00" if isinstance(name, str) else b"\x00") in name:
        raise InvalidArgumentError(argument, f"{expected} (a path without NUL bytes)", shown)
    try:
        # Opened without blocking: a FIFO with no writer would wait forever in open().
        fd = os.open(name, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC)
    except (OSError, ValueError) as exc:
        raise InvalidArgumentError(argument, expected, f"{shown} ({exc})") from None
    try:
        mode = os.fstat(fd).st_mode
        if stat.S_ISFIFO(mode) or stat.S_ISSOCK(mode) or stat.S_ISDIR(mode):
            raise InvalidArgumentError(
                argument, f"{expected} (a file, not a pipe, socket or folder)", f"{shown}"
            )
        os.set_blocking(fd, True)
        with os.fdopen(fd, "rb") as handle:
            fd = -1  # the handle closes it
            data = handle.read(cap + 1)
    except OSError as exc:
        raise InvalidArgumentError(argument, expected, f"{shown} ({exc})") from None
    finally:
        if fd >= 0:
            os.close(fd)
    if len(data) > cap:
        raise InvalidArgumentError(
            argument, f"{expected} of at most {cap_name} = {cap} bytes", f"a larger file {shown}"
        )
    return data


def read_text_capped(path: object, argument: str, expected: str, *, cap: int, cap_name: str) -> str:
    """The UTF-8 text of the file at ``path``, refused beyond ``cap`` bytes.

    :func:`read_bytes_capped`, then decoded (a UTF-8 byte-order mark is kept:
    ``utf-8-sig`` callers strip it).

    Args:
        path: a ``str`` or ``os.PathLike`` naming the file.
        argument: the caller's argument name, for the error.
        expected: what the caller wanted, in a few words ("a readable scene file").
        cap: the most bytes accepted.
        cap_name: the public constant that holds ``cap`` ("MAX_SCENE_BYTES").

    Returns:
        The decoded text.

    Raises:
        InvalidArgumentError: as :func:`read_bytes_capped`, or the file is not UTF-8.
    """
    data = read_bytes_capped(path, argument, expected, cap=cap, cap_name=cap_name)
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        shown = repr(os.fspath(path)) if isinstance(path, (str, os.PathLike)) else describe(path)
        raise InvalidArgumentError(argument, f"{expected} in UTF-8", f"{shown} ({exc})") from None


def _new_file_mode() -> int:
    """``0o666`` less the process's umask (read from /proc: ``os.umask`` would set it)."""
    try:
        with open("/proc/self/status", encoding="ascii", errors="replace") as status:
            for line in status:
                if line.startswith("Umask:"):
                    return 0o666 & ~int(line.split()[1], 8)
    except (OSError, ValueError, IndexError):
        pass
    return 0o644


def write_text_atomic(path: object, text: str, argument: str, expected: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` whole or not at all, never into a FIFO or device.

    The text goes to a temporary file in the same folder, which then replaces
    ``path`` (``os.replace``: a reader sees the old file or the new one, never half
    of one; a symlink at ``path`` is replaced, its target left alone). An existing
    FIFO, socket, device or folder at ``path`` is refused (writing into a FIFO with
    no reader would block for ever).

    Args:
        path: a ``str`` or ``os.PathLike`` naming the file.
        text: What to write.
        argument: the caller's argument name, for the error.
        expected: what the caller wanted, in a few words ("a writable file").

    Raises:
        InvalidArgumentError: ``path`` is no path, is something other than a
            regular file, or cannot be written (the message names ``argument``).
    """
    if not isinstance(path, (str, os.PathLike)):
        raise InvalidArgumentError(argument, f"{expected} (a str or os.PathLike)", describe(path))
    name = os.fspath(path)
    if not isinstance(name, str):  # an os.PathLike of bytes: mkstemp's str prefix cannot join it
        raise InvalidArgumentError(argument, f"{expected} (a str path)", describe(name))
    shown = repr(name)
    try:
        mode = os.stat(name).st_mode
    except FileNotFoundError:
        mode = None
    except (OSError, ValueError) as exc:
        raise InvalidArgumentError(argument, expected, f"{shown} ({exc})") from None
    if mode is not None and not stat.S_ISREG(mode):
        raise InvalidArgumentError(
            argument, f"{expected} (a regular file, not a pipe, socket, device or folder)", shown
        )
    folder = os.path.dirname(os.path.abspath(name))
    temporary = None
    try:
        fd, temporary = tempfile.mkstemp(prefix=".cukekin-", suffix=".tmp", dir=folder)
        # mkstemp makes the file 0600: give it the mode a plain write would (the old file's).
        os.fchmod(fd, stat.S_IMODE(mode) if mode is not None else _new_file_mode())
        with os.fdopen(fd, "w", encoding="utf-8") as handle:
            handle.write(text)
        os.replace(temporary, name)
        temporary = None
    except (OSError, ValueError) as exc:
        raise InvalidArgumentError(argument, expected, f"{shown} ({exc})") from None
    finally:
        if temporary is not None:
            with contextlib.suppress(OSError):
                os.unlink(temporary)


def describe(value: object) -> str:
    """Say in a few words what ``value`` is, for error messages (never raises)."""
    if isinstance(value, np.ndarray):
        return f"array of dtype {value.dtype} and shape {value.shape}"
    if isinstance(value, int) and not isinstance(value, bool) and value.bit_length() > 64:
        digits = int(value.bit_length() * math.log10(2)) + 1
        return f"int of about {digits} digits"
    try:
        text = repr(value)
    except Exception:  # a broken __repr__ is no reason to lose the real error
        text = "<unprintable>"
    if len(text) > 60:
        text = text[:57] + "..."
    return f"{type(value).__name__} {text}"


def _is_real_scalar(value: object) -> bool:
    if isinstance(value, (bool, np.bool_)):
        return False
    return isinstance(value, (numbers.Real, np.integer, np.floating))


_IN_RANGE = "within float64's range (|x| <= 1.8e308)"


def _to_float(value: object, name: str, expected: str) -> float:
    """``float(value)`` for a real scalar, refusing values beyond float64's range."""
    try:
        number = float(value)  # type: ignore[arg-type]  # callers checked it is real
    except OverflowError:
        number = math.nan
    beyond = math.isinf(number) and isinstance(value, np.floating) and np.isfinite(value)
    if beyond or (math.isnan(number) and not isinstance(value, (float, np.floating))):
        raise InvalidArgumentError(name, f"{expected} {_IN_RANGE}", describe(value))
    return number


def _from_objects(array: np.ndarray, name: str, want: str) -> FloatArray:
    """Convert an object array whose elements are all real scalars."""
    flat = array.reshape(-1)
    values = np.empty(flat.shape, dtype=np.float64)
    for k, item in enumerate(flat):
        if not _is_real_scalar(item):
            raise InvalidArgumentError(name, want, f"{describe(item)} in an array of objects")
        values[k] = _to_float(item, name, want)
    return values.reshape(array.shape)


def as_float_array(
    value: object,
    name: str,
    *,
    last: int | None = None,
    finite: bool = True,
    expected: str | None = None,
) -> FloatArray:
    """Coerce ``value`` to a native-endian float64 array.

    Args:
        value: Anything array-like of real numbers.
        name: Argument name, used in error messages.
        last: Required length of the last axis, or None for any shape.
        finite: Whether NaN and infinities are refused.
        expected: Words for the expected value, for the message.

    Returns:
        A float64 array; a view of ``value`` when no conversion was needed
        (copy it, or use :func:`frozen_copy`, before keeping it).

    Raises:
        InvalidArgumentError: ``value`` is not real numbers (str, complex,
            bool, None, ragged lists), or holds a value beyond float64's range.
        ShapeError: the last axis is not ``last`` long.
        NonFiniteError: ``finite`` and ``value`` holds NaN or an infinity.
    """
    shape_words = f"shape (..., {last})" if last is not None else "an array"
    want = expected or f"real numbers of {shape_words}"
    if isinstance(value, (str, bytes)) or value is None:
        raise InvalidArgumentError(name, want, describe(value))
    try:
        array = np.asarray(value)
    except OverflowError:  # a Python int beyond float64 next to floats
        raise InvalidArgumentError(name, f"{want}, each {_IN_RANGE}", describe(value)) from None
    except (ValueError, TypeError) as exc:  # ragged or unconvertible
        raise InvalidArgumentError(name, want, f"{describe(value)} ({exc})") from exc
    kind = array.dtype.kind
    if kind == "O":
        array = _from_objects(array, name, want)
    elif kind not in "iuf":
        raise InvalidArgumentError(name, want, describe(array))
    if last is not None and (array.ndim == 0 or array.shape[-1] != last):
        raise ShapeError(name, want, f"shape {array.shape}")
    if array.size > MAX_ELEMENTS:  # before any pass over it: a huge broadcast fails at once
        raise ShapeError(
            name, f"at most {MAX_ELEMENTS} numbers", f"shape {array.shape} ({array.size} numbers)"
        )
    if array.dtype != _FLOAT64:
        # The conversion is a float64 copy: a broadcast view of float32 or ints can ask
        # for more than this machine holds (numpy's MemoryError, or the OOM killer).
        refuse_beyond_memory(name, 8 * array.size, array.shape)
        try:
            with np.errstate(over="ignore"):  # long doubles beyond float64: refused below
                converted = array.astype(np.float64)
        except MemoryError:
            raise out_of_memory(name, array.shape) from None
        if kind == "f" and array.dtype.itemsize > 8:
            beyond = np.isinf(converted) & np.isfinite(array)
            if beyond.any():
                where = tuple(int(i) for i in np.argwhere(beyond)[0])
                got = f"{array[where]!r} at index {where}"
                raise InvalidArgumentError(name, f"{want}, each {_IN_RANGE}", got)
        array = converted
    if not array.flags.aligned:  # np.memmap(offset=4), a buffer at an odd offset: the kernels
        array = array.copy()  # read aligned doubles (and give the aligned answer)
    if finite:
        check_finite(array, name)
    return array


def check_finite(array: FloatArray, name: str) -> None:
    """Raise :class:`NonFiniteError` if ``array`` holds NaN or an infinity."""
    if not np.isfinite(array).all():
        bad = np.argwhere(~np.isfinite(array))[0]
        where = tuple(int(i) for i in bad)
        raise NonFiniteError(name, "finite numbers", f"{float(array[where])!r} at index {where}")


def as_vector(
    value: object,
    name: str,
    n: int,
    *,
    expected: str | None = None,
    broadcast: bool = False,
    finite: bool = True,
) -> FloatArray:
    """Coerce ``value`` to exactly ``n`` float64 values, as a locked private copy.

    The one fixed-length-vector check (joint vectors, points, limits).

    Args:
        value: ``n`` real numbers (or one, with ``broadcast``).
        name: Argument name, used in error messages.
        n: The required length.
        expected: Words for the expected value, e.g. ``"4 joint angles [rad]"``.
        broadcast: Whether a scalar stands for ``n`` equal values.
        finite: Whether NaN and infinities are refused.

    Returns:
        A read-only float64 array of shape ``(n,)`` that owns its data.

    Raises:
        InvalidArgumentError: not real numbers.
        ShapeError: not ``n`` values.
        NonFiniteError: ``finite`` and a value is NaN or infinite.
    """
    want = expected or (f"a scalar or {n} values" if broadcast else f"{n} values")
    array = as_float_array(value, name, finite=finite, expected=want)
    if broadcast and array.ndim == 0:
        array = np.full(n, float(array))
    if array.shape != (n,):
        raise ShapeError(name, want, f"shape {array.shape}")
    return frozen_copy(array)


def rotation_tolerance(dtype: np.dtype[np.generic] | type[np.generic]) -> float:
    """Largest ``max|R R^T - I|`` accepted for a rotation given in ``dtype``.

    :data:`TRANSFORM_EPS_FACTOR` epsilons of float32 for rotations given in
    float32 or narrower (about 1.2e-4; float16 cannot store a rotation that
    well, so it is refused rather than accepted with a tolerance of order 1),
    of float64 for everything else (about 2.3e-13: float64, integers, long
    double, which is checked after its conversion to float64). The check is
    scale-free: a rotation's entries are of order 1.
    """
    kind = np.dtype(dtype)
    precision = np.float32 if kind.kind == "f" and kind.itemsize < 8 else np.float64
    return TRANSFORM_EPS_FACTOR * float(np.finfo(precision).eps)


def as_transform(value: object, name: str) -> FloatArray:
    """Coerce ``value`` to a 4x4 homogeneous rigid transform, as a locked private copy.

    The one transform check: finite, last row exactly ``[0, 0, 0, 1]``, a
    proper rotation (``det > 0``) orthonormal to :func:`rotation_tolerance`
    of the dtype it was given in.

    Args:
        value: A 4x4 array-like.
        name: Argument name, used in error messages.

    Returns:
        A read-only float64 array of shape ``(4, 4)`` that owns its data.

    Raises:
        ShapeError: not 4x4.
        NonFiniteError: NaN or infinite entries.
        InvalidArgumentError: not real numbers, a bad last row, or the
            rotation block is not a proper rotation.
    """
    source = np.asarray(value).dtype if isinstance(value, np.ndarray) else _FLOAT64
    matrix = as_float_array(value, name, expected="a finite 4x4 homogeneous transform")
    if matrix.shape != (4, 4):
        raise ShapeError(name, "shape (4, 4)", f"shape {matrix.shape}")
    if not np.array_equal(matrix[3], [0.0, 0.0, 0.0, 1.0]):
        raise InvalidArgumentError(name, "last row [0, 0, 0, 1]", repr(matrix[3].tolist()))
    check_rotations(matrix, name, source)
    return frozen_copy(matrix)


def check_rotations(
    poses: FloatArray, name: str, source: np.dtype[np.generic] | type[np.generic] = _FLOAT64
) -> None:
    """The one rotation check, of one 4x4 transform or a batch ``(..., 4, 4)``.

    Rows holding NaN or an infinity are skipped (a batch gives them a status);
    every other row needs the last row exactly ``[0, 0, 0, 1]`` and a proper
    rotation block: ``|R R^T - I| <= rotation_tolerance(source)``, ``det R > 0``.

    Args:
        poses: Float64 transforms, shape ``(..., 4, 4)``.
        name: Argument name, used in error messages.
        source: The dtype the caller gave them in (its tolerance).

    Raises:
        InvalidArgumentError: a bad last row or rotation block, at its index.
    """
    finite = np.isfinite(poses).all(axis=(-2, -1))
    good = poses[finite]
    tolerance = rotation_tolerance(source)
    rotation = good[:, :3, :3]
    gram = np.abs(rotation @ np.swapaxes(rotation, -1, -2) - np.eye(3)).max(axis=(-2, -1))
    det = np.linalg.det(rotation)
    bottom = (good[:, 3] != [0.0, 0.0, 0.0, 1.0]).any(axis=-1)
    bad = bottom | ~(gram <= tolerance) | ~(det > 0.0)
    if not bad.any():
        return
    k = int(np.argmax(bad))
    where = "" if poses.ndim == 2 else f" at index {tuple(int(i) for i in np.argwhere(finite)[k])}"
    if bottom[k]:
        raise InvalidArgumentError(name, "last row [0, 0, 0, 1]", f"{good[k, 3].tolist()}{where}")
    raise InvalidArgumentError(
        name,
        f"a proper rotation in its top-left 3x3 block (|R R^T - I| <= {tolerance:.1e}, "
        "det R > 0; orthonormalize it, e.g. by SVD)",
        f"|R R^T - I| = {gram[k]:.1e}, det R = {det[k]:.3g}{where}",
    )


def as_float(
    value: object,
    name: str,
    *,
    positive: bool = False,
    nonnegative: bool = False,
    minimum: float | None = None,
    maximum: float | None = None,
    unit: str = "",
) -> float:
    """Coerce a real scalar to a finite float.

    Args:
        value: A real number (Python or numpy scalar, or a 0-d array of one).
        name: Argument name, used in error messages.
        positive: Whether the value must be > 0.
        nonnegative: Whether the value must be >= 0.
        minimum: Smallest value accepted, or None.
        maximum: Largest value accepted, or None.
        unit: The unit, for the message (``"m"``, ``"s"``).

    Returns:
        The value as a Python float.

    Raises:
        InvalidArgumentError: not a real scalar, beyond float64's range, of
            the wrong sign, or outside ``[minimum, maximum]``.
        NonFiniteError: NaN or infinite.
    """
    if type(value) is float:  # the common case, without the ABC checks
        number = value
    else:
        scalar = value
        if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iufO":
            scalar = value[()]
        if not _is_real_scalar(scalar):
            raise InvalidArgumentError(name, "a real number", describe(value))
        number = _to_float(scalar, name, "a real number")
    suffix = f" {unit}" if unit else ""
    if not math.isfinite(number):
        raise NonFiniteError(name, "a finite number", repr(number))
    if positive and not number > 0.0:
        raise InvalidArgumentError(name, f"a number > 0{suffix}", repr(number))
    if nonnegative and not number >= 0.0:
        raise InvalidArgumentError(name, f"a number >= 0{suffix}", repr(number))
    low = -math.inf if minimum is None else minimum
    high = math.inf if maximum is None else maximum
    if not low <= number <= high:
        raise InvalidArgumentError(
            name,
            f"a number in [{quantity(low, digits=12)}, {quantity(high, digits=12)}]{suffix}",
            repr(number),
        )
    return number


def as_length(value: object, name: str) -> float:
    """Coerce a link length [m] to a float in ``[MIN_LENGTH, MAX_LENGTH]``.

    Raises:
        InvalidArgumentError: not a real number, or outside the range (the
            message gives the range).
        NonFiniteError: NaN or infinite.
    """
    number = as_float(value, name)
    if not MIN_LENGTH <= number <= MAX_LENGTH:
        raise InvalidArgumentError(
            name, f"a length from {MIN_LENGTH:g} to {MAX_LENGTH:g} m", repr(number)
        )
    return number


def as_int(
    value: object,
    name: str,
    *,
    minimum: int | None = None,
    maximum: int | None = None,
) -> int:
    """Coerce an integer (Python, numpy, or a 0-d integer array) to an int.

    Args:
        value: An integer; bools and floats (even integral ones) are refused.
        name: Argument name, used in error messages.
        minimum: Smallest value accepted, or None.
        maximum: Largest value accepted, or None.

    Returns:
        The value as a Python int.

    Raises:
        InvalidArgumentError: not an integer, or outside ``[minimum, maximum]``.
    """
    words = "an integer"
    if minimum is not None:
        words += f" from {minimum}" if maximum is not None else f" >= {minimum}"
    if maximum is not None:
        words += f" to {maximum}" if minimum is not None else f" <= {maximum}"
    scalar = value
    if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iu":
        scalar = value[()]
    if isinstance(scalar, (bool, np.bool_)) or not isinstance(scalar, (int, np.integer)):
        raise InvalidArgumentError(name, words, describe(value))
    number = int(scalar)
    if (minimum is not None and number < minimum) or (maximum is not None and number > maximum):
        raise InvalidArgumentError(name, words, describe(number))
    return number


def result_array(shape: tuple[int, ...], name: str = "q") -> FloatArray:
    """An empty float64 result of ``shape``, refused if it would exceed :data:`MAX_ELEMENTS`.

    The input's own cap does not bound what a batch computes: 2**27 configurations of six
    joints pass it, and their transforms would take 17 GB. ``name`` is the input at fault.

    Raises:
        InvalidArgumentError: the result would hold more than :data:`MAX_ELEMENTS` numbers.
    """
    size = math.prod(shape)
    if size > MAX_ELEMENTS:
        raise InvalidArgumentError(
            name,
            f"a batch whose result fits in {MAX_ELEMENTS} numbers",
            f"a result of shape {shape} ({size} numbers)",
        )
    refuse_beyond_memory(name, 8 * size, shape)
    try:
        return np.empty(shape)
    except MemoryError:
        raise out_of_memory(name, shape) from None


# The memory limit of this process's cgroup as a container sees it (v2, then v1): "max"
# or v1's 2**63 - 4096 where there is none. A batch beyond it ends in the cgroup's OOM
# killer as one beyond the physical memory ends in the kernel's.
CGROUP_LIMITS = ("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes")


def _cgroup_limit() -> int:
    """[bytes] The least limit of :data:`CGROUP_LIMITS` that is set; 0 where none is."""
    least = 0
    for path in CGROUP_LIMITS:
        try:
            with open(path, "rb") as file:  # the kernel's pseudo-file of one line
                words = file.read(64).split()
        except OSError:
            continue
        if words and words[0].isdigit():
            limit = int(words[0])
            if limit > 0 and (least == 0 or limit < least):
                least = limit
    return least


@functools.cache
def machine_memory() -> int:
    """[bytes] The memory a batch's arrays must fit in.

    This machine's physical memory (``sysconf``), or the cgroup's memory limit
    (:data:`CGROUP_LIMITS`) where that is less (a container's); 0 where neither is known.
    """
    try:
        pages, size = os.sysconf("SC_PHYS_PAGES"), os.sysconf("SC_PAGE_SIZE")
    except (AttributeError, ValueError, OSError):
        pages, size = 0, 0
    physical = max(0, pages) * max(0, size)
    limit = _cgroup_limit()
    if limit and (physical == 0 or limit < physical):
        return limit
    return physical


def size_of(value: object) -> int:
    """How many numbers ``value`` holds as an array, without a copy of an ndarray.

    Args:
        value: Any argument.

    Returns:
        Its size; 0 for one that is not an array (ragged, unconvertible: its own check
        refuses it, named).
    """
    if isinstance(value, np.ndarray):
        return value.size
    try:
        return int(np.size(cast(Any, value)))
    except (ValueError, TypeError, OverflowError):
        return 0


def refuse_beyond_memory(name: str, nbytes: int, shape: tuple[int, ...]) -> None:
    """Refuse a batch whose arrays (``nbytes`` in all) exceed this machine's memory.

    Under Linux's default overcommit such arrays are handed out and the kernel's writes
    into them end the process (the OOM killer), not in an error: a batch larger than the
    physical memory can never be held, so it is refused before anything is allocated.

    Raises:
        InvalidArgumentError: ``nbytes`` exceeds :func:`machine_memory`, named ``name``.
    """
    total = machine_memory()
    if total and nbytes > total:
        raise out_of_memory(name, shape)


def out_of_memory(name: str, shape: tuple[int, ...]) -> InvalidArgumentError:
    """The error of a batch whose arrays (shape ``shape``, float64) this machine cannot hold."""
    return InvalidArgumentError(
        name,
        "a batch whose arrays fit in this machine's memory (split it)",
        f"an array of shape {shape} ({8 * math.prod(shape)} bytes)",
    )


def as_float_array_or_bool(value: object, name: str) -> np.ndarray[Any, Any]:
    """``np.asarray(value)`` for a mask or weights (bools kept), our error for a ragged list.

    Raises:
        InvalidArgumentError: ``value`` is not an array of numbers (a ragged list, say).
    """
    try:
        return np.asarray(value)
    except (ValueError, TypeError) as exc:
        raise InvalidArgumentError(
            name, "an array of numbers", f"{describe(value)} ({exc})"
        ) from None
