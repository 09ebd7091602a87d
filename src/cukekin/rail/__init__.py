"""The vehicle on its rail: where to stop along a plant row, what to pick there, in what order."""

from ._cover import StopChoice, choose_stops, greedy_bound, harmonic
from ._fruit_csv import MAX_FRUIT_BYTES, FruitFile, read_fruit
from ._generate import rail_row
from ._grasp import GraspCheck, Reach, graspable
from ._order import harvest_order
from ._plan import RowPlan, StopPlan
from ._plan_check import StopCollision
from ._plan_json import MAX_PLAN_BYTES
from ._rail import Rail
from ._reach import PARK, park, row_reach
from ._row import naive_plan, plan_row
from ._table import RowReach

__all__ = [
    "FruitFile",
    "GraspCheck",
    "MAX_FRUIT_BYTES",
    "MAX_PLAN_BYTES",
    "PARK",
    "Rail",
    "Reach",
    "RowPlan",
    "RowReach",
    "StopChoice",
    "StopCollision",
    "StopPlan",
    "choose_stops",
    "graspable",
    "greedy_bound",
    "harmonic",
    "harvest_order",
    "naive_plan",
    "park",
    "plan_row",
    "rail_row",
    "read_fruit",
    "row_reach",
]
