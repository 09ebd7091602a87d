"""The old private name of :mod:`cukekin.app.demo_cycle`, kept for code not yet moved."""

from __future__ import annotations

from .demo_cycle import *  # noqa: F403
from .demo_cycle import __all__ as __all__
