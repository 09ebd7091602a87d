"""``cukekin demo``: the paper's system end to end, on a virtual CAN bus.

Four simulated joint controllers on python-can's virtual bus; the upper
monitor takes the paper's worked example and five more targets across the
workspace, solves the IK, plans cycloidal moves, streams set-points every
10 ms and collects the angles the joints reached; a table like the paper's
experiment, the paper's own numbers beside it, and a figure. Then the
harvest cycle among the plants of a greenhouse row (:func:`cukekin.plant_row`),
planned around them and checked between its samples, with its clearance.
"""

from __future__ import annotations

import math
import sys
import uuid
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .. import (
    CapsuleObstacle,
    CollisionChecker,
    CucumberArm,
    PlanningFailed,
    UnreachableTarget,
    plan_cycle,
    plant_row,
    pose_error,
)
from .demo_cycle import demo_waypoints, row_waypoints

__all__ = ["DEMO_TARGETS", "PAPER_COMPUTED", "PAPER_MEASURED", "run_demo"]

DEMO_TARGETS = (  # [mm]; the first is the paper's experiment 1
    (700.0, 200.0, 670.0),
    (600.0, -250.0, 800.0),
    (750.0, -150.0, 450.0),
    (500.0, 350.0, 700.0),
    (800.0, 0.0, 300.0),
    (650.0, 50.0, 500.0),
)
PAPER_COMPUTED = (15.95, 55.82, -33.48, -22.34)  # [deg], the paper's IK of target 1
PAPER_MEASURED = (16.38, 54.90, -33.44, -24.43)  # [deg], what its FaroArm measured
SERVO_PRECISION = (0.4, 0.8, 0.3, 0.6)  # [deg], dead bands of the simulated joints


def _row(values: Any, fmt: str = "{:8.2f}") -> str:
    return " ".join(fmt.format(v) for v in values)


def _table_header(joints: Sequence[str]) -> list[str]:
    """Two header lines: what each group of columns is, then each column's name."""
    group = 4 * 9 - 1  # four angle columns of 8 characters and a space
    names = " ".join(f"{j:>8}" for j in joints)
    return [
        f"  {'#':>2} {'target [mm]':^20}  {'commanded angles [deg]':^{group}}  "
        f"{'reached angles [deg]':^{group}}  {'error = reached - commanded [deg]':^{group}}"
        f"  {'sum of |joint':>13}  {'tool position':>13}",
        f"  {'':>2} {'x':>6} {'y':>6} {'z':>6}  {names}  {names}  {names}"
        f"  {'errors| [deg]':>13}  {'error [mm]':>13}",
    ]


def _progress(index: int, total: int) -> Any:
    """A progress line on a terminal; one line per target in a log."""
    tty = sys.stderr.isatty()

    def show(frame: int, frames: int) -> None:
        if tty and (frame % 10 == 0 or frame == frames - 1):
            sys.stderr.write(
                f"\r  streaming target {index}/{total}: set-point {frame + 1}/{frames}"
            )
            sys.stderr.flush()
        elif not tty and frame == frames - 1:
            sys.stderr.write(f"  streamed target {index}/{total}: {frames} set-points\n")

    return show


