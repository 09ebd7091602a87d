"""Make the figures of docs/ (``make figures``); needs the ``plot`` extra (matplotlib)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import cukekin as ck
from cukekin.app._demo_cycle import demo_waypoints

OUT = Path(__file__).resolve().parent / "figures"


def joint_points(arm: ck.CucumberArm, q: np.ndarray) -> np.ndarray:
    """Base, joint origins and tool point [m], from the Pinocchio model, (6, 3)."""
    import pinocchio as pin

    data = arm.data()
    pin.framesForwardKinematics(arm.model, data, q)
    points = [np.zeros(3)] + [
        np.array(data.oMi[i].translation) for i in range(1, arm.model.njoints)
    ]
    points.append(np.array(data.oMf[arm.tool_frame_id].translation))
    return np.array(points)


def arm_figure() -> Path:
    """The arm drawn at the paper's experiment-1 configuration, side and top views."""
    arm = ck.CucumberArm()
    q = arm.ik([0.70, 0.20, 0.67]).q
    pts = joint_points(arm, q)
    fig, (side, top) = plt.subplots(1, 2, figsize=(9.0, 4.2), layout="constrained")
    r = np.hypot(pts[:, 0], pts[:, 1])
    side.plot(r, pts[:, 2], "-o", color="C0", lw=3, ms=6)
    side.plot([-0.05, 0.05], [0, 0], color="k", lw=4)
    names = ["base, waist axis", "", "shoulder", "elbow", "wrist", "tool point"]
    for ri, zi, name in zip(r, pts[:, 2], names, strict=True):
        side.annotate(name, (ri, zi), textcoords="offset points", xytext=(6, 6), fontsize=8)
    side.set(
        xlabel="r = sqrt(x^2 + y^2) [m]",
        ylabel="z [m]",
        aspect="equal",
        title="side view, in the arm's plane",
    )
    top.plot(pts[:, 0], pts[:, 1], "-o", color="C0", lw=3, ms=6)
    top.set(xlabel="x [m]", ylabel="y [m]", aspect="equal", title="top view")
    for ax in (side, top):
        ax.grid(True, color="0.9")
    fig.suptitle(
        "q = (15.95, 55.82, -33.48, -22.34) deg: tool at (700, 200, 670) mm, wrist horizontal",
        fontsize=10,
    )
    path = OUT / "arm.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def workspace_figure() -> Path:
    """Reachable workspace: (r, z) boundary per pitch, and the top view."""
    arm = ck.CucumberArm()
    fig, (side, top) = plt.subplots(1, 2, figsize=(11.0, 5.5), layout="constrained")
    for pitch_deg, color in ((0, "C0"), (-20, "C1"), (20, "C2")):
        curve = ck.workspace_boundary(arm, pitch=math.radians(pitch_deg), samples=200)
        side.plot(curve[:, 0], curve[:, 1], color=color, label=f"pitch {pitch_deg:+d} deg")
    side.plot(0.7280, 0.670, "k*", ms=10, label="paper's target 1")
    side.set(
        xlabel="r [m]",
        ylabel="z [m]",
        aspect="equal",
        title="side view: boundary of the reachable (r, z)",
    )
    side.legend(fontsize=8, loc="lower left")
    curve = ck.workspace_boundary(arm, samples=200)
    r_min, r_max = curve[:, 0].min(), curve[:, 0].max()
    theta = np.linspace(-math.pi / 2, math.pi / 2, 200)
    for radius in (r_min, r_max):
        top.plot(radius * np.cos(theta), radius * np.sin(theta), color="C0")
    for t in (-math.pi / 2, math.pi / 2):
        top.plot(
            [r_min * math.cos(t), r_max * math.cos(t)],
            [r_min * math.sin(t), r_max * math.sin(t)],
            color="C0",
        )
    rng = np.random.default_rng(0)
    points = rng.uniform([-0.1, -0.95, 0.67], [0.95, 0.95, 0.67], (4000, 3))
    ok = arm.reachable(points)
    top.scatter(points[ok, 0], points[ok, 1], s=2, color="C2", label="reachable at z = 670 mm")
    top.scatter(points[~ok, 0], points[~ok, 1], s=2, color="0.8", label="not reachable")
    top.set(xlabel="x [m]", ylabel="y [m]", aspect="equal", title="top view: waist -90..90 deg")
    top.legend(fontsize=8, loc="lower left", markerscale=4)
    path = OUT / "workspace.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def demo_figure() -> Path:
    """Run the demo (a minute at most) and keep its figure."""
    from cukekin.app.demo import run_demo

    path = OUT / "demo.png"
    run_demo(path)
    return path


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
    cycle = ck.plan_cycle(arm, demo_waypoints(), vmax=0.5, amax=1.0)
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


FIGURES = {
    "arm": arm_figure,
    "workspace": workspace_figure,
    "cycloid": cycloid_law,
    "harvest_cycle": harvest_cycle,
    "demo": demo_figure,
}


def main(names: list[str]) -> int:
    """Make the named figures (all when none are named)."""
    OUT.mkdir(exist_ok=True)
    for name in names or list(FIGURES):
        print(FIGURES[name]())
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
