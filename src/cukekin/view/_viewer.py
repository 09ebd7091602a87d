"""A 3-D viewer of an arm, its scene and its motions, served to a browser by viser.

The arm's visual geometry (:mod:`._arm_geometry`), the scene's obstacles and
targets (:mod:`._shapes`), the tool frame and the tool's path are viser scene
nodes; :meth:`Viewer.play` moves the arm's nodes along a trajectory from a
thread of its own, with a time slider, play/pause, speed and loop in the page's
panel. :meth:`Viewer.save_html` records the same scene and animation into one
self-contained HTML page (viser's embedded client: no network fetches).
"""

from __future__ import annotations

import contextlib
import io
import ipaddress
import math
import os
import socket
import stat
import tempfile
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._errors import InvalidArgumentError, MissingDependency, ShapeError
from .._typing import FloatArray
from .._validate import as_float, as_int, describe
from ..collision import CollisionChecker, EndEffector
from ..collision._geometry import default_end_effector
from ..model._arm import Arm
from ..motion._trajectory import Trajectory
from ._arm_geometry import ARM_COLOR, ArmGeometry
from ._camera import CAMERA_NODE, add_camera_frustum, image_error_segments
from ._nodes import PATH_COLOR, add_scene, frame_camera, legend_html, legend_rows, wxyz
from ._origin import guard_origin
from ._page import frame_ticked
from ._row import RowDrawing, add_row, plan_drawing, reach_drawing
from ._shapes import read_scene

__all__ = ["Viewer"]

FRAME_RATE = 30.0  # [1/s] of the playback thread
SPEED_MIN, SPEED_MAX = 0.01, 100.0  # the panel's playback speeds [x real time]
EXPORT_RATE = 20.0  # [1/s] of an exported animation (each frame costs the page's size and time)


def _viser() -> Any:
    try:
        import viser
    except ImportError:
        raise MissingDependency("viser", "view") from None
    return viser


