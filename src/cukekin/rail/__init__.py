"""The vehicle on its rail: where to stop along a plant row, what to pick there, in what order."""

from ._cover import StopChoice, choose_stops, greedy_bound, harmonic
from ._fruit_csv import MAX_FRUIT_BYTES, FruitFile, read_fruit
from ._generate import rail_row
from ._grasp import GraspCheck, Reach, graspable
from ._order import harvest_order
from ._plan import RowPlan, StopPlan
from ._plan_json import MAX_PLAN_BYTES
from ._rail import Rail
from ._reach import row_reach
from ._row import naive_plan, plan_row
from ._table import RowReach

__all__ = [
    "MAX_FRUIT_BYTES",
    "FruitFile",
    "MAX_PLAN_BYTES",
    "GraspCheck",
    "Rail",
    "Reach",
    "RowPlan",
    "RowReach",
    "StopChoice",
    "StopPlan",
    "choose_stops",
    "graspable",
    "greedy_bound",
    "harmonic",
    "harvest_order",
    "naive_plan",
    "plan_row",
    "read_fruit",
    "rail_row",
    "row_reach",
]
