"""The figure of docs/vision.md: the tool's error against the 10 ms cycles, open and closed loop.

Run alone (``python docs/make_vision_figures.py``) or by ``make figures`` (docs/make_figures.py).
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import cukekin as ck
from cukekin.app.demo_cycle import HOME

OUT = Path(__file__).resolve().parent / "figures"


def vision_runs() -> dict[str, tuple[np.ndarray, int]]:
    """Per run: tool error [m] per cycle and the cycle the servo starts at (the CLI's scenario)."""
    arm = ck.CucumberArm()
    home = np.array(HOME)
    runs: dict[str, tuple[np.ndarray, int]] = {}
    for label, error in (
        ("hand-eye model exact", (0.0, 0.0)),
        ("off by 3 mm, 2 deg", (3e-3, math.radians(2.0))),
        ("off by 8 mm, 5 deg", (8e-3, math.radians(5.0))),
    ):
        scenario = ck.paper_scenario(hand_eye_error=error)
        seen = ck.harvest_with_vision(scenario, ck.look_pose(arm), closed_loop=False)
        estimate = seen.fruit_estimate
        if not runs:
            grasp = ck.harvest_with_vision(
                scenario, home, approach=0.0, closed_loop=False, fruit_estimate=estimate
            )
            runs["open loop (the paper's flow)"] = (grasp.tool_error, len(grasp.tool_error))
        for mode in ("pbvs", "ibvs"):
            closed = ck.harvest_with_vision(scenario, home, mode=mode, fruit_estimate=estimate)
            runs[f"{mode.upper()}, {label}"] = (closed.tool_error, len(closed.move_error))
    return runs


def vision_figure() -> Path:
    """docs/figures/vision_error.png: the whole approach, and the servo's cycles on a log scale."""
    runs = vision_runs()
    fig, (whole, close) = plt.subplots(1, 2, figsize=(10.0, 4.2), layout="constrained")
    for k, (label, (error, start)) in enumerate(runs.items()):
        style: dict[str, object] = (
            {"color": "k", "lw": 2.0} if k == 0 else {"color": f"C{(k - 1) // 2}"}
        )
        style["ls"] = "-" if k == 0 or "PBVS" in label else "--"
        whole.plot(np.arange(1, len(error) + 1), error * 1e3, label=label, **style)  # type: ignore[arg-type]
        if k == 0:
            close.axhline(error[-1] * 1e3, label="open loop, where it ends", **style)  # type: ignore[arg-type]
        else:
            close.semilogy(np.arange(len(error) - start), error[start:] * 1e3, **style)  # type: ignore[arg-type]
    for ax in (whole, close):
        ax.axhline(1.0, color="grey", lw=0.8, ls=":")
        ax.set(ylabel="tool distance to the fruit [mm]")
        ax.grid(alpha=0.3)
    whole.set(
        xlabel="cycle from home (10 ms each)",
        title="home to fruit: open loop, or 50 mm short then servo",
    )
    close.set(xlabel="servo cycle (10 ms each)", title="the servo, from 50 mm short (1 mm dotted)")
    close.set_yscale("log")
    close.set_ylim(0.05, 100)
    whole.legend(fontsize=7)
    close.legend(fontsize=7, loc="upper right")
    path = OUT / "vision_error.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


if __name__ == "__main__":
    OUT.mkdir(exist_ok=True)
    print(vision_figure())
    sys.exit(0)
