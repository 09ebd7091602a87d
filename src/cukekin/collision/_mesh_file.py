"""A mesh file: checked, then read by assimp through checked opens of ours into triangles.

Only the formats whose memory assimp bounds by their bytes are read
(:data:`MESH_FORMATS`: STL, OBJ with its material files, COLLADA, by the file's
extension); glTF, 3MF (a zip that inflates inside assimp), X3D and the others
are refused. The file is refused before assimp sees it when it is missing,
unreadable, not a regular file, empty or larger than
:data:`~cukekin.collision._meshes.MAX_MESH_BYTES` (64 MiB). Assimp then opens
every file through the compiled core's IOSystem (src/core/collision/mesh_file.cpp):
the mesh file and each file it names (an OBJ's ``mtllib``) must be a regular
file (a FIFO or a device is refused at once, never waited on), and all of them
together within ``MAX_MESH_BYTES``; an OBJ's face, line and point lines and
the numbers in them are capped before assimp parses it, its and its material
files' ``usemtl``/``newmtl``/``mtllib``/``o``/``g`` lines by the core, and a
COLLADA node tree is checked first by :mod:`._collada_check` (cycles, depth,
instances). After loading, a mesh without triangles,
with more than :data:`~cukekin.collision._meshes.MAX_MESH_TRIANGLES` (200 000,
counted before they are copied) or with non-finite vertices is refused. Each
error is a :class:`~cukekin.CukekinError` whose message names the file. The
triangles are those coal's loader (``coal.MeshLoader``) gives for the same
file: the same assimp options and node transforms.
"""

from __future__ import annotations

import errno
import os
import re
import stat
from pathlib import Path

import numpy as np

from .._core.col import MESH_FORMATS as _FORMATS
from .._core.col import load_mesh_file as _core_load
from .._errors import CukekinError, InvalidArgumentError
from .._typing import FloatArray, IntArray
from .._validate import describe
from . import _meshes
from ._collada_check import check_collada
from ._meshes import MAX_MESH_BYTES

__all__ = ["MESH_FORMATS", "load_mesh_file", "mesh_path", "read_mesh"]

MESH_FORMATS: tuple[str, ...] = tuple(_FORMATS.split())
"""The mesh file extensions read (lower case): ``("dae", "obj", "stl")``."""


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
    """The vertices ``(V, 3)`` (in the file's units) and triangles ``(T, 3)`` of a mesh file.

    Args:
        path: An absolute path (:func:`mesh_path`).

    Returns:
        The vertices and the triangles (indices of the vertices).

    Raises:
        CukekinError: the file is missing, unreadable, not a regular file,
            empty, too large, of a format not read, names a file that is refused,
            is unreadable by assimp, or holds no triangles, too many or
            non-finite vertices (the message names ``path``).
    """
    return read_mesh(path, (1.0, 1.0, 1.0), "the mesh file {path}")


def read_mesh(
    path: Path, scale: tuple[float, float, float], what: str
) -> tuple[FloatArray, IntArray]:
    """:func:`load_mesh_file` with ``scale`` applied as coal's loader applies it.

    Args:
        path: An absolute path.
        scale: Factors (x, y, z) > 0 multiplied into the vertices.
        what: How the messages name the file, ``{path}`` where its path goes
            (``"the collision mesh {path} of link 'x'"``).

    Returns:
        The vertices ``(V, 3)`` (scaled) and the triangles ``(T, 3)``.

    Raises:
        CukekinError: as :func:`load_mesh_file`.
    """
    shown = repr(str(path))
    name = what.format(path=shown)
    suffix = path.suffix.lower().lstrip(".")
    if suffix not in MESH_FORMATS:
        raise CukekinError(
            f"{name} is a {suffix or 'extension-less'} file: the formats read are "
            f"{', '.join(MESH_FORMATS)} (others, such as glTF, 3MF or X3D, name or pack files "
            "whose size is not bounded): convert it to STL or OBJ"
        )
    try:  # O_NONBLOCK: a FIFO put there is not waited on (fstat refuses it)
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC | os.O_NOCTTY)
    except OSError as exc:
        if exc.errno in (errno.ENOENT, errno.ENOTDIR):
            raise CukekinError(f"{name} does not exist") from None
        raise CukekinError(f"{name} exists but cannot be read: {exc.strerror}") from None
    try:
        status = os.fstat(fd)
        if not stat.S_ISREG(status.st_mode):
            raise CukekinError(f"{name} is not a regular file")
        if status.st_size == 0:
            raise CukekinError(f"{name} is an empty file")
        if status.st_size > MAX_MESH_BYTES:
            raise CukekinError(
                f"{name} is {status.st_size} bytes, more than the "
                f"{MAX_MESH_BYTES} (MAX_MESH_BYTES) a mesh may have: simplify it"
            )
        if suffix == "stl":
            _check_binary_stl(name, os.pread(fd, 84, 0), status.st_size)
        if suffix in _LINE_COUNTS:
            data = os.pread(fd, status.st_size, 0)
            _check_lines(name, data, suffix)
            if suffix == "obj":
                _check_obj_indices(name, data)
        elif suffix == "dae":
            check_collada(name, os.pread(fd, status.st_size, 0))
    finally:
        os.close(fd)
    try:
        vertices, triangles = _core_load(
            os.fsencode(path), *scale, MAX_MESH_BYTES, _meshes.MAX_MESH_TRIANGLES
        )
    except ValueError as exc:  # what is wrong with the file ("has no triangles")
        raise CukekinError(f"{name} {exc}") from None
    if not np.isfinite(vertices).all():
        raise CukekinError(f"{name} has non-finite vertices")
    return np.ascontiguousarray(vertices), np.ascontiguousarray(triangles, dtype=np.int64)


