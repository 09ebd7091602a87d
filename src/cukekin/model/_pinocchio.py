"""The compiled Pinocchio core (``cukekin._pin_core``), loaded with its version checked.

``_pin_core`` links the C++ library of the ``pin`` wheel it was built against; a
different ``pin`` at run time would mix two ABIs. The check happens once, here,
at import, and says what to reinstall.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import pinocchio as pin

from .._errors import CukekinError, InvalidArgumentError, ShapeError
from .._typing import FloatArray
from .._validate import describe
from ._arm_like import ArmLike

__all__ = [
    "fk_se3",
    "core_fk",
    "core_jacobian",
    "core_model_from_pinocchio",
    "core_model_from_urdf",
    "load_urdf",
    "pin_core",
    "read_urdf",
]


def _load() -> Any:
    """The ``cukekin._pin_core`` module, once its Pinocchio is known to be the running one."""
    try:
        import cukekin._pin_core as core
    except ImportError as exc:  # not built, or a pin with other libraries
        raise CukekinError(
            f"cukekin's compiled Pinocchio core cannot be loaded ({exc}). It links the C++ "
            f"library of the pin release it was built against (pin {pin.__version__} is "
            "imported here): install cukekin and pin==4.1.0 into one environment (reinstall "
            "cukekin there from the wheel or sdist you have, with `pip install --force-reinstall "
            "<file>`); docs/install.md, troubleshooting"
        ) from exc
    built = str(core.PINOCCHIO_VERSION)
    if built != pin.__version__:
        raise CukekinError(
            f"cukekin's compiled core links Pinocchio {built}'s C++ library but pin "
            f"{pin.__version__} is installed: install the pin it was built against "
            f"(`pip install pin=={built}`), or build cukekin against this pin (edit the "
            "pin pin of pyproject.toml's [build-system] and [project] and `pip install .`); "
            "docs/install.md, troubleshooting"
        )
    return core


pin_core = _load()


def core_model_from_urdf(text: str) -> Any:
    """Parse URDF text into a ``_pin_core.Model`` (pinocchio::urdf::buildModelFromXML).

    Raises:
        CukekinError: Pinocchio's parser refused the text (its message is kept).
    """
    try:
        return pin_core.Model.from_urdf_xml(text)
    except (RuntimeError, ValueError) as exc:
        raise CukekinError(f"Pinocchio could not parse the URDF: {exc}") from exc


def core_model_from_pinocchio(model: Any) -> Any:
    """Copy a ``pinocchio.Model`` into a ``_pin_core.Model`` through its serialized text.

    Raises:
        InvalidArgumentError: the model has mimic joints, whose serialized text
            Pinocchio loads back broken (its kinematics then crash), or its
            indices do not fit together (checked in C++ before any is followed).
        CukekinError: the model could not be serialized or loaded back.
    """
    mimic = [model.names[j] for j, joint in enumerate(model.joints) if "Mimic" in joint.shortname()]
    if mimic:
        raise InvalidArgumentError(
            "model",
            "a model without mimic joints (Pinocchio cannot copy them); build it without "
            "mimic=True",
            f"mimic joints {mimic}",
        )
    try:
        return pin_core.Model.from_serialized(model.saveToString())
    except ValueError as exc:  # std::invalid_argument: the indices do not fit together
        raise InvalidArgumentError(
            "model", "a consistent pinocchio.Model (every index inside the model)", str(exc)
        ) from None
    except RuntimeError as exc:
        raise CukekinError(f"Pinocchio could not copy the model: {exc}") from exc


def read_urdf(urdf: Any) -> str:
    """URDF text from text (starting with ``<``) or a file's path.

    Raises:
        InvalidArgumentError: neither text nor a readable file.
    """
    if isinstance(urdf, str) and urdf.lstrip().startswith("<"):
        return urdf
    if isinstance(urdf, (str, os.PathLike)):
        try:
            return Path(urdf).read_text()
        except (OSError, UnicodeDecodeError) as exc:
            raise InvalidArgumentError(
                "urdf", "URDF text or a readable URDF file", f"{urdf!s} ({exc})"
            ) from exc
    raise InvalidArgumentError("urdf", "URDF text or a path", describe(urdf))


def load_urdf(text: str) -> Any:
    """The ``pinocchio.Model`` of URDF text, ``<mimic>`` honoured; Boost's exceptions become ours.

    Raises:
        CukekinError: Pinocchio could not load it.
    """
    try:
        return pin.buildModelFromXML(text, mimic=True)
    except Exception as exc:  # Boost.Python / std exceptions
        raise CukekinError(f"Pinocchio could not load the URDF: {exc}") from exc


def core_fk(core: Any, tool_id: int, q: FloatArray) -> FloatArray:
    """Tool poses of a validated batch ``(..., nq)`` in the compiled core, ``(..., 4, 4)``."""
    flat = np.ascontiguousarray(q.reshape(-1, q.shape[-1]))
    out = np.empty((flat.shape[0], 4, 4))
    core.fk(tool_id, flat, out)
    return out.reshape(*q.shape[:-1], 4, 4)


def core_jacobian(core: Any, tool_id: int, q: FloatArray, nv: int) -> FloatArray:
    """Tool Jacobians of a validated batch ``(..., nq)`` in the compiled core, ``(..., 6, nv)``."""
    flat = np.ascontiguousarray(q.reshape(-1, q.shape[-1]))
    out = np.empty((flat.shape[0], 6, nv))
    core.jacobian(tool_id, flat, out)
    return out.reshape(*q.shape[:-1], 6, nv)


def fk_se3(arm: ArmLike, q: Any) -> Any:
    """The tool pose of one configuration as a ``pinocchio.SE3``.

    Args:
        arm: The arm.
        q: Joint values, shape ``(n,)``.

    Returns:
        ``pinocchio.SE3(fk(q))``, the tool-to-base transform.

    Raises:
        ShapeError: ``q`` is not one configuration.
    """
    values = arm.check_q(q)
    if values.shape != (arm.n,):
        raise ShapeError("q", f"shape ({arm.n},)", f"shape {values.shape}")
    return pin.SE3(arm.fk(values))
