"""A mesh obstacle's file: checked, then read through coal's loader (assimp) into triangles.

Whatever assimp reads goes (STL, OBJ, DAE, PLY...). The file is refused
before assimp sees it when it is missing, not a regular file, empty or larger
than :data:`~cukekin.collision._meshes.MAX_MESH_BYTES` (64 MiB); after
loading, a mesh without triangles, with more than
:data:`~cukekin.collision._meshes.MAX_MESH_TRIANGLES` (200 000) or with
non-finite vertices is refused. Each error is a :class:`~cukekin.CukekinError`
whose message names the file.
"""

from __future__ import annotations

import os
import re
import stat
from pathlib import Path

import numpy as np

from .._errors import CukekinError, InvalidArgumentError
from .._typing import FloatArray, IntArray
from .._validate import describe
from . import _meshes
from ._meshes import MAX_MESH_BYTES, mesh_arrays

__all__ = ["load_mesh_file", "mesh_path"]


def mesh_path(path: object, folder: Path | None = None) -> Path:
    """``path`` as an absolute path, a relative one taken from ``folder`` (or the working folder).

    Raises:
        InvalidArgumentError: ``path`` is not a str or os.PathLike, or has a NUL byte.
    """
    if not isinstance(path, (str, os.PathLike)) or isinstance(path, bytes):
        raise InvalidArgumentError("path", "a mesh file path (str or os.PathLike)", describe(path))
    text = os.fspath(path)
    if not isinstance(text, str) or not text or "\x00" in text:
        raise InvalidArgumentError("path", "a mesh file path without NUL bytes", repr(text))
    where = Path(text).expanduser()
    if not where.is_absolute():
        where = (Path.cwd() if folder is None else folder) / where
    return Path(os.path.abspath(where))


def load_mesh_file(path: Path) -> tuple[FloatArray, IntArray]:
    """The vertices [m] ``(V, 3)`` (in the file's units) and triangles ``(T, 3)`` of a mesh file.

    Args:
        path: An absolute path (:func:`mesh_path`).

    Returns:
        The vertices and the triangles (indices of the vertices).

    Raises:
        CukekinError: the file is missing, not a file, empty, too large,
            unreadable by assimp, or holds no triangles, too many or
            non-finite vertices (the message names ``path``).
    """
    shown = repr(str(path))
    try:
        status = path.stat()
    except OSError as exc:
        raise CukekinError(f"the mesh file {shown} cannot be read: {exc.strerror}") from None
    if not path.is_file():
        raise CukekinError(f"the mesh file {shown} is not a regular file")
    if status.st_size == 0:
        raise CukekinError(f"the mesh file {shown} is an empty file")
    if status.st_size > MAX_MESH_BYTES:
        raise CukekinError(
            f"the mesh file {shown} is {status.st_size} bytes, more than the "
            f"{MAX_MESH_BYTES} (MAX_MESH_BYTES) a mesh obstacle may have: simplify it"
        )
    if not os.access(path, os.R_OK):
        raise CukekinError(f"the mesh file {shown} cannot be read: permission denied")
    _check_binary_stl(path, status.st_size)
    _check_material_files(path)
    import coal  # type: ignore[import-untyped]

    try:
        geometry = coal.MeshLoader().load(str(path))
    except Exception as exc:  # Boost.Python re-raises coal's failure as a ValueError
        raise CukekinError(
            f"the mesh file {shown} could not be read by assimp (STL, OBJ, DAE...): {_reason(exc)}"
        ) from None
    vertices, triangles = mesh_arrays(str(path), geometry)
    return np.ascontiguousarray(vertices), np.ascontiguousarray(triangles)


def _reason(error: Exception) -> str:
    """The message of coal's error without its source location: what assimp said."""
    text = str(error)
    if "message:" in text:
        text = text.split("message:", 1)[1]
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    return "; ".join(lines) or type(error).__name__


_MTLLIB = re.compile(rb"^[ \t]*mtllib[ \t]+([^\r\n]*)", re.MULTILINE)


def _check_material_files(path: Path) -> None:
    """Refuse an OBJ whose ``mtllib`` names a FIFO, a device or a folder (assimp blocks on it)."""
    with path.open("rb") as stream:
        data = stream.read()
    for match in _MTLLIB.finditer(data):
        rest = match.group(1).decode("utf-8", "replace").strip()
        for name in {rest, *rest.split()}:
            where = path.parent / name
            try:
                mode = where.stat().st_mode
            except (OSError, ValueError):
                continue  # missing: assimp goes on without materials
            if not stat.S_ISREG(mode):
                raise CukekinError(
                    f"the mesh file {str(path)!r} names the material file {str(where)!r}, "
                    "which is not a regular file"
                )


def _check_binary_stl(path: Path, size: int) -> None:
    """Refuse a binary STL whose header counts too many triangles, before assimp loads them."""
    if size < 84:
        return
    with path.open("rb") as stream:
        head = stream.read(84)
    count = int(np.frombuffer(head[80:84], dtype="<u4")[0])
    if size == 84 + 50 * count and count > _meshes.MAX_MESH_TRIANGLES:  # 50 bytes a triangle
        raise CukekinError(
            f"the mesh file {str(path)!r} has {count} triangles, more than the "
            f"{_meshes.MAX_MESH_TRIANGLES} (MAX_MESH_TRIANGLES) a mesh obstacle may have: "
            "simplify it"
        )
