"""Make the figures of docs/ (``make figures``); needs the ``plot`` extra (matplotlib)."""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import cukekin as ck

OUT = Path(__file__).resolve().parent / "figures"


def harvest_waypoints() -> list[ck.Waypoint]:
    """The harvest cycle the docs and the demo use."""
    home = (0.0, 0.8, -1.2, 0.4)
    return [
        ck.Waypoint("home", q=home),
        ck.Waypoint("pre-grasp", position=(0.60, 0.20, 0.67)),
        ck.Waypoint("grasp", position=(0.70, 0.20, 0.67)),
        ck.Waypoint("cut", position=(0.70, 0.20, 0.67), duration=0.5),
        ck.Waypoint("retreat", position=(0.60, 0.20, 0.67)),
        ck.Waypoint("drop", q=(-1.2, 0.6, -0.9, 0.3)),
        ck.Waypoint("home", q=home),
    ]


def cycloid_law() -> Path:
    """s, s', s'' over the normalised interval (the paper's Figure 4)."""
    tau = np.linspace(0.0, 1.0, 401)
    traj = ck.cycloidal([0.0], [1.0], 1.0, tau)  # delta = 1, T = 1: q = s, dq = s', ddq = s''
    fig, ax = plt.subplots(figsize=(6.4, 3.6), layout="constrained")
    ax.plot(tau, traj.q[:, 0], label=r"$s(\tau)$")
    ax.plot(tau, traj.dq[:, 0], label=r"$s'(\tau)$")
    ax.plot(tau, traj.ddq[:, 0], label=r"$s''(\tau)$")
    ax.axhline(0.0, color="0.6", lw=0.8)
    for x in (0.25, 0.5):
        ax.axvline(x, color="0.8", lw=0.8, ls=":")
    ax.set(
        xlabel=r"normalised time $\tau = (t - t_0)/T$",
        ylabel="value",
        title="Cycloidal motion law: peak $s'=2$ at 1/2, peak $s''=2\\pi$ at 1/4",
    )
    ax.legend()
    path = OUT / "cycloid.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def harvest_cycle() -> Path:
    """Joint angles of one planned harvest cycle, waypoints marked."""
    arm = ck.CucumberArm()
    cycle = ck.plan_cycle(arm, harvest_waypoints(), vmax=0.5, amax=1.0)
    traj = cycle.trajectory
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(7.0, 5.2), sharex=True, layout="constrained")
    for j, name in enumerate(arm.dh.names):
        ax.plot(traj.t, np.degrees(traj.q[:, j]), label=name)
        ax2.plot(traj.t, np.degrees(traj.dq[:, j]), label=name)
    for when, name in zip(cycle.arrival_times, cycle.names, strict=True):
        for a in (ax, ax2):
            a.axvline(when, color="0.85", lw=0.8)
        ax.annotate(name, (when, ax.get_ylim()[1]), rotation=90, va="top", ha="right", fontsize=8)
    ax.set(ylabel="joint angle [deg]")
    ax.set_title(
        "A harvest cycle: cycloidal segments on the 10 ms clock (vmax 0.5 rad/s, amax 1 rad/s$^2$)",
        fontsize=10,
    )
    ax2.set(xlabel="time [s]", ylabel="joint velocity [deg/s]")
    ax.legend(loc="lower left", fontsize=8)
    path = OUT / "harvest_cycle.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


FIGURES = {"cycloid": cycloid_law, "harvest_cycle": harvest_cycle}


def main(names: list[str]) -> int:
    """Make the named figures (all when none are named)."""
    OUT.mkdir(exist_ok=True)
    for name in names or list(FIGURES):
        print(FIGURES[name]())
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
