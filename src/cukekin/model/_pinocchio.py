"""The compiled Pinocchio core (``cukekin._core.robot``), loaded with its version checked.

``_core.robot`` links the C++ library of the ``pin`` wheel it was built against; a
different ``pin`` at run time would mix two ABIs. The check happens once, here,
at import, and says what to reinstall.
"""

from __future__ import annotations

import os
import re
import threading
import warnings
from collections.abc import Callable
from typing import Any, TypeVar

import numpy as np
import pinocchio as pin

from .._errors import CukekinError, InvalidArgumentError
from .._typing import FloatArray
from .._validate import describe, read_text_capped
from ._rows import over_rows

__all__ = [
    "check_model",
    "frame_id",
    "core_fk",
    "core_jacobian",
    "core_model_from_pinocchio",
    "core_model_from_urdf",
    "MAX_URDF_BYTES",
    "PARSE_STACK_BYTES",
    "load_urdf",
    "load_urdf_models",
    "on_big_stack",
    "pin_core",
    "read_urdf",
]


def _load() -> Any:
    """The ``cukekin._core.robot`` module, once its Pinocchio is known to be the running one."""
    try:
        from cukekin._core import robot as core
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


def core_model_from_urdf(text: str, *, mimic: bool = True) -> Any:
    """Parse URDF text into a ``_core.robot.Robot`` (pinocchio::urdf::buildModelFromXML).

    Args:
        text: The URDF.
        mimic: Honour ``<mimic>`` (a mimic joint takes no entry of ``q``); False: every
            joint its own coordinate.

    Raises:
        CukekinError: Pinocchio's parser refused the text (its message is kept).
    """
    try:
        return pin_core.Robot.from_urdf_xml(text, mimic)
    except (RuntimeError, ValueError) as exc:
        raise CukekinError(f"Pinocchio could not parse the URDF: {exc}") from exc


