"""Write docs/api.md from the docstrings of the public names (``make api``).

tests/test_docs.py fails when the committed page differs from what this makes.
"""

from __future__ import annotations

import inspect
import re
import sys
import typing
from pathlib import Path
from types import ModuleType

import cukekin
from cukekin import canbus

OUT = Path(__file__).resolve().parent / "api.md"


def _summary(obj: object) -> str:
    doc = inspect.getdoc(obj) or ""
    return doc.split("\n\n")[0].replace("\n", " ")


def _signature(obj: object) -> str:
    try:
        text = str(inspect.signature(obj))  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return ""
    # Annotations are strings (postponed evaluation): drop their quotes.
    return re.sub(r"(: |-> )'([^']*)'", r"\1\2", text)


def _section(module: ModuleType, prefix: str) -> list[str]:
    lines = []
    for name in module.__all__:
        obj = getattr(module, name)
        if inspect.isclass(obj):
            kind = "exception" if issubclass(obj, BaseException) else "class"
            lines.append(f"### `{prefix}{name}{_signature(obj)}`\n\n*{kind}*. {_summary(obj)}\n")
            members = [
                (m, v)
                for m, v in vars(obj).items()
                if not m.startswith("_") and (inspect.isfunction(v) or isinstance(v, property))
            ]
            for member, value in members:
                target = value.fget if isinstance(value, property) else value
                sig = "" if isinstance(value, property) else _signature(value)
                lines.append(f"- `{member}{sig}`: {_summary(target)}")
            if members:
                lines.append("")
        elif typing.get_origin(obj) is typing.Literal:
            choices = ", ".join(repr(a) for a in typing.get_args(obj))
            lines.append(f"### `{prefix}{name}`\n\n*type* `Literal[{choices}]`.\n")
        elif callable(obj):
            lines.append(f"### `{prefix}{name}{_signature(obj)}`\n\n{_summary(obj)}\n")
        elif hasattr(obj, "read_text"):  # a packaged file: its path depends on the install
            lines.append(f"### `{prefix}{name}`\n\n*constant*: the installed `{obj.name}`.\n")
        else:
            lines.append(f"### `{prefix}{name}`\n\n*constant* `{obj!r}`.\n")
    return lines


def render() -> str:
    """The text of docs/api.md."""
    head = [
        "# API reference",
        "",
        "Generated from the docstrings by `docs/make_api.py` (`make api`); every name",
        "of `cukekin.__all__` and `cukekin.canbus.__all__`, in that order. Units are",
        "SI (m, rad, s) unless a name says otherwise.",
        "",
        "## `cukekin`",
        "",
    ]
    tail = ["## `cukekin.canbus` (the `can` extra)", ""]
    text = "\n".join(head + _section(cukekin, "") + tail + _section(canbus, "canbus."))
    return text.rstrip() + "\n"


def main() -> int:
    """Write the page."""
    OUT.write_text(render())
    print(OUT)
    return 0


if __name__ == "__main__":
    sys.exit(main())
