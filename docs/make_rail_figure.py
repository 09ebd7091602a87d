"""The rail comparison of docs/rail.md: planned stops against a naive harvester's.

Generated rows of 50 to 500 fruit (:func:`cukekin.rail_row`, seeds 1-3); the
planned harvest (:func:`cukekin.plan_row`, least total time, exact) against the
naive one (:func:`cukekin.naive_plan`: a stop every ``NAIVE_INTERVAL`` m, fruit
in the order of ``s``). Prints the table docs/rail.md shows and writes
docs/figures/rail_comparison.png and docs/figures/rail_row.png (a row's fruit
coloured by the stops that reach them, with the plan's stops).

Usage: python docs/make_rail_figure.py [--quick]
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

import cukekin as ck

SIZES = (50, 100, 200, 500)
SEEDS = (1, 2, 3)
NAIVE_INTERVAL = 0.5  # [m] a stop every half metre, about the reach along the row
SPACING = 0.1  # [m] candidate stops of the planner
OUT = Path(__file__).parent / "figures" / "rail_comparison.png"
ROW_OUT = Path(__file__).parent / "figures" / "rail_row.png"


def draw_row(plt: object) -> None:
    """A 40-fruit row seen from the aisle: fruit coloured by the stops that reach them, the plan."""
    arm = ck.CucumberArm()
    row, rail = ck.rail_row(40, seed=1)
    options = {"scene": row.scene, "names": row.fruit_names}
    table = ck.row_reach(arm, rail, row.fruit_centers, spacing=SPACING, **options)
    plan = ck.plan_row(arm, rail, row.fruit_centers, table=table, **options)
    fig, ax = plt.subplots(figsize=(12, 3.4))  # type: ignore[attr-defined]
    along = rail.project(row.fruit_centers)
    dots = ax.scatter(
        along, row.fruit_centers[:, 2], c=table.stops_reaching, cmap="viridis", s=60, zorder=3
    )
    fig.colorbar(dots, ax=ax, label="candidate stops that reach it")
    for k, stop in enumerate(plan.stops):
        ax.axvline(stop.s, color="tab:orange", lw=1, alpha=0.7)
        picked = list(stop.fruit)
        ax.plot(along[picked], row.fruit_centers[picked, 2], "-", color="tab:orange", lw=1)
        ax.text(stop.s, 0.76, str(k), ha="center", fontsize=7, color="tab:orange")
    ax.set_xlabel("s along the rail [m]")
    ax.set_ylabel("fruit height [m]")
    ax.set_ylim(0.38, 0.79)
    ax.set_title(
        f"rail_row(40, seed=1): {len(plan.stops)} stops (orange, each joining its fruit in "
        f"harvest order), {plan.fruit_per_hour:.0f} fruit/h"
    )
    fig.tight_layout()
    fig.savefig(ROW_OUT, dpi=110)
    print(f"wrote {ROW_OUT}")


def compare(fruit: int, seed: int) -> dict[str, float]:
    """Stops, total time and fruit per hour of both plans on one generated row."""
    arm = ck.CucumberArm()
    row, rail = ck.rail_row(fruit, seed=seed)
    options = {"scene": row.scene, "names": row.fruit_names}
    planned = ck.plan_row(
        arm, rail, row.fruit_centers, spacing=SPACING, objective="time", **options
    )
    naive = ck.naive_plan(arm, rail, row.fruit_centers, interval=NAIVE_INTERVAL, **options)
    return {
        "fruit": float(row.fruit_centers.shape[0]),
        "plan_stops": float(len(planned.stops)),
        "naive_stops": float(len(naive.stops)),
        "plan_time": planned.total_time,
        "naive_time": naive.total_time,
        "plan_picked": float(planned.harvested),
        "naive_picked": float(naive.harvested),
        "plan_fph": planned.fruit_per_hour,
        "naive_fph": naive.fruit_per_hour,
    }


def main() -> None:
    """Run the comparison, print the table, write the figure."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="one seed, the two smallest rows")
    args = parser.parse_args()
    sizes = SIZES[:2] if args.quick else SIZES
    seeds = SEEDS[:1] if args.quick else SEEDS
    rows = {n: [compare(n, s) for s in seeds] for n in sizes}
    print(
        "| fruit | stops (plan / naive) | picked (plan / naive) | total time [s] (plan / naive) "
        "| fruit per hour (plan / naive) |"
    )
    print("|---:|---:|---:|---:|---:|")
    mean = {n: {k: float(np.mean([r[k] for r in rs])) for k in rs[0]} for n, rs in rows.items()}
    for n, m in mean.items():
        print(
            f"| {n} | {m['plan_stops']:.1f} / {m['naive_stops']:.1f} | {m['plan_picked']:.1f} / "
            f"{m['naive_picked']:.1f} | {m['plan_time']:.0f} / {m['naive_time']:.0f} | "
            f"{m['plan_fph']:.0f} / {m['naive_fph']:.0f} |"
        )
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(12, 3.6))
    x = np.array(list(mean))
    for ax, key, label in zip(
        axes, ("stops", "time", "fph"), ("stops", "total time [s]", "fruit per hour"), strict=True
    ):
        ax.plot(x, [mean[n][f"plan_{key}"] for n in x], "o-", label="planned (least time)")
        ax.plot(
            x,
            [mean[n][f"naive_{key}"] for n in x],
            "s--",
            label=f"naive (every {NAIVE_INTERVAL} m)",
        )
        ax.set_xlabel("fruit in the row")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend()
    fig.suptitle(f"Generated rows (cukekin.rail_row), mean of seeds {', '.join(map(str, seeds))}")
    fig.tight_layout()
    OUT.parent.mkdir(exist_ok=True)
    fig.savefig(OUT, dpi=110)
    print(f"wrote {OUT}")
    draw_row(plt)


if __name__ == "__main__":
    main()