def run_demo(figure: str | Path | None = "cukekin_demo.png", seed: int = 7) -> int:
    """Run the demo; print the table; write the figure (None: no figure)."""
    from ..canbus import ServoModel, UpperMonitor, open_bus, start_simulated_joints

    arm = CucumberArm()
    channel = f"demo-{uuid.uuid4().hex[:8]}"
    start = np.radians([0.0, 45.0, -60.0, 15.0])
    noise = math.radians(0.05)
    models = [
        ServoModel(lag=0.04, dead_band=math.radians(p), noise_std=noise) for p in SERVO_PRECISION
    ]
    print("cukekin demo: the cucumber-harvesting arm of Zhang et al. (2009), end to end")
    print(
        f"  arm: l1..l4 = {', '.join(f'{v * 1e3:.1f}' for v in arm.lengths)} mm; "
        "joint limits as in the paper"
    )
    print(f"  bus: python-can virtual channel {channel!r}, set-points every 10 ms to 4 simulated")
    print(
        f"       joint controllers (servo dead band {', '.join(map(str, SERVO_PRECISION))} deg, "
        "noise 0.05 deg)"
    )
    nodes = start_simulated_joints(start, models, channel=channel, seed=seed)
    bus = open_bus("virtual", channel)
    results = []
    try:
        with UpperMonitor(bus, arm, vmax=0.6, amax=1.5, settle=0.3) as monitor:
            q = monitor.report_angles()
            print(f"  start angles reported by the joints [deg]: {_row(np.degrees(q))}")
            for k, target in enumerate(DEMO_TARGETS, 1):
                result = monitor.move(np.array(target) * 1e-3, q, _progress(k, len(DEMO_TARGETS)))
                results.append(result)
                q = result.q_reached
            if sys.stderr.isatty():
                sys.stderr.write("\r" + " " * 60 + "\r")
            stats = monitor.stats
    finally:
        bus.shutdown()
        for node in nodes:
            node.stop()

    print()
    for line in _table_header(arm.joint_names):
        print(line)
    for k, r in enumerate(results, 1):
        err = pose_error(arm, r.q_command, r.q_reached)
        print(
            f"  {k:>2} {_row(r.target * 1e3, '{:6.0f}')}  {_row(np.degrees(r.q_command))}  "
            f"{_row(np.degrees(r.q_reached))}  {_row(np.degrees(err.joint))}  "
            f"{math.degrees(float(err.summed)):13.2f}  {float(err.tool_distance) * 1e3:13.1f}"
        )
    paper = pose_error(arm, np.radians(PAPER_COMPUTED), np.radians(PAPER_MEASURED))
    print()
    print("  the paper, target 1 (700, 200, 670) mm:")
    print(
        f"    computed [deg]: {_row(PAPER_COMPUTED)}   cukekin's IK: "
        f"{_row(np.degrees(results[0].q_command))}"
    )
    print(
        f"    measured [deg]: {_row(PAPER_MEASURED)}   error {_row(np.degrees(paper.joint))}, "
        f"sum of |joint errors| {math.degrees(float(paper.summed)):.2f} deg, "
        f"tool position error {float(paper.tool_distance) * 1e3:.1f} mm"
    )
    print("    (the paper prints z = 668 mm; its own angles put the tip at 670 mm: docs/paper.md)")
    periods = np.concatenate([r.stream.intervals for r in results])
    print()
    print(
        f"  streaming: {sum(r.stream.frames_sent for r in results)} set-point frames, period "
        f"{periods.mean() * 1e3:.3f} ms mean, {periods.std() * 1e3:.3f} ms std, worst lateness "
        f"{max(r.stream.max_deviation for r in results) * 1e3:.2f} ms; bus frames not understood: "
        f"{stats.unknown_frames + stats.malformed_frames}"
    )
    _cycle_times(arm)
    _among_the_plants(arm)
    _with_a_camera()
    if figure is not None:
        path = plot_demo(arm, results, Path(figure))
        print(f"  figure: {path}")
    return 0


def _with_a_camera() -> None:
    """The paper's third remedy: a camera on the end-effector closes the loop (cukekin servo)."""
    from ._servo import servo_report

    report = servo_report("pbvs", 3e-3, math.radians(2.0), 2, False)
    print(
        f"  with a camera on the end-effector (simulated, cukekin servo): open loop "
        f"{report['open_loop_error'] * 1e3:.1f} mm off; servoing the last 50 mm, "
        f"{report['final_error'] * 1e3:.2f} mm after {report['servo_cycles']} cycles of 10 ms"
    )


def _cycle_times(arm: CucumberArm) -> None:
    """The harvest cycle's time under the paper's cycloid and the time-optimal law."""
    waypoints = demo_waypoints()
    cycloid = plan_cycle(arm, waypoints, law="cycloid").duration
    fastest = plan_cycle(arm, waypoints, law="time-optimal").duration
    jmax = 10.0 * arm.acceleration_limit
    smooth = plan_cycle(arm, waypoints, law="time-optimal", jmax=jmax).duration
    print()
    print(
        f"  harvest cycle ({len(waypoints)} waypoints, the arm's limits): cycloid {cycloid:.2f} s, "
        f"time-optimal {fastest:.2f} s ({100 * (1 - fastest / cycloid):.0f} % shorter), "
        f"time-optimal with jmax = 10 amax {smooth:.2f} s"
    )