# A line per triangle (an OBJ face line gives one or more; an ASCII STL facet one) and per
# vertex: counted before assimp parses the file (its OBJ parser holds many times the bytes
# of the face lines it reads).
_LINE_COUNTS = {
    "obj": (
        (re.compile(rb"^[ \t]*[fpl][ \t]", re.MULTILINE), 1),  # a face object each, kept
        (re.compile(rb"^[ \t]*v[ \t]", re.MULTILINE), 3),
    ),
    "stl": (
        (re.compile(rb"^[ \t]*facet[ \t]", re.MULTILINE), 1),
        (re.compile(rb"^[ \t]*vertex[ \t]", re.MULTILINE), 3),
    ),
}


def _check_lines(name: str, data: bytes, suffix: str) -> None:
    """Refuse a text mesh whose face (or vertex) lines exceed what the triangle cap allows."""
    cap = _meshes.MAX_MESH_TRIANGLES
    for pattern, per_triangle in _LINE_COUNTS[suffix]:
        most = per_triangle * cap
        for count, _ in enumerate(pattern.finditer(data), start=1):
            if count > most:  # stops at the cap: never counts millions
                what = "faces" if per_triangle == 1 else "vertices"
                raise CukekinError(
                    f"{name} has more than {most} {what}: more triangles than the {cap} "
                    "(MAX_MESH_TRIANGLES) a mesh may have: simplify it"
                )


MAX_FACE_VERTICES = 1000
"""The most vertices an OBJ face may have (assimp's triangulation of one face is quadratic)."""
_OBJ_INDEXED = re.compile(rb"^[ \t]*([fpl])[ \t]([^\n]*)", re.MULTILINE)
_NUMBER = re.compile(rb"[0-9]+")


def _numbers(text: bytes) -> int:
    """The runs of digits in ``text`` (assimp reads an index from each)."""
    if len(text) < 4096:
        return len(_NUMBER.findall(text))
    digit = np.frombuffer(text, dtype=np.uint8) - ord("0") < 10
    return int(digit[0]) + int(np.count_nonzero(digit[1:] & ~digit[:-1]))


def _check_obj_indices(name: str, data: bytes) -> None:
    """Refuse an OBJ whose face, line and point statements name more indices than the cap.

    Assimp keeps a face for each point of a ``p`` line and each segment of an
    ``l`` line (dropped only after loading), and triangulates a face of n
    vertices in O(n^2): one line of a million indices costs gigabytes or hours.
    A line ending in a backslash goes on on the next, as assimp reads it.
    """
    cap = _meshes.MAX_MESH_TRIANGLES
    most = 9 * cap  # v/vt/vn: three numbers a vertex, three vertices a triangle
    total = 0
    for match in _OBJ_INDEXED.finditer(re.sub(rb"\\\r?\n", b" ", data)):
        count = _numbers(match.group(2))
        if match.group(1) == b"f" and count > 3 * MAX_FACE_VERTICES:
            raise CukekinError(
                f"{name} has a face of more than {MAX_FACE_VERTICES} (MAX_FACE_VERTICES) "
                "vertices: triangulate it"
            )
        total += count
        if total > most:
            raise CukekinError(
                f"{name} has more than {most} indices in its f, l and p lines: more than "
                f"the {cap} (MAX_MESH_TRIANGLES) triangles a mesh may have: simplify it"
            )


def _check_binary_stl(name: str, head: bytes, size: int) -> None:
    """Refuse a binary STL whose header counts too many triangles, before assimp loads them."""
    if len(head) < 84:
        return
    count = int(np.frombuffer(head[80:84], dtype="<u4")[0])
    if size == 84 + 50 * count and count > _meshes.MAX_MESH_TRIANGLES:  # 50 bytes a triangle
        raise CukekinError(
            f"{name} has {count} triangles, more than the "
            f"{_meshes.MAX_MESH_TRIANGLES} (MAX_MESH_TRIANGLES) a mesh may have: simplify it"
        )
