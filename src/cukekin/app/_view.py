"""``cukekin view``: the demo cycle (or a trajectory file) in the 3-D viewer, live or as a page."""

from __future__ import annotations

import argparse
import json
import os
import stat
import webbrowser
from typing import Any

from .. import CucumberArm, CukekinError, Scene, Trajectory, Viewer, plan_cycle
from ._units import CliError, Units
from .demo_cycle import demo_scene, demo_waypoints

__all__ = ["cmd_view", "load_scene", "load_trajectory", "serve_cycle"]

SCENE_UNITS = {"m": 1.0, "mm": 1e3}  # units per metre
MAX_SCENE_BYTES = 64 * 1024 * 1024  # a larger --scene file is refused
# Scaled from `units` to m (a mesh record's `pose` has its translation scaled too).
_LENGTHS = (
    "p0",
    "p1",
    "points",
    "center",
    "size",
    "lower",
    "upper",
    "offset",
    "radius",
    "vertices",
)


def _scaled(record: Any, scale: float, where: str) -> Any:
    if not isinstance(record, dict):
        raise CliError(f"--scene: {where}: expected an object (a shape record), got {record!r}")
    scaled = {k: (_times(v, scale) if k in _LENGTHS else v) for k, v in record.items()}
    if isinstance(record.get("pose"), list) and scale != 1.0:
        scaled["pose"] = _scaled_pose(record["pose"], scale, where)
    return scaled


