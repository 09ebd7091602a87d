"""``cukekin row``: where the vehicle stops along a plant row, what it picks there, in order."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from .. import Rail, RowPlan, Scene, plan_row, read_fruit
from ._common import dump, make_arm
from ._units import CliError, Units, number

__all__ = ["cmd_row"]


def _rail(values: list[float], units: Units) -> Rail:
    if len(values) < 6 or len(values) % 3:
        raise CliError(
            f"argument --rail: expected X Y Z of two or more points, got {len(values)} numbers"
        )
    points = np.array(values, dtype=np.float64).reshape(-1, 3) / units.metre
    return Rail(points)


def cmd_row(args: argparse.Namespace, units: Units) -> int:
    """Plan the row, print the plan and write it (JSON); exit 1 if a fruit cannot be picked."""
    arm = make_arm(args, units)
    read = read_fruit(args.fruit, unit="m" if units.si else "mm")
    fruit, names, directions = read.positions, read.names, read.directions
    rail = _rail(args.rail, units)
    scene = Scene.load(args.scene) if args.scene else None
    if scene is None and any(names):
        raise CliError("FRUIT names fruit obstacles but no --scene was given")
    if args.check and scene is None:  # before the planning, which can take a while
        raise CliError("--check needs a --scene to check against")
    options: dict[str, Any] = {
        "scene": scene,
        "names": names if scene is not None else None,
        "directions": directions,
        "spacing": args.spacing / units.metre,
        "approach": args.approach / units.metre,
        "margin": args.margin / units.metre,
        "law": args.law,
    }
    plan = plan_row(
        arm,
        rail,
        fruit,
        objective=args.objective,
        method=args.method,
        speed=args.speed / units.metre,
        stop_time=args.stop_time,
        **options,
    )
    plan.save(args.output)
    collisions = plan.check(scene) if args.check and scene is not None else ()
    if args.json:
        document = _document(plan, units, args.output)
        document["collisions"] = [
            {"stop": c.stop, "time": c.time, "pair": list(c.pair)} for c in collisions
        ]
        if collisions:
            document["status"] = "COLLISION"
        dump(document)
    else:
        _print(plan, units, args.output)
        for c in collisions:
            print(
                f"collision: stop {c.stop} at {number(c.time, 4)} s: {c.pair[0]} meets {c.pair[1]}"
            )
        if args.check and not collisions:
            print("checked: every stop's cycle is free of the scene at every 10 ms sample")
    return 1 if plan.unreachable or collisions else 0


def _document(plan: RowPlan, units: Units, output: str) -> dict[str, Any]:
    return {
        "status": "OK" if not plan.unreachable else "UNREACHABLE",
        "stops": [
            {"s": stop.s * units.metre, "fruit": list(stop.fruit), "cycle_time": stop.cycle_time}
            for stop in plan.stops
        ],
        "unreachable": {str(i): why for i, why in plan.unreachable.items()},
        "total_time": plan.total_time,
        "fruit_per_hour": plan.fruit_per_hour,
        "units": {"s": units.length, "time": "s"},
        "output": output,
    }


def _print(plan: RowPlan, units: Units, output: str) -> None:
    print(
        f"{len(plan.stops)} stops, {plan.harvested} of {plan.fruit.shape[0]} fruit, "
        f"{number(plan.total_time, 4)} s in all ({plan.method}), "
        f"{number(plan.fruit_per_hour, 4)} fruit/h"
    )
    print(f"stop,s [{units.length}],fruit,cycle [s],order")
    for k, stop in enumerate(plan.stops):
        order = " ".join(str(i) for i in stop.fruit)
        print(
            f"{k},{number(stop.s * units.metre)},{len(stop.fruit)},"
            f"{number(stop.cycle_time, 4)},{order}"
        )
    for i, why in plan.unreachable.items():
        label = f" ({plan.names[i]})" if plan.names[i] else ""
        print(f"unreachable: fruit {i}{label}: {why}")
    print(f"plan written to {output}")
