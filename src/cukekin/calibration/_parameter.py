"""One parameter of a calibration's identification model, with its unit."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._errors import InvalidArgumentError
from .._validate import as_float, describe

__all__ = ["CalibrationParameter", "unit_of"]


def unit_of(name: str) -> str:
    """The SI unit of a parameter by its name (``a2`` -> ``m``, ``c3`` -> ``rad/(N m)``)."""
    if name.startswith("frame_r") or name.startswith(("theta", "alpha")):
        return "rad"
    if name.startswith("c"):
        return "rad/(N m)"
    return "m"


@dataclass(frozen=True)
class CalibrationParameter:
    """One parameter of the identification model.

    Attributes:
        name: ``theta<i>``, ``d<i>``, ``a<i>``, ``alpha<i>`` (link i, 1-based),
            ``tool_x``/``_y``/``_z`` (the tool point in the last D-H frame),
            ``frame_x``/``_y``/``_z`` and ``frame_rx``/``_ry``/``_rz`` (the
            translation and rotation vector of ``transform_base_to_instrument``),
            ``c<i>`` (the compliance of joint i).
        value: The calibrated value [m, rad or rad/(N m): see :attr:`unit`].
        nominal: The value before calibration (the D-H table's; for the frame,
            the best rigid fit of the nominal model, or the given frame).
        standard_error: One standard deviation of ``value``, from the residual
            variance and (J^T J)^-1; 0 for a parameter not identified.
        identified: Whether the data identified it (else it is fixed at
            ``nominal``: unobservable, or redundant with the identified ones).

    Raises:
        InvalidArgumentError: an empty name, values that are not finite
            numbers, a negative standard error, or ``identified`` not a bool.
    """

    name: str
    value: float
    nominal: float
    standard_error: float
    identified: bool

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name:
            raise InvalidArgumentError(
                "name", "a parameter name (a non-empty str)", describe(self.name)
            )
        for attr in ("value", "nominal"):
            object.__setattr__(self, attr, as_float(getattr(self, attr), attr))
        error = as_float(self.standard_error, "standard_error", nonnegative=True)
        object.__setattr__(self, "standard_error", error)
        if not isinstance(self.identified, (bool, np.bool_)):
            raise InvalidArgumentError("identified", "a bool", describe(self.identified))
        object.__setattr__(self, "identified", bool(self.identified))

    @property
    def unit(self) -> str:
        """The unit of :attr:`value`: ``"m"``, ``"rad"`` or ``"rad/(N m)"``."""
        return unit_of(self.name)

    @property
    def change(self) -> float:
        """``value - nominal``."""
        return self.value - self.nominal
