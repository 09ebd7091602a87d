"""Write docs/api.md from the docstrings of the public names (``make api``).

tests/test_docs.py fails when the committed page differs from what this makes.
"""

from __future__ import annotations

import ast
import dataclasses
import enum
import inspect
import re
import sys
import textwrap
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
        signature = inspect.signature(obj)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return ""
    public = [p for p in signature.parameters.values() if not p.name.startswith("_")]
    text = str(signature.replace(parameters=public))
    # Annotations are strings (postponed evaluation): drop their quotes.
    return re.sub(r"(: |-> )'([^']*)'", r"\1\2", text)


def _attributes(cls: type) -> dict[str, str]:
    """The ``Attributes:`` section of a class docstring: name -> first paragraph."""
    doc = inspect.getdoc(cls) or ""
    match = re.search(r"^Attributes:\n((?:[ ]{4}.*\n?|\n)+)", doc, re.MULTILINE)
    if not match:
        return {}
    found: dict[str, str] = {}
    name = ""
    for line in match.group(1).splitlines():
        head = re.match(r"^[ ]{4}(\w+)(?: \([^)]*\))?: (.*)$", line)
        if head:
            name = head.group(1)
            found[name] = head.group(2)
        elif name and line.strip():
            found[name] += " " + line.strip()
    return found


def _fields(cls: type) -> list[str]:
    """Dataclass fields (or documented attributes), with types and meanings."""
    described = _attributes(cls)
    if dataclasses.is_dataclass(cls):
        hints = {f.name: f.type for f in dataclasses.fields(cls) if not f.name.startswith("_")}
    else:
        hints = dict.fromkeys(described, "")
    lines = []
    for name, kind in hints.items():
        kind_text = f": {kind}" if isinstance(kind, str) and kind else ""
        lines.append(f"- field `{name}{kind_text}`: {described.get(name, '')}".rstrip(": "))
    return lines


def _members(cls: type[enum.Enum]) -> list[str]:
    """Enum members with their values and the docstrings written under them."""
    notes: dict[str, str] = {}
    body = ast.parse(textwrap.dedent(inspect.getsource(cls))).body[0]
    if not isinstance(body, ast.ClassDef):
        return [f"- member `{m.name} = {m.value!r}`" for m in cls]
    for node, after in zip(body.body, body.body[1:], strict=False):
        if (
            isinstance(node, ast.Assign)
            and isinstance(node.targets[0], ast.Name)
            and isinstance(after, ast.Expr)
            and isinstance(after.value, ast.Constant)
            and isinstance(after.value.value, str)
        ):
            notes[node.targets[0].id] = " ".join(after.value.value.split())
    return [f"- member `{m.name} = {m.value!r}`: {notes.get(m.name, '')}".rstrip(": ") for m in cls]


def _section(module: ModuleType, prefix: str) -> list[str]:
    lines = []
    for name in module.__all__:
        obj = getattr(module, name)
        if inspect.isclass(obj):
            kind = "exception" if issubclass(obj, BaseException) else "class"
            if issubclass(obj, enum.Enum):
                kind = "enum"
            signature = "" if kind == "enum" else _signature(obj)
            lines.append(f"### `{prefix}{name}{signature}`\n\n*{kind}*. {_summary(obj)}\n")
            extra = _members(obj) if issubclass(obj, enum.Enum) else _fields(obj)
            if extra:
                lines += [*extra, ""]
            members = [
                (m, v)
                for m, v in vars(obj).items()
                if not m.startswith("_")
                and (inspect.isfunction(v) or isinstance(v, (property, classmethod)))
            ]
            for member, value in members:
                if isinstance(value, classmethod):  # from_urdf, from_model: bound to the class
                    value = getattr(obj, member)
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
