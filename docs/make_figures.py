"""Make the figures of docs/ (``make figures``); needs the ``plot`` extra (matplotlib)."""

from __future__ import annotations

import itertools
import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from make_vision_figures import vision_figure  # docs/, beside this script

import cukekin as ck
from cukekin.app.demo_cycle import demo_waypoints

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


def _crossings(curve: np.ndarray, z: float) -> np.ndarray:
    """Radii where the closed (r, z) curve crosses height z, sorted [m]."""
    r, h = curve[:, 0], curve[:, 1] - z
    k = np.flatnonzero(np.sign(h[:-1]) != np.sign(h[1:]))
    return np.sort(r[k] - h[k] * (r[k + 1] - r[k]) / (h[k + 1] - h[k]))


def workspace_figure() -> Path:
    """Reachable workspace: (r, z) boundary per pitch, and the slice at the target's height."""
    arm = ck.CucumberArm()
    height = 0.670  # [m], the paper's target 1
    fig, (side, top) = plt.subplots(
        1, 2, figsize=(8.0, 5.4), layout="constrained", width_ratios=[0.95, 1.0]
    )
    for pitch_deg, color in ((0, "C0"), (-20, "C1"), (20, "C2")):
        curve = ck.workspace_boundary(arm, pitch=math.radians(pitch_deg), samples=200)
        label = f"boundary, pitch {pitch_deg:+d} deg"
        side.plot(curve[:, 0], curve[:, 1], color=color, label=label)
    side.axhline(height, color="0.5", lw=0.8, ls="--", label="z = 670 mm (the top view)")
    side.plot(math.hypot(0.70, 0.20), height, "k*", ms=10, label="paper's target 1")
    side.set(xlabel="r = sqrt(x^2 + y^2) [m]", ylabel="z [m]", aspect="equal")
    side.set_title("side view: reachable (r, z) per wrist pitch", fontsize=10)
    side.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=2)

    radii = _crossings(ck.workspace_boundary(arm, samples=400), height)
    theta = np.linspace(-math.pi / 2, math.pi / 2, 200)
    inner, outer = radii[0], radii[-1]
    ring = np.concatenate([outer * np.exp(1j * theta), inner * np.exp(-1j * theta)])
    top.fill(ring.real, ring.imag, color="C0", alpha=0.15, lw=0)
    top.plot(
        np.append(ring.real, ring.real[0]),
        np.append(ring.imag, ring.imag[0]),
        color="C0",
        label=f"boundary at z = 670 mm, pitch 0: r = {inner * 1e3:.0f} .. {outer * 1e3:.0f} mm",
    )
    rng = np.random.default_rng(0)
    points = rng.uniform([-0.05, -0.85, height], [0.85, 0.85, height], (3000, 3))
    ok = arm.reachable(points)
    top.scatter(points[ok, 0], points[ok, 1], s=2, color="C2", label="random targets the IK solves")
    top.plot(0.70, 0.20, "k*", ms=10, label="paper's target 1")
    top.set(xlabel="x [m]", ylabel="y [m]", aspect="equal")
    top.set_title("top view at z = 670 mm (waist -90 .. 90 deg)", fontsize=10)
    legend = top.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.12))
    for handle in legend.legend_handles:  # the scatter's dots big enough to see, the star as is
        if hasattr(handle, "set_sizes"):
            handle.set_sizes([12.0])
    for ax in (side, top):
        ax.grid(True, color="0.92")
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
    """Joint angles and velocities of one planned harvest cycle, waypoints marked."""
    arm = ck.CucumberArm()
    vmax, amax = arm.velocity_limit, arm.acceleration_limit  # the arm's own limits
    cycle = ck.plan_cycle(arm, demo_waypoints(), vmax=vmax, amax=amax)
    traj = cycle.trajectory
    fig, (ax, ax2) = plt.subplots(2, 1, figsize=(8.0, 5.6), sharex=True, layout="constrained")
    for j, name in enumerate(arm.joint_names):
        ax.plot(traj.t, np.degrees(traj.q[:, j]), label=name)
        ax2.plot(traj.t, np.degrees(traj.dq[:, j]), label=name)
    ax2.axhline(math.degrees(vmax[0]), color="0.5", lw=0.8, ls="--", label="vmax")
    ax2.axhline(-math.degrees(vmax[0]), color="0.5", lw=0.8, ls="--")
    for k, (when, name) in enumerate(zip(cycle.arrival_times, cycle.names, strict=True)):
        for a in (ax, ax2):
            a.axvline(when, color="0.85", lw=0.8)
        # Names above the plot, every other one raised: "grasp" and "cut" are 0.5 s apart.
        ax.annotate(
            name,
            (when, 1.0),
            xycoords=("data", "axes fraction"),
            xytext=(0, 3 + 11 * (k % 2)),
            textcoords="offset points",
            ha="center",
            va="bottom",
            fontsize=8,
        )
    ax.set(ylabel="joint angle [deg]")
    ax.set_title(
        f"A harvest cycle: cycloidal segments on the 10 ms clock, within vmax "
        f"{math.degrees(vmax[0]):.1f} deg/s and amax {math.degrees(amax[0]):.1f} deg/s$^2$",
        fontsize=10,
        pad=30,
    )
    ax2.set(xlabel="time [s]", ylabel="joint velocity [deg/s]")
    fig.legend(*ax2.get_legend_handles_labels(), loc="outside right center", fontsize=8)
    path = OUT / "harvest_cycle.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def calibration_example() -> Path:
    """Rewrite docs/data/measurements.csv (before the figures that read it)."""
    from make_calibration_example import write_example

    return write_example()


