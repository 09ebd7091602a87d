"""`make asan`: import the compiled core from the sanitized build in $CUKEKIN_ASAN_DIR.

Python runs this after the .pth files of site-packages (the editable install's finder),
so the finder below comes first: the extension module ``cukekin._core`` (every submodule)
loads from the sanitized build (when it is not built there it loads as usual, and says so),
the Python package from the checkout as usual.
"""

from __future__ import annotations

import importlib.machinery
import importlib.util
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType

_BUILD = Path(os.environ.get("CUKEKIN_ASAN_DIR", "build/asan"))
_MODULES = ("_core",)


class _SanitizedCore:
    """A meta-path finder of cukekin's extension modules in the sanitized build."""

    @classmethod
    def find_spec(
        cls, name: str, path: Sequence[str] | None = None, target: ModuleType | None = None
    ) -> importlib.machinery.ModuleSpec | None:
        package, _, module = name.partition(".")
        if package != "cukekin" or module not in _MODULES:
            return None
        for suffix in importlib.machinery.EXTENSION_SUFFIXES:
            file = _BUILD / f"{module}{suffix}"
            if file.is_file():
                return importlib.util.spec_from_file_location(name, file)
        print(f"make asan: {module} is not sanitized (not built in {_BUILD})", file=sys.stderr)
        return None


sys.meta_path.insert(0, _SanitizedCore)