def core_model_from_pinocchio(model: Any) -> Any:
    """Copy a ``pinocchio.Model`` into a ``_core.robot.Robot`` through its serialized text.

    The one place a model crosses as text: a model built in Python (:meth:`Arm.from_model`)
    lives in Pinocchio's own extension module, whose C++ object ours cannot take.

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
        return pin_core.Robot.from_serialized(model.saveToString())
    except ValueError as exc:  # std::invalid_argument: the indices do not fit together
        raise InvalidArgumentError(
            "model", "a consistent pinocchio.Model (every index inside the model)", str(exc)
        ) from None
    except RuntimeError as exc:
        raise CukekinError(f"Pinocchio could not copy the model: {exc}") from exc


MAX_URDF_BYTES = 64 * 1024 * 1024
"""The largest URDF (or D-H JSON) file read, in bytes: a bigger one (or an endless
device such as ``/dev/zero``) is refused after reading this much."""

PARSE_STACK_BYTES = 64 * 1024 * 1024
"""The stack of the thread Pinocchio parses on (its URDF parser recurses once per
link): whatever the calling thread's stack, a chain of :data:`MAX_URDF_DEPTH`
joints parses."""

_STACK_LOCK = threading.Lock()
_T = TypeVar("_T")


def on_big_stack(function: Callable[[], _T]) -> _T:
    """``function()`` run on a fresh thread with a :data:`PARSE_STACK_BYTES` stack.

    ``threading.stack_size`` is process-wide: it is set and restored under a
    lock. The function's exception is re-raised here.
    """
    result: list[_T] = []
    error: list[BaseException] = []

    def run() -> None:
        try:
            result.append(function())
        except BaseException as exc:  # re-raised on the calling thread
            error.append(exc)

    with _STACK_LOCK:
        previous = threading.stack_size()
        threading.stack_size(PARSE_STACK_BYTES)
        try:
            worker = threading.Thread(target=run, name="cukekin-urdf-parse", daemon=True)
            worker.start()
        finally:
            threading.stack_size(previous)
    worker.join()
    if error:
        raise error[0]
    return result[0]


def read_urdf(urdf: Any) -> str:
    """URDF text from text (starting with ``<``) or a file's path (at most :data:`MAX_URDF_BYTES`).

    Raises:
        InvalidArgumentError: neither text nor a readable file.
    """
    if isinstance(urdf, str) and urdf.lstrip().startswith("<"):
        return urdf
    if isinstance(urdf, (str, os.PathLike)):
        return read_text_capped(
            urdf,
            "urdf",
            "URDF text or a readable URDF file",
            cap=MAX_URDF_BYTES,
            cap_name="MAX_URDF_BYTES",
        )
    raise InvalidArgumentError("urdf", "URDF text or a path", describe(urdf))


def load_urdf(text: str) -> Any:
    """The ``pinocchio.Model`` of URDF text (see :func:`load_urdf_models` for ``<mimic>``)."""
    return load_urdf_models(text)[0]


_MIMIC = re.compile(
    r"<joint\b[^>]*?\bname\s*=\s*[\"']([^\"']*)[\"'][^>]*>(?:(?!</joint>).)*?<mimic\b", re.S
)


def _mimic_joints(text: str) -> list[str]:
    """Names of the joints of the URDF that carry a ``<mimic>`` element."""
    return _MIMIC.findall(text)


def _parse(text: str) -> tuple[Any, Any]:
    try:
        return pin.buildModelFromXML(text, mimic=True), None
    except Exception as exc:  # Boost.Python / std exceptions
        if "mimic" not in str(exc).lower():
            raise CukekinError(f"Pinocchio could not load the URDF: {exc}") from exc
        first = exc
    try:
        return pin.buildModelFromXML(text, mimic=False), first
    except Exception as exc:
        raise CukekinError(f"Pinocchio could not load the URDF: {exc}") from exc


def load_urdf_models(text: str) -> tuple[Any, Any]:
    """The ``pinocchio.Model`` and the ``_core.robot.Robot`` of URDF text.

    ``<mimic>`` is honoured (Pinocchio's ``mimic=True``: a mimic joint follows
    its primary and takes no entry of ``q``). Where Pinocchio refuses the mimic
    model (e.g. a mimic joint whose primary is not its ancestor, as in Talos or
    Romeo), both models are built without mimic and a :class:`UserWarning`
    names the mimic joints left as free coordinates. Both parses run on a
    thread with a :data:`PARSE_STACK_BYTES` stack (:func:`on_big_stack`).

    Raises:
        CukekinError: Pinocchio could not load it.
    """

    def build() -> tuple[Any, Any, Any]:
        model, refused = _parse(text)
        if refused is None:
            return model, core_model_from_urdf(text), None
        return model, core_model_from_urdf(text, mimic=False), refused

    model, core, refused = on_big_stack(build)
    if refused is not None:
        warnings.warn(
            f"Pinocchio refused the <mimic> of joints {_mimic_joints(text)} ({refused}): "
            "the URDF is loaded without mimic, these joints are free coordinates of q",
            UserWarning,
            stacklevel=3,
        )
    return model, core


def core_fk(core: Any, tool_id: int, q: FloatArray) -> FloatArray:
    """Tool poses of a validated batch ``(..., nq)`` in the compiled core, ``(..., 4, 4)``."""
    return over_rows(core.fk, q, (4, 4), tool_id)


def core_jacobian(core: Any, tool_id: int, q: FloatArray, nv: int) -> FloatArray:
    """Tool Jacobians of a validated batch ``(..., nq)`` in the compiled core, ``(..., 6, nv)``."""
    return over_rows(core.jacobian, q, (6, nv), tool_id)


def check_model(model: Any) -> None:
    """Refuse a model whose joint placements or limits are not a robot's (the joint named)."""
    lower = np.asarray(model.lowerPositionLimit, dtype=np.float64)
    upper = np.asarray(model.upperPositionLimit, dtype=np.float64)
    velocity = np.asarray(model.velocityLimit, dtype=np.float64)
    for j in range(1, model.njoints):
        name = model.names[j]
        placement = np.asarray(model.jointPlacements[j].homogeneous, dtype=np.float64)
        rotation = placement[:3, :3]
        if not np.isfinite(placement).all():
            raise InvalidArgumentError(
                "model", f"finite joint placements (joint {name!r})", repr(placement.tolist())
            )
        if (
            not np.allclose(rotation.T @ rotation, np.eye(3), atol=1e-9)
            or np.linalg.det(rotation) <= 0.0
        ):
            raise InvalidArgumentError(
                "model",
                f"a rotation matrix in each joint placement (joint {name!r})",
                repr(rotation.tolist()),
            )
        joint = model.joints[j]
        q_span = slice(joint.idx_q, joint.idx_q + joint.nq)
        v_span = slice(joint.idx_v, joint.idx_v + joint.nv)
        low, high = lower[q_span], upper[q_span]
        if (low > high).any() or np.isnan(low).any() or np.isnan(high).any():
            raise InvalidArgumentError(
                "model",
                f"lowerPositionLimit <= upperPositionLimit (joint {name!r})",
                f"lower {low.tolist()}, upper {high.tolist()}",
            )
        speed = velocity[v_span]
        if (np.isnan(speed) | (speed < 0.0)).any():
            raise InvalidArgumentError(
                "model", f"velocityLimit >= 0 (joint {name!r})", repr(speed.tolist())
            )


def frame_id(model: Any, name: str) -> int:
    """The index of frame ``name``; where a link and a joint share it, the link's (BODY) frame."""
    matches = [i for i, frame in enumerate(model.frames) if frame.name == name]
    if len(matches) == 1:
        return matches[0]
    bodies = [i for i in matches if model.frames[i].type == pin.FrameType.BODY]
    if len(bodies) == 1:
        return bodies[0]
    kinds = [str(model.frames[i].type) for i in matches]
    raise InvalidArgumentError(
        "tool_frame",
        "a frame name that names one frame (or one link among them)",
        f"{name!r}, {kinds}",
    )