def _among_the_plants(arm: CucumberArm) -> None:
    """Plan the harvest cycle in a plant row around the plants; print its clearance."""
    row = plant_row()
    checker = CollisionChecker(arm, row.scene)
    stem = row.scene["stem0"]
    row_distance = stem.p0[0] if isinstance(stem, CapsuleObstacle) else math.nan
    print()
    print(
        f"  among the plants: a row of {len(row.scene)} obstacles (stems, fruit, wire) at "
        f"{row_distance * 1e3:.0f} mm, arm and gripper checked on coal"
    )
    for name, center in zip(row.fruit_names, row.fruit_centers, strict=True):
        if not arm.ik(center).all_ok:
            continue
        try:
            cycle = plan_cycle(arm, row_waypoints(name, center), checker=checker)
        except (PlanningFailed, UnreachableTarget) as error:
            print(f"    {name} at {_row(center * 1e3, '{:5.0f}')} mm: skipped ({error})")
            continue
        held = checker.without(name)
        report = held.check(cycle.trajectory)
        clearance = held.clearance(cycle.trajectory.q)
        worst = int(np.argmin(clearance))
        _, pair = held.nearest(cycle.trajectory.q[worst])
        print(
            f"    {name} at {_row(center * 1e3, '{:5.0f}')} mm: cycle of {cycle.duration:.2f} s, "
            f"collision-free between samples: {report.ok}; clearance min "
            f"{clearance.min() * 1e3:.1f} mm at t = {cycle.trajectory.t[worst]:.2f} s "
            f"({pair[0]} to {pair[1]}; the grasped fruit left out)"
        )
        return
    print("    no fruit of the row could be harvested")


def plot_demo(arm: CucumberArm, results: Sequence[Any], path: Path) -> Path:
    """Commanded set-points against the angles the joints reported, over the demo."""
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:  # pragma: no cover - plot is an optional extra
        print("  (no figure: install matplotlib, `pip install cukekin[plot]`)")
        return path
    fig, axes = plt.subplots(5, 1, figsize=(8.0, 9.0), sharex=True, layout="constrained")
    offset = 0.0
    starts = []
    for k, r in enumerate(results):
        t = offset + r.stream.send_times
        starts.append(offset)
        commanded = np.degrees(r.trajectory.q[: r.stream.frames_sent])
        reported = np.degrees(r.reported)
        for j in range(4):
            axes[j].plot(t, commanded[:, j], color="C0", label="set-point" if k == 0 else None)
            axes[j].plot(
                t,
                reported[:, j],
                color="C1",
                ls="--",
                label="reported by the joint" if k == 0 else None,
            )
            axes[4].plot(
                t,
                reported[:, j] - commanded[:, j],
                color=f"C{j + 2}",
                lw=1,
                label=arm.dh.names[j] if k == 0 else None,
            )
        offset = t[-1] + 0.3
    for j, ax in enumerate(axes):
        ax.set_ylabel(f"{arm.dh.names[j]} [deg]" if j < 4 else "reported - set-point [deg]")
        for k, start in enumerate(starts):
            ax.axvline(start, color="0.85", lw=0.8)
            if j == 0:
                ax.text(
                    start, 1.02, f"target {k + 1}", transform=ax.get_xaxis_transform(), fontsize=8
                )
    axes[0].legend(loc="lower right", fontsize=8)
    axes[4].legend(loc="lower right", bbox_to_anchor=(1.0, 1.0), fontsize=7, ncol=4)
    axes[-1].set_xlabel("streaming time [s] (targets back to back)")
    fig.suptitle(
        "cukekin demo: set-points streamed over CAN vs the angles the joints reported\n"
        "(the joints lag while moving and settle inside their dead band)",
        fontsize=10,
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