def _calibration_case() -> tuple[ck.CucumberArm, ck.SimulatedArm, ck.Measurements]:
    """The docs' worked example: docs/data/measurements.csv and the arm that made it."""
    from make_calibration_example import OUT as EXAMPLE
    from make_calibration_example import SEED

    arm = ck.CucumberArm()
    return arm, ck.SimulatedArm.perturbed(arm, seed=SEED), ck.read_measurements(EXAMPLE)


def _rms_mm(error: np.ndarray) -> float:
    return float(1e3 * np.sqrt(np.mean(np.sum(error**2, axis=-1))))


def calibration_residuals() -> Path:
    """Residuals of the worked example: nominal, geometric fit, with compliance; held out."""
    arm, real, data = _calibration_case()
    geometric = ck.calibrate(arm, data.q, data.positions)
    compliant = ck.calibrate(arm, data.q, data.positions, compliance=True)
    held = np.random.default_rng(0).uniform(arm.lower, arm.upper, (200, 4))
    exact = real.measure(held, noise=0.0)
    fig, (fit, out) = plt.subplots(1, 2, figsize=(10.0, 4.0), layout="constrained")
    k = np.arange(data.q.shape[0])
    series = (
        ("nominal model, best frame", compliant.residuals_nominal, "C3"),
        ("geometric fit", geometric.residuals, "C1"),
        ("geometric + compliance", compliant.residuals, "C0"),
    )
    for i, (label, residual, color) in enumerate(series):
        size = 1e3 * np.linalg.norm(residual, axis=1)
        fit.bar(
            k + (i - 1) * 0.28,
            size,
            width=0.28,
            color=color,
            label=f"{label}: RMS {_rms_mm(residual):.3g} mm",
        )
    fit.set(
        yscale="log",
        xlabel="measurement",
        ylabel="|measured - model| [mm]",
        title="the 30 measurements of docs/data/measurements.csv",
    )
    fit.legend(fontsize=8)
    bins = np.logspace(-3.5, 1.0, 46)
    for label, result, color in (
        ("geometric fit", geometric, "C1"),
        ("geometric + compliance", compliant, "C0"),
    ):
        error = 1e3 * np.linalg.norm(result.predict(held) - exact, axis=1)
        out.hist(
            error,
            bins=bins,
            color=color,
            alpha=0.7,
            label=f"{label}: RMS {_rms_mm(result.predict(held) - exact):.3g} mm",
        )
    out.set(
        xscale="log",
        xlabel="|predicted - true| [mm]",
        ylabel="poses",
        title="200 held-out poses (noise-free truth)",
    )
    out.legend(fontsize=8)
    for ax in (fit, out):
        ax.grid(True, color="0.9")
    path = OUT / "calibration_residuals.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def calibration_parameters() -> Path:
    """Identified minus true parameters of the worked example, with 2 standard errors."""
    arm, real, data = _calibration_case()
    result = ck.calibrate(arm, data.q, data.positions, compliance=True)
    truth: dict[str, float] = {}
    for i, (link, true) in enumerate(zip(arm.dh.links, real.table.links, strict=True)):
        for name in ("theta", "d", "a", "alpha"):
            truth[f"{name}{i + 1}"] = getattr(true, name) - getattr(link, name)
        truth[f"c{i + 1}"] = float(real.compliance[i])
    groups = (
        ("lengths", "m", lambda p: 1e6, "um"),
        ("angles", "rad", lambda p: 180e3 / math.pi, "millideg"),
        ("compliances", "rad/(N m)", lambda p: 100.0 / truth[p.name], "%"),
    )
    fig, axes = plt.subplots(
        1, 3, figsize=(11.5, 3.8), layout="constrained", width_ratios=[0.8, 1.0, 0.7]
    )
    for ax, (title, unit, factor, shown) in zip(axes, groups, strict=True):
        rows = [p for p in result.parameters if p.identified and p.unit == unit and p.name in truth]
        x = np.arange(len(rows))
        errors = [factor(p) * (p.change - truth[p.name]) for p in rows]
        bars = [2 * factor(p) * p.standard_error for p in rows]
        ax.errorbar(
            x,
            errors,
            yerr=bars,
            fmt="o",
            color="C0",
            capsize=4,
            label="identified - true, +-2 std errors",
        )
        ax.axhline(0.0, color="k", lw=0.8)
        ax.set_xticks(x, [p.name for p in rows])
        ax.set(title=f"{title} [{shown}]", ylabel=f"identified - true [{shown}]")
        ax.grid(True, color="0.9")
    axes[0].legend(fontsize=8)
    fig.suptitle(
        "docs/data/measurements.csv: the identifiable parameters against the simulated truth",
        fontsize=10,
    )
    path = OUT / "calibration_parameters.png"
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def viewer_figures() -> Path:
    """Screenshots of the 3-D viewer in headless Chromium: the live page and the exported one.

    The live page is ``cukekin view``'s (the demo harvest cycle, paused at the
    grasp); the exported page is ``cukekin view --html``'s, opened with the
    network switched off. Needs Chromium (``make browser``).
    """
    import tempfile

    from cukekin.app.cli import main as cli
    from cukekin.app.demo_cycle import demo_scene
    from cukekin.view._browser import Browser, find_chromium

    if find_chromium() is None:
        raise SystemExit("viewer figures need Chromium: make browser")
    sys.path.insert(0, str(OUT.parent.parent))
    from tests.pixels import drawn  # the browser tests' check: arm, plant and fruit are drawn

    arm = ck.CucumberArm()
    vmax, amax = arm.velocity_limit, arm.acceleration_limit
    cycle = ck.plan_cycle(arm, demo_waypoints(), vmax=vmax, amax=amax)
    grasp = float(cycle.arrival_times[cycle.names.index("grasp")])
    with ck.Viewer(arm, demo_scene(), port=0) as viewer:
        viewer.play(cycle.trajectory)
        viewer.show(cycle.trajectory.q[int(np.searchsorted(cycle.trajectory.t, grasp))])
        with Browser(width=1000, height=640) as browser:
            browser.open(viewer.url)
            (OUT / "viewer_live.png").write_bytes(browser.wait_for(drawn, 60.0))
    with tempfile.TemporaryDirectory() as folder:
        page = Path(folder) / "cycle.html"
        cli(["view", "--html", str(page)])
        with Browser(width=1000, height=640, offline=True) as browser:
            browser.open(page.as_uri())
            (OUT / "viewer_page.png").write_bytes(browser.wait_for(drawn, 60.0))
    return OUT / "viewer_live.png"


