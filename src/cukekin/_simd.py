"""The SIMD path of the compiled kernels, chosen once when cukekin is imported.

Every kernel of the core is compiled for AVX-512F, AVX2 and baseline x86-64 (SSE2),
and the one extension module ``cukekin._core`` picks one when it is imported
(``src/core/common/simd.hpp``).
The environment variable ``CUKEKIN_SIMD`` forces a path, so that the code an AVX2-only
or an older computer runs can be tested on a newer one:

* ``auto`` (or unset): the widest path the CPU supports;
* ``avx512``, ``avx2``: that path, or the widest below it that the CPU has (a
  :class:`RuntimeWarning` says so);
* ``scalar``: the baseline build.

The variable is read once, at import: setting it later changes nothing. Every path
gives the same bits (the kernels are compiled without FMA contraction).
"""

from __future__ import annotations

import os
import warnings

from ._errors import InvalidArgumentError, MissingDependency

__all__ = [
    "REQUESTED",
    "SIMD_PATHS",
    "check_pinocchio",
    "check_simd_request",
    "simd_path",
    "warn_if_capped",
]

SIMD_PATHS = ("auto", "avx512", "avx2", "scalar")
"""The values ``CUKEKIN_SIMD`` accepts."""

_ORDER = {"scalar": 0, "avx2": 1, "avx512": 2}
_BLANKS = " \t\n\r\f\v"  # what src/core/common/simd.hpp strips too


def check_simd_request() -> str:
    """``CUKEKIN_SIMD`` as asked for (``"auto"`` when unset or empty).

    Raises:
        InvalidArgumentError: the variable holds a value outside :data:`SIMD_PATHS`.
    """
    asked = os.environ.get("CUKEKIN_SIMD", "").strip(_BLANKS).lower() or "auto"
    if asked not in SIMD_PATHS:
        raise InvalidArgumentError(
            "CUKEKIN_SIMD (environment variable)",
            f"one of {', '.join(SIMD_PATHS)} (unset it for auto)",
            repr(asked),
        )
    return asked


def simd_path() -> str:
    """The SIMD path the compiled kernels run: ``"avx512"``, ``"avx2"`` or ``"scalar"``.

    Chosen once, when cukekin was imported, from the CPU and ``CUKEKIN_SIMD``.
    """
    from ._core import simd_path as kernel_path

    return kernel_path()


def warn_if_capped() -> None:
    """Warn when ``CUKEKIN_SIMD`` asked for a path wider than the CPU has."""
    from ._core import simd_cpu, simd_path

    ran, cpu = simd_path(), simd_cpu()
    if REQUESTED != "auto" and _ORDER[REQUESTED] > _ORDER[cpu]:
        warnings.warn(
            f"CUKEKIN_SIMD={REQUESTED}: this CPU supports at most {cpu}; the kernels run {ran}",
            RuntimeWarning,
            stacklevel=3,
        )


def check_pinocchio() -> None:
    """Refuse to go on without Pinocchio (the ``pin`` wheel), naming the fix.

    Raises:
        MissingDependency: ``pinocchio`` cannot be imported.
    """
    try:
        import pinocchio  # noqa: F401
    except ImportError as exc:
        raise MissingDependency(
            f"pin (Pinocchio, whose C++ library cukekin's core links; `import pinocchio` "
            f"said: {exc})",
            "",
            "pip install pin==4.1.0",
        ) from exc


REQUESTED = check_simd_request()
check_pinocchio()
"""``CUKEKIN_SIMD`` as read when cukekin was imported (checked before any kernel loads)."""
