"""The number of threads the compiled core's batches use, from Python.

Every batch of the core (``src/core/common/parallel.hpp``) runs on the cores the
process may use (its affinity mask), capped by the ``CUKEKIN_NUM_THREADS``
environment variable, read at each call. :func:`set_num_threads` sets that
variable in this process (``os.environ``, which the C library's ``getenv`` reads),
so one rule serves the variable and the function.
"""

from __future__ import annotations

import os
import re

from ._validate import as_int

__all__ = ["num_threads", "set_num_threads"]

_VARIABLE = "CUKEKIN_NUM_THREADS"


def _cores() -> int:
    """The cores this process may run on (its affinity mask)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except (AttributeError, OSError):  # no affinity on this platform
        return max(1, os.cpu_count() or 1)


def set_num_threads(count: int | None) -> None:
    """Cap the threads of the core's batches at ``count`` (None: every core the process has).

    It sets ``CUKEKIN_NUM_THREADS`` for this process (and the processes it
    starts afterwards). Call it before starting threads of your own: changing a
    process's environment while another thread reads it is not safe in C.

    Args:
        count: Threads >= 1 (more than the cores counts as all of them), or None.

    Raises:
        InvalidArgumentError: ``count`` is not an integer >= 1 or None.

    Example:
        >>> import cukekin
        >>> cukekin.set_num_threads(1)
        >>> cukekin.num_threads()
        1
        >>> cukekin.set_num_threads(None)
    """
    if count is None:
        os.environ.pop(_VARIABLE, None)
        return
    os.environ[_VARIABLE] = str(as_int(count, "count", minimum=1))


def num_threads() -> int:
    """The threads a large batch of the core uses now: the cores, capped by the variable.

    Returns:
        The count, >= 1 (the core's rule: a value of ``CUKEKIN_NUM_THREADS`` that
        is not a positive integer is ignored).
    """
    cores = _cores()
    # As strtol reads it in the C locale: ASCII white space and digits only (Python's \s
    # and \d also take "\u00a02" or "\u0662", which the core ignores).
    leading = re.match(r"[ \t\n\v\f\r]*[+-]?[0-9]+", os.environ.get(_VARIABLE, ""))
    cap = int(leading.group()) if leading else 0
    return min(cores, cap) if cap > 0 else cores