def time_laws() -> Path:
    """The five-waypoint sweep under three time laws: velocity and acceleration of each joint."""
    sweep = np.array(
        [
            [0.0, 0.8, -1.2, 0.4],
            [0.2, 0.7, -0.9, 0.2],
            [0.4, 0.6, -0.7, 0.1],
            [0.6, 0.5, -0.6, 0.1],
            [0.8, 0.45, -0.5, 0.05],
        ]
    )
    vmax, amax, jmax = 0.5, 1.0, 10.0
    stops = [
        ck.sampled_cycloidal(a, b, float(ck.min_duration(a, b, vmax, amax)))
        for a, b in itertools.pairwise(sweep)
    ]
    t0, pieces = 0.0, []
    for move in stops:
        pieces.append((move.t + t0, move))
        t0 += move.duration
    laws = [
        ("cycloids, at rest at each waypoint", pieces),
        (
            "time-optimal (via_moves)",
            [(m.t, m) for m in [ck.via_moves(sweep, vmax=vmax, amax=amax)]],
        ),
        (
            f"time-optimal, jmax = {jmax:g} rad/s$^3$",
            [(m.t, m) for m in [ck.via_moves(sweep, vmax=vmax, amax=amax, jmax=jmax)]],
        ),
    ]
    fig, axes = plt.subplots(
        2, 3, figsize=(11.0, 5.4), sharex=True, sharey="row", layout="constrained"
    )
    for col, (title, parts) in enumerate(laws):
        total = max(float(t[-1]) for t, _ in parts)
        for j in range(4):
            colour = f"C{j}"
            for k, (t, move) in enumerate(parts):
                label = f"joint{j + 1}" if k == 0 else None
                axes[0, col].plot(t, move.dq[:, j], color=colour, lw=1.2, label=label)
                axes[1, col].plot(t, move.ddq[:, j], color=colour, lw=1.2)
        for row, limit in ((0, vmax), (1, amax)):
            for sign in (1, -1):
                axes[row, col].axhline(sign * limit, color="0.5", lw=0.8, ls="--")
        axes[0, col].set_title(f"{title}: {total:.2f} s", fontsize=9)
        axes[1, col].set_xlabel("time [s]")
    axes[0, 0].set_ylabel("joint velocity [rad/s]")
    axes[1, 0].set_ylabel("joint acceleration [rad/s$^2$]")
    fig.legend(*axes[0, 0].get_legend_handles_labels(), loc="outside right center", fontsize=8)
    fig.suptitle(
        f"Five waypoints, vmax {vmax} rad/s, amax {amax} rad/s$^2$, on the 10 ms clock", fontsize=10
    )
    path = OUT / "time_laws.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


FIGURES = {
    "arm": arm_figure,
    "workspace": workspace_figure,
    "cycloid": cycloid_law,
    "harvest_cycle": harvest_cycle,
    "time_laws": time_laws,
    "demo": demo_figure,
    "calibration_example": calibration_example,
    "calibration_residuals": calibration_residuals,
    "calibration_parameters": calibration_parameters,
    "viewer": viewer_figures,
    "vision": vision_figure,
}


def main(names: list[str]) -> int:
    """Make the named figures (all when none are named)."""
    OUT.mkdir(exist_ok=True)
    for name in names or list(FIGURES):
        print(FIGURES[name]())
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
