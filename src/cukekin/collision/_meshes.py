"""A URDF's ``<collision>`` (or ``<visual>``) meshes: files found and checked.

Mesh file names are resolved here, not by Pinocchio, so that a missing,
empty or oversized file gets a clear :class:`~cukekin.CukekinError` naming
the file and the link before any loader reads it: ``package://PKG/rest`` is
``DIR/PKG/rest`` for the first of the package directories that holds it,
``file://`` and absolute paths are themselves, a relative path is looked up
in the package directories (pass the URDF's folder there). The files are
then read by :mod:`._mesh_file` (assimp through the core's checked opens, the
URDF's ``scale`` applied), and Pinocchio builds the geometry model with a
stand-in for each mesh (:func:`._geometry.checked_geometry`): it opens no mesh file.
"""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET
from collections.abc import Iterable
from pathlib import Path
from typing import Any

import numpy as np

from .._errors import CukekinError, InvalidArgumentError
from .._typing import FloatArray, IntArray
from .._validate import describe

__all__ = [
    "MAX_MESH_BYTES",
    "example_robot_data_folder",
    "MAX_MESH_TRIANGLES",
    "mesh_arrays",
    "package_directories",
    "resolve_meshes",
]

MAX_MESH_BYTES = 64 * 1024 * 1024
"""A collision mesh file larger than this [bytes] is refused (a visual mesh by mistake)."""
MAX_MESH_TRIANGLES = 200_000
"""A collision mesh with more triangles than this is refused."""


def _folder(entry: object) -> Path:
    if not isinstance(entry, (str, os.PathLike)):
        raise InvalidArgumentError("package_dirs", "folder paths", describe(entry))
    folder = Path(entry)
    if not folder.is_dir():
        raise InvalidArgumentError("package_dirs", "existing folders", repr(str(folder)))
    # Absolute: the folder meant now, whatever the working folder when a later checker
    # (without(), a pickled copy) or the Robot's kept geometry (keyed by it) reads it.
    return Path(os.path.abspath(folder))


def package_directories(package_dirs: Iterable[str | os.PathLike[str]] | None) -> list[Path]:
    """The folders searched for meshes: ``package_dirs``, then ``ROS_PACKAGE_PATH``'s.

    Raises:
        InvalidArgumentError: ``package_dirs`` is not a sequence of folder paths.
    """
    if isinstance(package_dirs, (str, os.PathLike)):
        package_dirs = [package_dirs]
    if package_dirs is not None and not isinstance(package_dirs, Iterable):
        raise InvalidArgumentError(
            "package_dirs", "a sequence of folder paths", describe(package_dirs)
        )
    folders = [_folder(entry) for entry in (() if package_dirs is None else package_dirs)]
    for entry in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep):
        if entry and Path(entry).is_dir():
            folders.append(Path(os.path.abspath(entry)))
    return folders


def example_robot_data_folder() -> Path:
    """The folder that holds example-robot-data's package (pass it in ``package_dirs``).

    Its ``example-robot-data/robots/`` has the URDFs and meshes of the arms
    (``ur_description``, ``panda_description``...); their ``package://`` mesh
    names are found from this folder.

    Returns:
        The folder (``.../site-packages/cmeel.prefix/share`` for the pip package).

    Raises:
        CukekinError: example-robot-data is not installed (``pip install
            example-robot-data``).

    Example:
        >>> import cukekin
        >>> share = cukekin.example_robot_data_folder()  # doctest: +SKIP
        >>> robots = share / "example-robot-data/robots"  # doctest: +SKIP
    """
    import importlib.metadata

    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        raise CukekinError(
            "example-robot-data is not installed: install it with `pip install "
            "example-robot-data` (or pass the folder of your robot's package in package_dirs)"
        ) from None
    marker = "example-robot-data/package.xml"
    for file in dist.files or ():
        if str(file).replace(os.sep, "/").endswith(marker):
            package = Path(str(file.locate())).parent
            if package.is_dir():
                return Path(os.path.abspath(package.parent))
    raise CukekinError(
        f"example-robot-data {dist.version} is installed without its {marker}: reinstall it"
    )


def _find(filename: str, folders: list[Path]) -> Path | None:
    if filename.startswith("package://"):
        rest = filename[len("package://") :]
        candidates = [folder / rest for folder in folders]
    elif filename.startswith("file://"):
        candidates = [Path(filename[len("file://") :])]
    elif os.path.isabs(filename):
        candidates = [Path(filename)]
    else:
        candidates = [folder / filename for folder in folders]
    for candidate in candidates:
        try:
            if candidate.is_file():
                return candidate
        except OSError:  # there, but not to be looked at: read_mesh says it cannot be read
            return candidate
    return None


def _checked(filename: str, link: str, folders: list[Path], element: str = "collision") -> Path:
    path = _find(filename, folders)
    if path is None:
        looked = ", ".join(str(f) for f in folders) or "no package_dirs given"
        raise CukekinError(
            f"the {element} mesh {filename!r} of link {link!r} was not found "
            f"(looked in: {looked}); pass its package's parent folder in package_dirs"
        )
    try:
        size = path.stat().st_size
    except OSError as exc:
        raise CukekinError(
            f"the {element} mesh {str(path)!r} of link {link!r} exists but cannot be read: "
            f"{exc.strerror}"
        ) from None
    if size == 0:
        raise CukekinError(f"the {element} mesh {str(path)!r} of link {link!r} is an empty file")
    if size > MAX_MESH_BYTES:
        raise CukekinError(
            f"the {element} mesh {str(path)!r} of link {link!r} is {size} bytes, more than "
            f"the {MAX_MESH_BYTES} a mesh may have: simplify it"
        )
    return path.resolve()


