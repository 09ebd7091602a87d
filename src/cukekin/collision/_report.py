"""The result of a path check: where the first collision is, and between which shapes."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .._typing import FloatArray
from .._validate import frozen_copy

__all__ = ["CollisionReport"]


@dataclass(frozen=True, eq=False)
class CollisionReport:
    """A joint-space path checked between its samples.

    Attributes:
        ok: No configuration on the path (between the samples too) comes
            within the checker's margin of the scene or of itself.
        min_clearance: Smallest clearance [m] over the samples and, when the
            path collides, the colliding configuration found (so at most the
            margin then; the margin not subtracted).
        sample: Index of the first colliding sample, or of the sample that
            starts the interval holding the first collision; None if ``ok``.
        time: Time [s] of the first collision found (a trajectory's clock; a
            waypoint path uses its row index as time), or None.
        between: Whether that collision lies strictly between two samples.
        pair: The two shapes in collision (arm shape; obstacle or arm shape),
            or None.
        q: The colliding configuration found [rad], shape ``(n,)``, or None.
        evaluations: Configurations whose clearance the check computed.
        clearance: The clearance [m] of the colliding configuration ``q`` (at
            most the margin; negative: interpenetration), or None if ``ok``.
        fraction: Where ``q`` lies on the interval that starts at ``sample``
            (0 at that sample, 1 at the next), or None if ``ok``.
    """

    ok: bool
    min_clearance: float
    sample: int | None
    time: float | None
    between: bool
    pair: tuple[str, str] | None
    q: FloatArray | None
    evaluations: int
    clearance: float | None = None
    fraction: float | None = None

    def __post_init__(self) -> None:
        if self.q is not None:  # a read-only copy, never the caller's buffer
            object.__setattr__(self, "q", frozen_copy(self.q, np.float64))

    def __reduce__(self) -> tuple[Any, ...]:
        # Through the constructor, so copies and pickles keep q read-only.
        fields = (self.ok, self.min_clearance, self.sample, self.time, self.between)
        extra = (self.clearance, self.fraction)
        return (CollisionReport, (*fields, self.pair, self.q, self.evaluations, *extra))