class Viewer:
    """A live 3-D view of an arm and its scene, in a browser.

    ``Viewer(arm, scene)`` starts a viser server at ``http://host:port`` (the
    next free port when ``port`` is taken; :attr:`url` says which) and draws
    the arm at the middle of its joint range, the obstacles (docs/viewer.md
    lists the shapes a scene may hold), the targets, the
    tool frame and, once :meth:`play` has a trajectory, the tool's path. The
    camera starts framing the arm and the scene. Use it as a context manager,
    or call :meth:`close`.

    Args:
        arm: The arm to draw.
        scene: None, an obstacle (:class:`~cukekin.KeepOutBox`,
            :class:`~cukekin.KeepOutHalfSpace`, or any object or mapping with
            the attributes of a capsule, sphere, box or point cloud), a
            sequence of them, or an object with an ``obstacles`` iterable and
            optionally ``targets``.
        targets: Target points in the base frame [m], shape ``(K, 3)`` or
            ``(3,)``, or None.
        port: TCP port, 1..65535, or 0 for any free one.
        host: Address to listen on (the default, loopback only, is what an
            SSH port forward reaches; ``"0.0.0.0"`` opens it to the network):
            an IP address or ``"localhost"``, refused at once otherwise (a
            name such as ``999.1.1.1`` would wait on DNS). On a loopback
            address the page's websocket is refused to any other web page
            (a cross-origin ``Origin``, or a ``Host`` that is not loopback:
            DNS rebinding); an address open to the network takes any page.
        mesh_dirs: Folders where the URDF's ``package://`` meshes are found
            (each the parent of a package folder). A URDF whose meshes are
            not found is drawn as a skeleton, with a warning.
        checker: A :class:`~cukekin.CollisionChecker` of ``arm``, or None:
            its end-effector is drawn on the tool frame (and, without a
            ``scene``, its scene), so the page shows every shape the checker
            checks.
        end_effector: The :class:`~cukekin.EndEffector` to draw without a
            checker; None for the one a checker of this arm takes by default
            (the paper's gripper and cutter on the cucumber arm and on an arm
            locked from it, none on another arm: a UR5 is drawn without a
            cucumber gripper unless one is given).

    Raises:
        MissingDependency: viser is not installed (``pip install cukekin[view]``).
        InvalidArgumentError: not an Arm, a bad port or host, or an obstacle that
            cannot be drawn (the message names its place in ``scene``); a
            checker of another arm, or both a checker and an end_effector.

    Warns:
        UserWarning: the arm's URDF names meshes that were not found.
    """

    def __init__(
        self,
        arm: Arm,
        scene: Any = None,
        *,
        targets: Any = None,
        port: int = 8080,
        host: str = "127.0.0.1",
        mesh_dirs: Sequence[str | os.PathLike[str]] = (),
        checker: CollisionChecker | None = None,
        end_effector: EndEffector | None = None,
    ) -> None:
        if not isinstance(arm, Arm):
            raise InvalidArgumentError("arm", "an Arm", describe(arm))
        end_effector = _end_effector(arm, checker, end_effector)
        if checker is not None and scene is None:
            scene = checker.scene
        port = as_int(port, "port", minimum=0, maximum=65535)
        host = _host(host)
        shapes, target_points = read_scene(scene, targets)
        viser = _viser()
        self._arm = arm
        if isinstance(mesh_dirs, (str, os.PathLike)):
            mesh_dirs = [mesh_dirs]
        self._geometry = ArmGeometry(arm, mesh_dirs, end_effector)
        self._lock = threading.RLock()
        self._trajectory: Trajectory | None = None
        self._time = 0.0
        self._playing = False
        self._speed = 1.0
        self._loop = False
        self._errors: list[str] = []  # what the playback thread survived (the last 10)
        self._closed = False
        with contextlib.redirect_stdout(io.StringIO()):  # viser's banner: we print our own
            self._server = viser.ViserServer(host=host, port=port, verbose=False)
        guard_origin(self._server, open_to_all=not _is_loopback(host))
        self._server.scene.set_up_direction("+z")
        # Shadows cost most of a frame in software WebGL (a browser without a GPU, over SSH).
        self._server.scene.configure_default_lights(cast_shadow=False)
        self._server.scene.configure_environment_map(None)  # its filtering takes seconds there
        self._server.scene.add_light_hemisphere(
            "/light",
            sky_color=(255, 255, 255),
            ground_color=(110, 110, 110),
            intensity=1.6,
            position=(0.0, 0.0, 1.0),
        )
        self._server.gui.configure_theme(show_share_button=False)  # sharing needs the internet
        self._scene_points = add_scene(self._server, shapes, target_points)
        self._legend_rows = legend_rows(
            shapes, len(target_points), ARM_COLOR, end_effector is not None
        )
        self._legend = legend_html(self._legend_rows)
        self._parts = [
            self._server.scene.add_mesh_simple(
                f"/arm/{k}_{part.name}",
                part.vertices,
                part.faces,
                color=part.color,
                cast_shadow=False,
                receive_shadow=False,
            )
            for k, part in enumerate(self._geometry.parts)
        ]
        self._tool = self._server.scene.add_frame(
            "/tool", axes_length=0.08, axes_radius=0.005, origin_radius=0.01
        )
        self._path: Any = None
        self._row: list[Any] = []  # the rail row's nodes (show_reach, show_row_plan)
        self._row_drawing: RowDrawing | None = None
        self._camera: tuple[Any, float] | None = None  # the frustum's handle and its scale
        self._posed: dict[int, FloatArray] = {}
        self._q = np.clip(np.zeros(arm.n), arm.lower, arm.upper)
        finite = np.isfinite(arm.lower) & np.isfinite(arm.upper)
        self._q[finite] = ((arm.lower + arm.upper) / 2.0)[finite]
        self._draw(self._q)
        self._gui()
        frame_camera(self._server, self._arm_points(self._q[None, :]))
        self._thread = self._start_thread()

    def _start_thread(self) -> threading.Thread:
        thread = threading.Thread(target=self._run, name="cukekin-viewer", daemon=True)
        thread.start()
        return thread

    # --- the scene -------------------------------------------------------------------------

    def _arm_points(self, q: FloatArray) -> FloatArray:
        points = [self._scene_points]
        for row in q:
            for part, pose in zip(self._geometry.parts, self._geometry.poses(row), strict=True):
                points.append(part.vertices[:: max(1, len(part.vertices) // 16)] @ pose[:3, :3].T)
                points[-1] = points[-1] + pose[:3, 3]
        return np.concatenate(points)

    def _draw(self, q: FloatArray) -> None:
        poses = [*self._geometry.poses(q), self._geometry.tool(q)]
        with self._server.atomic():
            for k, (handle, pose) in enumerate(zip([*self._parts, self._tool], poses, strict=True)):
                if k in self._posed and np.array_equal(self._posed[k], pose):
                    continue  # a part that did not move (the base) sends nothing
                self._posed[k] = pose
                handle.position = pose[:3, 3]
                handle.wxyz = wxyz(pose[:3, :3])

    # --- the panel and the playback thread ------------------------------------------------

    def _gui(self) -> None:
        gui = self._server.gui
        self._slider = gui.add_slider(
            "time [s]", min=0.0, max=1.0, step=0.01, initial_value=0.0, disabled=True
        )
        self._button = gui.add_button("Play", disabled=True)
        self._speed_box = gui.add_number(
            "speed [x real time]", initial_value=1.0, min=SPEED_MIN, max=SPEED_MAX
        )
        self._loop_box = gui.add_checkbox("loop", initial_value=False)
        # The time with its unit (a slider's own box shows a bare number): written, not read.
        self._clock = gui.add_markdown(self._clock_text())
        with gui.add_folder("legend"):
            self._legend_box = gui.add_html(self._legend)

        self._slider.on_update(self._on_slider)
        self._button.on_click(self._on_button)
        self._speed_box.on_update(self._on_speed)
        self._loop_box.on_update(self._on_loop)

    # A page may send any value (NaN, 1e308, a string cast to True) and any property (min,
    # max, disabled) of any control: the server holds the truth and writes it back.

    def _enforce_slider(self) -> None:
        top = max(self._trajectory.duration, 1e-3) if self._trajectory is not None else 1.0
        props = {"min": 0.0, "max": top, "disabled": self._trajectory is None}
        for name, value in props.items():
            if getattr(self._slider, name) != value:
                setattr(self._slider, name, value)

    def _on_slider(self, _: Any) -> None:
        with self._lock:
            self._enforce_slider()
            value = _number(self._slider.value)
            if self._trajectory is None or value is None:
                self._slider.value = min(self._time, self._slider.max)
                return
            value = min(max(value, 0.0), float(self._slider.max))
            if value != self._slider.value:
                self._slider.value = value
            if abs(value - self._time) > 1e-6:
                self._time = value  # the user scrubs
                self._draw(self._sample(self._time))
                self._show_clock()

    def _on_button(self, _: Any) -> None:
        with self._lock:
            if self._trajectory is None:
                self._button.disabled = True
                return
            if not self._playing and self._time >= self._trajectory.duration:
                self._time = 0.0
            self._set_playing(not self._playing)

    def _on_speed(self, _: Any) -> None:
        with self._lock:
            for name, bound in (("min", SPEED_MIN), ("max", SPEED_MAX)):
                if getattr(self._speed_box, name) != bound:
                    setattr(self._speed_box, name, bound)
            value = _number(self._speed_box.value)
            if value is None:  # NaN, inf or not a number: the speed stays
                self._speed_box.value = self._speed
                return
            self._speed = min(max(value, SPEED_MIN), SPEED_MAX)
            if self._speed != self._speed_box.value:
                self._speed_box.value = self._speed

    def _on_loop(self, _: Any) -> None:
        with self._lock:
            value = self._loop_box.value
            if not isinstance(value, bool):
                self._loop_box.value = bool(self._loop)
            else:
                self._loop = value

    def _clock_text(self) -> str:
        total = 0.0 if self._trajectory is None else self._trajectory.duration
        return f"t = {self._time:.2f} s of {total:.2f} s"

    def _show_clock(self) -> None:
        text = self._clock_text()
        if self._clock.content != text:
            self._clock.content = text

    def _set_playing(self, playing: bool) -> None:
        self._playing = playing
        self._button.label = "Pause" if playing else "Play"

    def _sample(self, t: float) -> FloatArray:
        """The trajectory's configuration at time ``t`` [s], linear between samples."""
        assert self._trajectory is not None
        times, q = self._trajectory.t, self._trajectory.q
        t = min(max(t + float(times[0]), float(times[0])), float(times[-1]))
        k = int(np.clip(np.searchsorted(times, t) - 1, 0, len(times) - 2)) if len(times) > 1 else 0
        if len(times) == 1:
            return np.asarray(q[0])
        span = float(times[k + 1] - times[k])
        w = (t - float(times[k])) / span if span > 0.0 else 0.0
        return np.asarray(q[k] + min(max(w, 0.0), 1.0) * (q[k + 1] - q[k]))

    def _run(self) -> None:
        last = time.monotonic()
        while not self._closed:
            time.sleep(1.0 / FRAME_RATE)
            now = time.monotonic()
            try:
                self._tick(now - last)
            except Exception as error:
                # Whatever a page sent, playback stops and the thread goes on.
                self._playing = False
                self._errors.append(repr(error))
                del self._errors[:-10]
            last = now

    def _tick(self, elapsed: float) -> None:
        with self._lock:
            if self._closed or not self._playing or self._trajectory is None:
                return
            duration = self._trajectory.duration
            step = elapsed * self._speed
            if not math.isfinite(step) or step < 0.0:  # never: the callbacks clamp the speed
                step = 0.0
            self._time += step
            if not math.isfinite(self._time):
                self._time = 0.0
            if self._time >= duration:
                if self._loop and duration > 0.0:
                    self._time %= duration
                else:
                    self._time = duration
                    self._set_playing(False)
            self._draw(self._sample(self._time))
            self._slider.value = min(self._time, self._slider.max)
            self._show_clock()

    # --- the public face ------------------------------------------------------------------

    @property
    def port(self) -> int:
        """The TCP port the page is served on."""
        return int(self._server.get_port())

    @property
    def url(self) -> str:
        """The page's address, e.g. ``http://127.0.0.1:8080`` (``http://[::1]:8080`` for IPv6)."""
        host = self._server.get_host()
        host = {"0.0.0.0": "127.0.0.1", "::": "::1"}.get(host, host)
        return f"http://{f'[{host}]' if ':' in host else host}:{self.port}"

    def show(self, q: Any) -> None:
        """Draw the arm at one configuration (pauses any playback).

        Args:
            q: Joint values [rad], shape ``(n,)``.

        Raises:
            ShapeError: not ``n`` values.
            NonFiniteError: a value is NaN or infinite.
        """
        values = self._arm.check_q(q)
        if values.shape != (self._arm.n,):
            raise ShapeError("q", f"shape ({self._arm.n},)", f"shape {values.shape}")
        with self._lock:
            if self._trajectory is not None:
                self._set_playing(False)
            self._q = values.copy()
            self._draw(values)

    def add_camera(
        self, transform_camera_to_tool: Any, *, fov: float, aspect: float, scale: float = 0.06
    ) -> None:
        """Draw a camera's frustum on the tool; it moves with the arm.

        Args:
            transform_camera_to_tool: The hand-eye transform, ``(4, 4)`` (e.g. a
                ``cukekin.MountedCamera``'s).
            fov: Vertical field of view [rad] (``PinholeCamera.field_of_view[1]``).
            aspect: Image width over height (``PinholeCamera.aspect``).
            scale: Depth at which the image plane is drawn [m].

        Raises:
            InvalidArgumentError: not a rigid transform, or a field of view,
                aspect or scale out of range.
        """
        with self._lock:
            handle = add_camera_frustum(self._server, transform_camera_to_tool, fov, aspect, scale)
            self._camera = (handle, float(scale))

    def show_image_error(self, seen: Any, goal: Any) -> None:
        """Draw the servo's image error in the frustum: rays to the fruit and to the goal.

        Args:
            seen: The fruit in the camera frame [m], 3 values (red).
            goal: Where the servo's goal wants it, in the camera frame [m] (green).

        Raises:
            InvalidArgumentError: no camera added yet, or a point not in front of it.
        """
        with self._lock:
            if self._camera is None:
                raise InvalidArgumentError("seen", "a camera added first (add_camera)", "none")
            points, colors = image_error_segments(seen, goal, self._camera[1])
            self._server.scene.add_line_segments(
                f"{CAMERA_NODE}/image_error", points, colors, thickness=0.002
            )

    def _check_trajectory(self, trajectory: Any) -> Trajectory:
        if not isinstance(trajectory, Trajectory):
            raise InvalidArgumentError("trajectory", "a Trajectory", describe(trajectory))
        if trajectory.q.ndim != 2:
            raise ShapeError(
                "trajectory",
                "one move, q of shape (N, n) (play q[b] of a batch)",
                f"q of shape {trajectory.q.shape}",
            )
        if trajectory.n_joints != self._arm.n:
            raise InvalidArgumentError(
                "trajectory", f"a trajectory of {self._arm.n} joints", f"{trajectory.n_joints}"
            )
        return trajectory

    def _set_trajectory(self, trajectory: Trajectory) -> None:
        path = np.asarray(self._arm.fk(trajectory.q))[:, :3, 3]
        segments = np.stack([path[:-1], path[1:]], axis=1) if len(path) > 1 else None
        if self._path is not None:
            self._path.remove()
            self._path = None
        if segments is not None:
            self._path = self._server.scene.add_line_segments(
                "/tool_path",
                segments,
                colors=PATH_COLOR,
                thickness=3.0,
                thickness_units="screen",
            )
        self._trajectory = trajectory
        self._slider.max = max(trajectory.duration, 1e-3)
        self._slider.step = max(trajectory.duration / 1000.0, 1e-3)
        self._slider.disabled = False
        self._button.disabled = False
        stride = max(1, len(trajectory.q) // 50)
        frame_camera(self._server, self._arm_points(trajectory.q[::stride]), clients=True)

    def play(self, trajectory: Trajectory, speed: float = 1.0, loop: bool = False) -> None:
        """Play a trajectory from its start; returns at once (the viewer's thread plays it).

        The panel's slider scrubs it and its button pauses and resumes; the
        tool's path is drawn in blue.

        Args:
            trajectory: One move or cycle, ``q`` of shape ``(N, n)``.
            speed: Playback speed, > 0 (1: real time), held to [0.01, 100].
            loop: Whether to start again at the end.

        Raises:
            InvalidArgumentError: not a Trajectory of the arm's joint count, or
                a speed that is not > 0.
            ShapeError: a batch of moves (play one: ``q[b]``).
        """
        trajectory = self._check_trajectory(trajectory)
        speed = as_float(speed, "speed", positive=True)
        if not isinstance(loop, bool):
            raise InvalidArgumentError("loop", "a bool", describe(loop))
        with self._lock:
            if not self._closed and not self._thread.is_alive():  # never, but play() revives it
                self._thread = self._start_thread()
            self._set_trajectory(trajectory)
            self._speed = min(max(speed, SPEED_MIN), SPEED_MAX)
            self._speed_box.value = self._speed
            self._loop = loop
            self._loop_box.value = loop
            self._time = 0.0
            self._slider.value = 0.0
            self._draw(self._sample(0.0))
            self._show_clock()
            self._set_playing(True)

    def show_reach(
        self, table: Any, rail: Any, *, s: float | None = None, scene: Any = None
    ) -> None:
        """Draw a row's reachability: the fruit coloured by how many stops reach them.

        The rail is a grey polyline with the candidate stops on it; each fruit
        is a sphere from orange (one stop reaches it) to blue (the most stops
        of the row), magenta where no stop does; the legend lists the counts.
        Everything is drawn in the arm's base frame at stop ``s``, so the arm
        stands where the vehicle would put it. A later call replaces the row.

        Args:
            table: A :class:`~cukekin.RowReach` (read by its ``fruit``,
                ``stops`` and ``stops_reaching``).
            rail: The table's :class:`~cukekin.Rail`.
            s: Where the arm stands on the rail [m]; None: the middle candidate stop.
            scene: The plant's obstacles in the greenhouse frame (the ``scene``
                given to :func:`~cukekin.row_reach`; any the viewer's own
                ``scene`` takes), or None.

        Raises:
            InvalidArgumentError: not a table or a rail, an empty table, stops
                off the rail, or an ``s`` outside the rail's limits.
            NonFiniteError: ``s`` is NaN or infinite.
        """
        self._show_row(reach_drawing(table, rail, s, scene))

    def show_row_plan(
        self,
        plan: Any,
        *,
        stop: int = 0,
        scene: Any = None,
        play: bool = False,
        speed: float = 1.0,
    ) -> None:
        """Draw a row's plan: the rail, its stops, each stop's fruit in the stop's colour.

        Fruit that no stop picks are magenta; the legend lists the stops. The
        arm stands at stop ``stop`` (everything is drawn in its base frame
        there) and, with ``play``, plays that stop's cycle. A later call
        replaces the row.

        Args:
            plan: A :class:`~cukekin.RowPlan` (read by its ``rail``, ``fruit``
                and ``stops``; ``trajectory(k)`` to play).
            stop: The stop the arm stands at, an index into ``plan.stops``.
            scene: The plant's obstacles in the greenhouse frame, or None.
            play: Whether to play that stop's cycle (a plan with its arm).
            speed: The playback speed, > 0 (see :meth:`play`).

        Raises:
            InvalidArgumentError: not a plan, a plan without stops, a bad
                ``stop``, ``play`` or ``speed``, or ``play`` with a plan that has
                no arm or whose cycle is not of this viewer's arm; nothing is drawn.
        """
        if not isinstance(play, bool):
            raise InvalidArgumentError("play", "a bool", describe(play))
        speed = as_float(speed, "speed", positive=True)
        drawing = plan_drawing(plan, stop, scene)
        if play and not callable(getattr(plan, "trajectory", None)):
            raise InvalidArgumentError("plan", "a RowPlan (trajectory(k) to play)", describe(plan))
        cycle = self._check_trajectory(plan.trajectory(int(stop))) if play else None
        self._show_row(drawing)
        if cycle is not None:
            self.play(cycle, speed=speed)

    def _show_row(self, drawing: RowDrawing) -> None:
        with self._lock:
            for handle in self._row:
                handle.remove()
            self._row = add_row(self._server, drawing)
            self._row_drawing = drawing
            self._legend = legend_html([*self._legend_rows, *drawing.legend])
            self._legend_box.content = self._legend
            arm = self._arm_points(self._q[None, :])
            points = np.concatenate([drawing.rail, drawing.fruit, arm])
            frame_camera(self._server, points, clients=True)

    @property
    def playing(self) -> bool:
        """Whether a trajectory is playing."""
        return self._playing

    @property
    def time(self) -> float:
        """The playback time [s] from the trajectory's start (0 without one)."""
        return self._time

    def save_html(self, path: str | Path, trajectory: Trajectory | None = None) -> Path:
        """Write a self-contained HTML page of the scene: it draws offline, from the file alone.

        With a trajectory, the page plays it (looping, with its own slider,
        play/pause and speed), recorded at 20 frames per second. Its player
        ticks once per animation frame (:mod:`._page`), so the page also runs
        under a headless browser's virtual time (``--virtual-time-budget``).

        Args:
            path: The file to write.
            trajectory: One move or cycle to animate, or None for the scene as it is.

        Returns:
            The path written.

        The page is written to a temporary file in the same folder and renamed
        onto ``path`` once complete, so a reader never sees half a page and an
        interrupted export leaves the old file as it was.

        Raises:
            InvalidArgumentError: not a Trajectory of the arm's joint count; a
                ``path`` that exists and is not a regular file (a FIFO, a
                device, a folder, a symbolic link: its target is never written).
            ShapeError: a batch of moves.
            OSError: the file cannot be written.
        """
        if trajectory is not None:
            trajectory = self._check_trajectory(trajectory)
        target = Path(path)
        with _AtomicFile(target) as file, self._lock:  # unwritable or not a file: fails first
            was_playing = self._playing
            self._playing = False
            try:
                if trajectory is not None:
                    self._set_trajectory(trajectory)
                    self._draw(self._sample(0.0))
                serializer = self._server.get_scene_serializer()
                if trajectory is not None:
                    frames = max(1, math.ceil(trajectory.duration * EXPORT_RATE))
                    for k in range(frames + 1):
                        self._draw(self._sample(min(k / EXPORT_RATE, trajectory.duration)))
                        serializer.insert_sleep(1.0 / EXPORT_RATE)
                file.write(frame_ticked(serializer.as_html()))
            finally:
                self._playing = was_playing and trajectory is None
        return target

    def wait(self, timeout: float | None = None) -> None:
        """Block until Ctrl-C, :meth:`close` (from another thread) or ``timeout``.

        Args:
            timeout: The longest wait [s], or None for no limit.
        """
        deadline = math.inf if timeout is None else time.monotonic() + as_float(timeout, "timeout")
        try:
            while not self._closed and time.monotonic() < deadline:
                time.sleep(0.1)
        except KeyboardInterrupt:
            pass

    def close(self) -> None:
        """Stop the server and the playback thread (idempotent)."""
        with self._lock:
            if self._closed:
                return
            self._closed = True
        self._thread.join(timeout=2.0)
        with contextlib.redirect_stdout(io.StringIO()):  # viser's "Server stopped"
            self._server.stop()

    def __enter__(self) -> Viewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        return f"Viewer({self._arm!r}, url={self.url!r})"


class _AtomicFile:
    """A text file written beside ``target`` and renamed onto it when the block succeeds."""

    def __init__(self, target: Path) -> None:
        try:
            info = os.lstat(target)
        except FileNotFoundError:
            self._mode: int | None = None
        except ValueError as error:  # a NUL in the path
            raise InvalidArgumentError(
                "path", "a file path", f"{str(target)!r} ({error})"
            ) from None
        else:
            if not stat.S_ISREG(info.st_mode):
                kind = "a symbolic link" if stat.S_ISLNK(info.st_mode) else "not a regular file"
                raise InvalidArgumentError(
                    "path",
                    "a regular file or a new name to write the page to",
                    f"{target} ({kind})",
                )
            self._mode = stat.S_IMODE(info.st_mode)
        self._target = target
        folder = target.parent
        handle, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
        self._temp = Path(name)
        self._file = os.fdopen(handle, "w", encoding="utf-8")

    def __enter__(self) -> io.TextIOWrapper:
        return self._file

    def __exit__(self, kind: type[BaseException] | None, *_: object) -> None:
        try:
            if kind is None:
                self._file.flush()
                os.fsync(self._file.fileno())
            self._file.close()
            if kind is None:
                if self._mode is None:
                    umask = os.umask(0)
                    os.umask(umask)
                    self._mode = 0o666 & ~umask
                os.chmod(self._temp, self._mode)
                os.replace(self._temp, self._target)
        finally:
            self._temp.unlink(missing_ok=True)


def _end_effector(
    arm: Arm, checker: CollisionChecker | None, end_effector: EndEffector | None
) -> EndEffector | None:
    """What to draw on the tool frame: the checker's end-effector, the given one or the default."""
    if checker is not None:
        if not isinstance(checker, CollisionChecker):
            raise InvalidArgumentError("checker", "a CollisionChecker or None", describe(checker))
        if checker.arm is not arm:
            raise InvalidArgumentError("checker", "a CollisionChecker of this arm", repr(checker))
        if end_effector is not None:
            raise InvalidArgumentError(
                "end_effector", "None with a checker (its own is drawn)", describe(end_effector)
            )
        return checker.end_effector
    if end_effector is not None:
        if not isinstance(end_effector, EndEffector):
            raise InvalidArgumentError(
                "end_effector", "an EndEffector or None", describe(end_effector)
            )
        return end_effector
    # The rule CollisionChecker applies with end_effector=None: the paper's arm's gripper only.
    return default_end_effector(arm) if arm.paper_gripper else None


def _number(value: object) -> float | None:
    """A finite float from a control's value, or None (NaN, inf, not a number)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return None
    number = float(value)
    return number if math.isfinite(number) else None


def _host(value: object) -> str:
    """``value`` if it is an IP address or ``localhost``: a name would wait on DNS."""
    if isinstance(value, str):
        if value == "localhost":
            return value
        try:
            ipaddress.ip_address(value)
        except ValueError:
            pass
        else:
            _check_bindable(value)
            return value
    raise InvalidArgumentError(
        "host", "an IP address (127.0.0.1, 0.0.0.0, ::1) or 'localhost'", describe(value)
    )


def _is_loopback(host: str) -> bool:
    return host == "localhost" or ipaddress.ip_address(host).is_loopback


def _check_bindable(address: str) -> None:
    """Refuse an address this machine cannot listen on.

    viser's server thread would fail to bind it and leave its caller waiting forever.
    """
    family = socket.AF_INET6 if ":" in address else socket.AF_INET
    try:
        with socket.socket(family, socket.SOCK_STREAM) as probe:
            probe.bind((address, 0))
    except OSError as exc:
        raise InvalidArgumentError(
            "host", "an address of this machine to listen on", f"{address!r} ({exc})"
        ) from None
