"""RowReach: which fruit of a row each stop can harvest, how, and how long it takes."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._errors import InvalidArgumentError
from .._typing import BoolArray, FloatArray, Int8Array, IntArray
from .._validate import as_float, describe, frozen
from ._fields import floats, integers
from ._grasp import Reach

__all__ = ["FruitReason", "RowReach"]

FruitReason = Reach
"""A fruit's verdict over all stops: OK where some stop reaches it, else how far the best got."""

_RANK = {
    Reach.OUT_OF_REACH: 0,
    Reach.OUT_OF_LIMITS: 1,
    Reach.APPROACH_ANGLE: 2,
    Reach.LINE_OUT_OF_REACH: 3,
    Reach.APPROACH_BLOCKED: 4,
    Reach.TRANSIT_BLOCKED: 5,
    Reach.OK: 6,
}


@dataclass(frozen=True, eq=False, repr=False)
class RowReach:
    """The reachability table of a row: N fruit by M stops.

    Attributes:
        fruit: Fruit positions [m], greenhouse frame, shape ``(N, 3)``.
        stops: Candidate stops along the rail [m], shape ``(M,)``, increasing.
        status: :class:`Reach` code of each fruit from each stop, shape ``(N, M)``.
        cycle_time: Estimated cycle [s] of the fruit alone from the stop (from
            home to the line, in, the cut, out, home): ``inf`` where not OK,
            shape ``(N, M)``.
        pairs: The OK (fruit, stop) index pairs, row-major order, shape ``(P, 2)``.
        q_grasp: Joint values at the fruit [rad] of each pair, shape ``(P, n)``.
        q_pre: Joint values at the approach line's far end [rad], shape ``(P, n)``.
        service_time: Estimated time [s] of each pair at its fruit: the
            approach line, the cut, the retreat, shape ``(P,)``.
        transit_time: Estimated joint move [s] between home and each pair's
            line, shape ``(P,)`` (a cycle is ``service + 2 transit``).
        pitch: The wrist pitch [rad] of each pair, shape ``(P,)``.
        names: The fruit's obstacle names ("" where none), N of them.
        beyond_rail: Whether each fruit lies beyond the rail's ends (its
            nearest rail point is outside ``[s_min, s_max]``), shape ``(N,)``.
        home: The arm's rest configuration between fruit [rad], shape ``(n,)``.
        approach: The approach and retreat lines' length [m].
        dwell: The cut's time at each fruit [s].
        law: The moves' time law of the cycle times.
        vmax: The joint velocity limits of the cycle times [rad/s], ``(n,)``,
            or None (the arm's).
        amax: The joint acceleration limits [rad/s^2], ``(n,)``, or None (the arm's).
    """

    fruit: FloatArray
    stops: FloatArray
    status: Int8Array
    cycle_time: FloatArray
    pairs: IntArray
    q_grasp: FloatArray
    q_pre: FloatArray
    service_time: FloatArray
    transit_time: FloatArray
    pitch: FloatArray
    names: tuple[str, ...]
    beyond_rail: BoolArray
    home: FloatArray
    approach: float = 0.1
    dwell: float = 0.5
    law: str = "time-optimal"
    vmax: FloatArray | None = None
    amax: FloatArray | None = None

    def __post_init__(self) -> None:
        n = floats(self, "fruit", (None, 3)).shape[0]
        stops = floats(self, "stops", (None,))
        m = stops.size
        status = integers(self, "status", (n, m), np.int8)
        if status.size and not ((status >= 0) & (status < len(Reach))).all():
            raise InvalidArgumentError("status", "Reach codes", "others")
        cycle = floats(self, "cycle_time", (n, m), finite=False)
        pairs = integers(self, "pairs", (None, 2), np.int64)
        p = pairs.shape[0]
        if p and not ((pairs >= 0).all() and (pairs[:, 0] < n).all() and (pairs[:, 1] < m).all()):
            raise InvalidArgumentError("pairs", f"(fruit < {n}, stop < {m}) index pairs", "others")
        home = floats(self, "home", (None,))
        floats(self, "q_grasp", (p, home.size))
        floats(self, "q_pre", (p, home.size))
        for name in ("service_time", "transit_time", "pitch"):
            floats(self, name, (p,))
        if np.isnan(cycle).any() or (cycle < 0).any():
            raise InvalidArgumentError("cycle_time", "times >= 0 (inf: not reachable)", "others")
        if not isinstance(self.names, tuple) or len(self.names) != n:
            raise InvalidArgumentError("names", f"a tuple of {n} str", describe(self.names))
        beyond = np.asarray(self.beyond_rail)
        if beyond.dtype != np.bool_ or beyond.shape != (n,):
            raise InvalidArgumentError("beyond_rail", f"{n} booleans", describe(self.beyond_rail))
        object.__setattr__(self, "beyond_rail", frozen(beyond.copy()))
        for name in ("vmax", "amax"):
            if getattr(self, name) is not None:
                floats(self, name, (home.size,))
        object.__setattr__(self, "approach", as_float(self.approach, "approach", positive=True))
        object.__setattr__(self, "dwell", as_float(self.dwell, "dwell", nonnegative=True))
        if self.law not in ("time-optimal", "cycloid"):
            raise InvalidArgumentError("law", "'time-optimal' or 'cycloid'", repr(self.law))

    @property
    def reachable(self) -> BoolArray:
        """Whether each stop can harvest each fruit, shape ``(N, M)``."""
        out: BoolArray = self.status == Reach.OK
        return out

    @property
    def stops_reaching(self) -> IntArray:
        """How many stops reach each fruit, shape ``(N,)`` (the viewer's colour)."""
        out: IntArray = self.reachable.sum(axis=1).astype(np.int64)
        return out

    def reasons(self) -> Int8Array:
        """Each fruit's verdict over all stops (:class:`Reach`), shape ``(N,)``.

        OK where a stop reaches it; else the furthest any stop got
        (TRANSIT_BLOCKED beats APPROACH_BLOCKED beats LINE_OUT_OF_REACH beats APPROACH_ANGLE beats
        OUT_OF_LIMITS beats OUT_OF_REACH).
        """
        rank = np.zeros(len(Reach), dtype=np.int8)
        for reach, value in _RANK.items():
            rank[reach] = value
        by_rank = np.array(sorted(_RANK, key=_RANK.__getitem__), dtype=np.int8)
        if self.status.shape[1] == 0:
            return np.full(self.status.shape[0], Reach.OUT_OF_REACH, dtype=np.int8)
        out: Int8Array = by_rank[rank[self.status].max(axis=1)]
        return out

    def unreachable(self) -> dict[int, str]:
        """``{fruit index: reason}`` for every fruit no stop can harvest.

        The reason is the :class:`Reach` name in words, with "beyond the rail's
        ends" for an out-of-reach fruit that the rail does not pass.
        """
        out = {}
        for i, code in enumerate(self.reasons()):
            if code == Reach.OK:
                continue
            words = Reach(int(code)).name.lower().replace("_", " ")
            if code == Reach.OUT_OF_REACH and self.beyond_rail[i]:
                words += " (beyond the rail's ends: the rail is shorter than the row)"
            out[i] = words
        return out

    def pair_index(self, fruit: int, stop: int) -> int:
        """The row of ``(fruit, stop)`` in :attr:`pairs`.

        Raises:
            InvalidArgumentError: the stop does not reach the fruit.
        """
        key = fruit * self.stops.size + stop
        flat = self.pairs[:, 0] * self.stops.size + self.pairs[:, 1]
        k = int(np.searchsorted(flat, key))
        if k >= flat.size or flat[k] != key:
            raise InvalidArgumentError("stop", f"a stop that reaches fruit {fruit}", str(stop))
        return k

    def to_numpy(self) -> FloatArray:
        """The cycle times [s], shape ``(N, M)``: ``inf`` where a stop cannot harvest a fruit."""
        return np.array(self.cycle_time)

    def summary(self) -> str:
        """A few lines: sizes, counts per verdict, stops per fruit, cycle times."""
        n, m = self.status.shape
        reasons = self.reasons()
        counts = np.bincount(reasons, minlength=len(Reach))
        lines = [
            f"row reachability: {n} fruit x {m} stops "
            f"(s {self.stops.min():.3f} .. {self.stops.max():.3f} m)"
            if m
            else f"row reachability: {n} fruit x 0 stops",
        ]
        for reach in Reach:
            if counts[reach]:
                lines.append(f"  {reach.name.lower():<18} {counts[reach]:>6} fruit")
        per = self.stops_reaching
        if n:
            lines.append(
                f"  stops per fruit    min {per.min()}, median {np.median(per):g}, max {per.max()}"
            )
        finite = self.cycle_time[np.isfinite(self.cycle_time)]
        if finite.size:
            lines.append(
                f"  cycle time         {finite.min():.2f} .. {finite.max():.2f} s "
                f"(median {np.median(finite):.2f} s over {finite.size} pairs)"
            )
        return "\n".join(lines)

    def __repr__(self) -> str:
        n, m = self.status.shape
        ok = int((self.reasons() == Reach.OK).sum())
        return f"RowReach({n} fruit x {m} stops: {ok} reachable, {n - ok} not)"