def _scaled_pose(pose: list[Any], scale: float, where: str) -> list[Any]:
    """A 4x4 pose (nested or 16 values) with its translation divided by ``scale``."""
    rows = pose if len(pose) == 4 else [pose[4 * r : 4 * r + 4] for r in range(len(pose) // 4)]
    if len(rows) != 4 or not all(isinstance(row, list) and len(row) == 4 for row in rows):
        raise CliError(f"--scene: {where}.pose: expected a 4x4 transform, got {pose!r}")
    return [[*row[:3], _times(row[3], scale)] if r < 3 else row for r, row in enumerate(rows)]


def _times(value: Any, scale: float) -> Any:
    if isinstance(value, list):
        return [_times(v, scale) for v in value]
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        return value / scale
    return value  # left for the viewer to refuse, naming the field


def load_scene(path: str) -> dict[str, Any] | Scene:
    """A scene file: JSON ``{"units": "m" | "mm", "obstacles": [...], "targets": [...]}``.

    Each obstacle is a record the viewer reads by its keys (``p0``/``p1``/
    ``radius``, ``center``/``radius``, ``center``/``size``/``rotation``,
    ``points``/``radius``, ``lower``/``upper``, ``normal``/``offset``,
    ``vertices``/``triangles``/``pose``); lengths in ``units`` (default m).
    A :class:`~cukekin.Scene` file (``"format": "cukekin-scene"``, meshes by
    their files too) is read by :meth:`~cukekin.Scene.load`. A UTF-8
    byte-order mark before the JSON is skipped.
    """
    try:  # without blocking: open() of a FIFO waited for a writer for ever
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC | os.O_NOCTTY)
        with os.fdopen(fd, "rb") as stream:
            if not stat.S_ISREG(os.fstat(stream.fileno()).st_mode):
                raise CliError(f"--scene: {path} is not a regular file (a pipe, device or folder)")
            raw = stream.read(MAX_SCENE_BYTES + 1)
    except OSError as error:
        raise CliError(f"--scene: cannot read {path}: {error.strerror}") from None
    except ValueError as error:  # a NUL in the path
        raise CliError(f"--scene: cannot read {path!r}: {error}") from None
    if len(raw) > MAX_SCENE_BYTES:
        raise CliError(f"--scene: {path} is larger than {MAX_SCENE_BYTES} bytes")
    try:
        data = json.loads(raw.decode("utf-8-sig"))  # -sig: a byte-order mark is skipped
    except RecursionError:
        raise CliError(f"--scene: {path}: JSON nested too deeply to read") from None
    except ValueError as error:  # UnicodeDecodeError and JSONDecodeError too
        raise CliError(f"--scene: {path} is not JSON: {error}") from None
    if not isinstance(data, dict):
        raise CliError(f"--scene: {path}: expected a JSON object with 'obstacles'")
    if data.get("format") == "cukekin-scene":
        try:
            return Scene.load(path)
        except CukekinError as error:
            raise CliError(f"--scene: {error}") from None
    unit = data.get("units", "m")
    if not isinstance(unit, str) or unit not in SCENE_UNITS:
        raise CliError(f"--scene: units: expected 'm' or 'mm', got {unit!r}")
    scale = SCENE_UNITS[unit]
    obstacles = data.get("obstacles", [])
    if not isinstance(obstacles, list):
        raise CliError("--scene: obstacles: expected a list of shape records")
    scene = {"obstacles": [_scaled(r, scale, f"obstacles[{k}]") for k, r in enumerate(obstacles)]}
    if "targets" in data:
        scene["targets"] = _times(data["targets"], scale)
    return scene


def _cycle(arm: CucumberArm) -> Trajectory:
    vmax, amax = arm.velocity_limit, arm.acceleration_limit
    return plan_cycle(arm, demo_waypoints(), vmax=vmax, amax=amax).trajectory


def load_trajectory(path: str, arm: CucumberArm) -> Trajectory:
    """``--trajectory FILE``: a regular file holding one move of the arm's joints."""
    try:
        info = os.stat(path)
    except OSError as error:
        raise CliError(f"--trajectory: cannot read {path}: {error.strerror}") from None
    except ValueError as error:  # a NUL in the path
        raise CliError(f"--trajectory: cannot read {path!r}: {error}") from None
    if not stat.S_ISREG(info.st_mode):  # a FIFO or a device would block or never end
        raise CliError(f"--trajectory: {path} is not a regular file")
    try:
        move = Trajectory.load(path)
    except CukekinError as error:
        raise CliError(f"--trajectory: {error}") from None
    if move.q.ndim != 2 or move.n_joints != arm.n:
        raise CliError(
            f"--trajectory: expected one move of the arm's {arm.n} joints, "
            f"got q of shape {move.q.shape}"
        )
    if move.q.shape[0] == 0:
        raise CliError(f"--trajectory: {path} holds no samples")
    return move


def serve_cycle(
    port: int, open_page: bool, scene_file: str | None, host: str, trajectory: str | None = None
) -> int:
    """Serve the demo harvest cycle (or ``trajectory``), animated in a loop, until Ctrl-C."""
    arm = CucumberArm()
    scene = demo_scene() if scene_file is None else load_scene(scene_file)
    move = _cycle(arm) if trajectory is None else load_trajectory(trajectory, arm)
    with Viewer(arm, scene, port=port, host=host) as viewer:
        viewer.play(move, loop=True)
        print(f"cukekin view: {viewer.url} (Ctrl-C to stop)", flush=True)
        if port and viewer.port != port:
            print(f"  (port {port} was taken: serving on {viewer.port})", flush=True)
        if open_page:
            webbrowser.open(viewer.url)
        viewer.wait()
    return 0


def cmd_view(args: argparse.Namespace, units: Units) -> int:
    """Serve the demo cycle (``--port``, ``--no-open``), or write it as a page (``--html``)."""
    trajectory = getattr(args, "trajectory", None)
    if args.html is None:
        return serve_cycle(args.port, not args.no_open, args.scene, args.host, trajectory)
    arm = CucumberArm()
    scene = demo_scene() if args.scene is None else load_scene(args.scene)
    move = _cycle(arm) if trajectory is None else load_trajectory(trajectory, arm)
    with Viewer(arm, scene, port=0) as viewer:
        try:
            path = viewer.save_html(args.html, move)
        except OSError as error:
            raise CliError(
                f"--html: cannot write {args.html}: {error.strerror}", 1, "ERROR"
            ) from None
        except CukekinError as error:  # a FIFO, a device, a symbolic link
            raise CliError(f"--html: {error}") from None
    print(f"cukekin view: wrote {path} ({path.stat().st_size / 1e6:.1f} MB)")
    return 0