_GEOMETRY_ATTRIBUTES = {
    "box": (("size", 3),),
    "sphere": (("radius", 1),),
    "cylinder": (("radius", 1), ("length", 1)),
    "capsule": (("radius", 1), ("length", 1)),
    "mesh": (),
}


def _positive_numbers(text: str | None, count: int, where: str) -> None:
    """Refuse ``text`` unless it is ``count`` finite numbers > 0 separated by spaces."""
    expected = f"{count} finite number{'s' if count > 1 else ''} > 0 separated by spaces"
    if text is None:
        raise CukekinError(f"{where} is missing: expected {expected}")
    try:
        values = [float(v) for v in text.split()]
    except ValueError:
        values = []
    if len(values) != count or not all(np.isfinite(v) and v > 0 for v in values):
        raise CukekinError(f"{where} is {text!r}: expected {expected}")


def _check_geometry(collision: ET.Element, link: str) -> None:
    """Refuse a ``<collision>`` whose geometry would be dropped or mis-sized by the loader."""
    shapes = list(collision.find("geometry") or [])
    if collision.find("geometry") is None or len(shapes) != 1:
        raise CukekinError(
            f"a <collision> of link {link!r} has {len(shapes)} shapes in its <geometry>: "
            f"expected one of {sorted(_GEOMETRY_ATTRIBUTES)}"
        )
    shape = shapes[0]
    if shape.tag not in _GEOMETRY_ATTRIBUTES:
        raise CukekinError(
            f"the collision geometry <{shape.tag}> of link {link!r} is not one of "
            f"{sorted(_GEOMETRY_ATTRIBUTES)}"
        )
    for attribute, count in _GEOMETRY_ATTRIBUTES[shape.tag]:
        where = f"the <{shape.tag}> {attribute!r} of link {link!r}"
        _positive_numbers(shape.get(attribute), count, where)
    if shape.tag == "mesh" and shape.get("scale") is not None:
        _positive_numbers(shape.get("scale"), 3, f"the <mesh> 'scale' of link {link!r}")


def resolve_meshes(urdf: str, package_dirs: list[Path], element: str = "collision") -> str:
    """The URDF text with each ``element`` mesh's file name made an absolute, checked path.

    The other elements (``visual`` for ``"collision"``, and the other way) are dropped:
    the checker reads only collision geometry, the viewer only visual geometry.

    Raises:
        CukekinError: a mesh file that is missing, empty or too large, a
            collision geometry whose sizes (``box`` ``size``, ``sphere``
            ``radius``, ``cylinder`` ``radius`` and ``length``, ``mesh``
            ``scale``) are missing or not finite numbers > 0, or a URDF that
            is not XML.
    """
    try:
        root = ET.fromstring(urdf)
    except ET.ParseError as exc:
        raise CukekinError(f"the arm's URDF is not valid XML: {exc}") from None
    other = "visual" if element == "collision" else "collision"
    for link in root.iter("link"):
        for dropped in link.findall(other):
            link.remove(dropped)
        for kept in link.findall(element):
            _check_geometry(kept, link.get("name", "?"))
        for mesh in link.findall(f"{element}/geometry/mesh"):
            filename = mesh.get("filename", "")
            mesh.set(
                "filename", str(_checked(filename, link.get("name", "?"), package_dirs, element))
            )
    return ET.tostring(root, encoding="unicode")


def mesh_arrays(name: str, geometry: Any) -> tuple[FloatArray, IntArray]:
    """The vertices [m] ``(V, 3)`` and triangles ``(T, 3)`` of a coal BVH model.

    Raises:
        CukekinError: a mesh without triangles, with more than
            :data:`MAX_MESH_TRIANGLES`, or with non-finite vertices.
    """
    count = int(geometry.num_tris)
    if count == 0 or int(geometry.num_vertices) < 3:
        raise CukekinError(f"the collision mesh {name!r} has no triangles (an unreadable file?)")
    if count > MAX_MESH_TRIANGLES:
        raise CukekinError(
            f"the collision mesh {name!r} has {count} triangles, more than the "
            f"{MAX_MESH_TRIANGLES} a collision mesh may have: simplify it"
        )
    vertices = np.array(geometry.vertices(), dtype=np.float64).reshape(-1, 3)
    if not np.isfinite(vertices).all():
        raise CukekinError(f"the collision mesh {name!r} has non-finite vertices")
    triangles = np.empty((count, 3), dtype=np.int64)
    for k in range(count):
        triangle = geometry.tri_indices(k)
        triangles[k] = (triangle[0], triangle[1], triangle[2])
    if triangles.min() < 0 or triangles.max() >= vertices.shape[0]:
        raise CukekinError(f"the collision mesh {name!r} has triangles of missing vertices")
    return vertices, triangles
