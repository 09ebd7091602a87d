"""A COLLADA file's node tree, checked before assimp builds it.

Assimp copies a node for every ``<instance_node>`` and recurses into each
(``ColladaLoader::BuildHierarchy``): a 4 KB file of nodes that instance
each other ten times over asks for 10^10 nodes, a node that instances
itself (or a cycle) or 100 000 nested ``<node>`` elements overflow the C++
stack and kill the interpreter. So the file is streamed through expat first
(no tree kept) and refused when an element is nested deeper than
:data:`MAX_COLLADA_DEPTH`, when its node instances form a cycle, or when the
tree assimp would build (nested and instanced nodes, each geometry instance)
is deeper than :data:`MAX_COLLADA_DEPTH` or larger than
:data:`MAX_COLLADA_NODES`.
"""

from __future__ import annotations

import xml.parsers.expat

from .._errors import CukekinError

__all__ = ["MAX_COLLADA_DEPTH", "MAX_COLLADA_NODES", "check_collada"]

MAX_COLLADA_DEPTH = 128
"""The deepest element nesting, and node tree with its instances, a COLLADA mesh may have."""
MAX_COLLADA_NODES = 100_000
"""The most nodes and geometry instances a COLLADA mesh's tree may expand to."""
_MAX_ELEMENTS = 2_000_000  # elements of any kind: assimp's XML tree holds ~100 bytes each


class _Refused(Exception):
    """Raised inside the expat handlers: what is wrong, for the caller's message."""


def _fragment(url: str | None) -> str | None:
    return url[1:] if url and url.startswith("#") else None


def check_collada(name: str, data: bytes) -> None:
    """Refuse a COLLADA file whose node tree assimp could not build within the caps.

    Args:
        name: How messages name the file.
        data: The file's bytes.

    Raises:
        CukekinError: the file is not XML, is nested too deeply, instances
            nodes in a cycle or expands to too many nodes (the message names ``name``).
    """
    successors: list[list[str | int]] = []  # per node: nested node indices, instanced names
    weights: list[int] = []  # per node: itself and its geometry instances
    named: dict[str, list[int]] = {}  # id or name -> the nodes (assimp matches either)
    roots: list[int] = []
    open_nodes: list[int] = []
    tags: list[str] = []
    elements = 0

    def start(tag: str, attributes: dict[str, str]) -> None:
        nonlocal elements
        elements += 1
        if elements > _MAX_ELEMENTS:
            raise _Refused(f"has more than {_MAX_ELEMENTS} XML elements")
        tags.append(tag)
        if len(tags) > MAX_COLLADA_DEPTH:
            raise _Refused(
                f"has elements nested more than {MAX_COLLADA_DEPTH} (MAX_COLLADA_DEPTH) deep"
            )
        local = tag.rsplit("}", 1)[-1]
        if local == "node":
            index = len(weights)
            weights.append(1)
            successors.append([])
            for key in ("id", "name"):
                if attributes.get(key):
                    named.setdefault(attributes[key], []).append(index)
            if open_nodes:
                successors[open_nodes[-1]].append(index)
            elif any(t.rsplit("}", 1)[-1] == "visual_scene" for t in tags):
                roots.append(index)
            open_nodes.append(index)
        elif open_nodes and local == "instance_node":
            target = _fragment(attributes.get("url"))
            if target is not None:
                successors[open_nodes[-1]].append(target)
        elif open_nodes and local in ("instance_geometry", "instance_controller"):
            weights[open_nodes[-1]] += 1

    def end(tag: str) -> None:
        tags.pop()
        if tag.rsplit("}", 1)[-1] == "node":
            open_nodes.pop()

    parser = xml.parsers.expat.ParserCreate()
    parser.StartElementHandler = start
    parser.EndElementHandler = end
    try:
        parser.Parse(data, True)
        _expand(successors, weights, named, roots)
    except _Refused as why:
        raise CukekinError(f"{name} {why}: simplify it or convert it to STL or OBJ") from None
    except xml.parsers.expat.ExpatError as exc:
        raise CukekinError(f"{name} could not be read as COLLADA (XML): {exc}") from None


def _expand(
    successors: list[list[str | int]],
    weights: list[int],
    named: dict[str, list[int]],
    roots: list[int],
) -> None:
    """Refuse a cycle, or a tree deeper than MAX_COLLADA_DEPTH or larger than MAX_COLLADA_NODES."""
    cap = MAX_COLLADA_NODES + 1  # sizes are kept at most this: 10**10 is never summed

    def after(node: int) -> list[int]:
        found: list[int] = []
        for entry in successors[node]:
            found.extend(named.get(entry, ()) if isinstance(entry, str) else (entry,))
        return found

    size: dict[int, int] = {}
    depth: dict[int, int] = {}
    on_path: set[int] = set()
    for root in roots:
        stack: list[tuple[int, list[int]]] = []
        if root not in size:
            stack.append((root, after(root)))
            on_path.add(root)
        while stack:
            node, todo = stack[-1]
            if todo:
                child = todo.pop()
                if child in on_path:
                    raise _Refused("has node instances that form a cycle (a node inside itself)")
                if child not in size:
                    stack.append((child, after(child)))
                    on_path.add(child)
                continue
            stack.pop()
            on_path.discard(node)
            children = after(node)
            size[node] = min(cap, weights[node] + sum(size[c] for c in children))
            depth[node] = 1 + max((depth[c] for c in children), default=0)
            if depth[node] > MAX_COLLADA_DEPTH:
                raise _Refused(
                    f"has a node tree (its instances included) more than {MAX_COLLADA_DEPTH} "
                    "(MAX_COLLADA_DEPTH) deep"
                )
    total = sum(size[root] for root in roots)
    if total > MAX_COLLADA_NODES:
        raise _Refused(
            f"expands to more than {MAX_COLLADA_NODES} (MAX_COLLADA_NODES) nodes and geometry "
            "instances (nodes instanced many times over)"
        )
