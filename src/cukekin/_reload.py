"""``importlib.reload`` of the compiled core's submodules (``cukekin._core.ik``, ...).

The one extension module ``cukekin._core`` makes its submodules itself when it is
imported (bindings/core.cpp) and enters them in ``sys.modules``: no file holds them.
``importlib.reload`` finds a module's spec again, through its parent's ``__path__``
and ``sys.meta_path``; the extension module had no ``__path__`` (reload raised
``AttributeError: module 'cukekin._core' has no attribute '__path__'``) and no finder
knew the submodules.

So ``cukekin._core`` gets an empty ``__path__`` (no file is ever searched for one of
its submodules) and :class:`CoreSubmoduleFinder` answers for a submodule being
reloaded, with a loader that keeps the module as it is: reloading it does what
reloading the extension module itself does (CPython never initialises an extension
module twice) and returns the same module, its functions and classes unchanged. A
name that is not one of the submodules is left to the other finders.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import sys
import types
from collections.abc import Sequence

__all__ = ["CoreSubmoduleFinder", "install"]

_PREFIX = "cukekin._core."


class _KeepLoader(importlib.abc.Loader):
    """Loads a core submodule again by keeping it (it is made by the extension module)."""

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> None:
        """None: the default module creation (never used on a reload).

        Args:
            spec: The module's spec.
        """
        del spec

    def exec_module(self, module: types.ModuleType) -> None:
        """Nothing: the extension module filled it once, at its import.

        Args:
            module: The submodule being reloaded.
        """
        del module


class CoreSubmoduleFinder(importlib.abc.MetaPathFinder):
    """A ``sys.meta_path`` finder for the reload of a ``cukekin._core`` submodule."""

    def find_spec(
        self, name: str, path: Sequence[str] | None, target: types.ModuleType | None = None
    ) -> importlib.machinery.ModuleSpec | None:
        """The spec of ``name`` when it is a core submodule being reloaded, else None.

        Args:
            name: The module's full name.
            path: The parent package's ``__path__`` (unused: no file holds them).
            target: The module being reloaded; None on a first import.

        Returns:
            A spec whose loader keeps the module, or None (the other finders decide).
        """
        del path
        if target is None or not name.startswith(_PREFIX) or sys.modules.get(name) is not target:
            return None
        core = sys.modules.get("cukekin._core")
        if core is None or getattr(core, name.removeprefix(_PREFIX), None) is not target:
            return None
        return importlib.machinery.ModuleSpec(name, _KeepLoader())


def install() -> None:
    """Give ``cukekin._core`` its ``__path__`` and put the finder on ``sys.meta_path``, once."""
    import cukekin._core as core

    if getattr(core, "__path__", None) is None:
        core.__path__ = []
    # By the class's name: a reload of this module makes a new class.
    if not any(type(f).__name__ == "CoreSubmoduleFinder" for f in sys.meta_path):
        sys.meta_path.append(CoreSubmoduleFinder())
