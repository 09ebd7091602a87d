"""Planning problems of our own, and an exact check of a path that is not cukekin's.

* :func:`panda_problems`: the example-robot-data Panda (its meshes and SRDF, the
  fingers held 4 cm open) among a table, a 7-box shelf, 6 vertical stems
  (capsules) and 6 fruit (spheres), seeded: the shelf and the plants move a few
  centimetres with the seed, and each problem is a start/goal pair of
  collision-free configurations, ``blocked`` of them with a colliding straight
  line. The benchmark's set is seed 0; held-out sets use other seeds.
* :func:`ur5_problems` and :func:`cucumber_problems`: the UR5 (its meshes and
  SRDF, no gripper) and the cucumber arm (its capsules and the paper's gripper)
  among a plant row (:func:`cukekin.plant_row`), from a home configuration to
  10 cm before a fruit; the row's seed picks the set.
* :class:`ExactChecker`: Pinocchio + coal on the arm's own meshes (built from the
  URDF and SRDF, not from cukekin's checker; for the cucumber arm, whose shapes
  only cukekin makes, on ``tests.collision_oracle.geometry_model``), used to check
  every returned path every 0.005 rad (:meth:`ExactChecker.path_free`).

Arm.locked does not exist yet (issue 33 item 4): the Panda's fingers are held by
a copy of the URDF whose two finger joints are fixed at the opening
(:func:`panda_urdf`), which ``Arm.from_urdf`` and ``plan_path`` accept today.
"""

from __future__ import annotations

import atexit
import functools
import importlib.metadata
import itertools
import math
import re
import shutil
import tempfile
import warnings
from dataclasses import dataclass
from pathlib import Path

import coal
import numpy as np
import pinocchio as pin
from tests.collision_oracle import geometry_model

import cukekin as ck

DENSE = 0.005  # [rad] largest joint step of the exact path check
FINGER_OPENING = 0.04  # [m] each Panda finger's held position (its upper limit)
PANDA_HOME = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])  # the "ready" pose
UR5_HOME = np.array([0.0, -1.57, 0.0, -1.57, 0.0, 0.0])  # upright
CUCUMBER_HOME = np.array([-1.5, 1.5, -1.5, 1.5])  # parked: turned along the row, wrist up


def _robots_dir() -> Path:
    """example-robot-data's ``robots`` folder (its package root is two levels up)."""
    dist = importlib.metadata.distribution("example-robot-data")
    for file in dist.files or ():
        if str(file).endswith("panda_description/urdf/panda.urdf"):
            return Path(str(file.locate())).parents[2]
    raise FileNotFoundError("example-robot-data's panda.urdf (install the test extra)")


def package_dirs() -> list[Path]:
    """The folder that resolves example-robot-data's ``package://`` mesh paths."""
    return [_robots_dir().parents[1]]


@functools.cache
def panda_urdf(opening: float = FINGER_OPENING) -> Path:
    """A copy of the Panda's URDF with both finger joints fixed ``opening`` [m] open.

    The fixed joint's origin is the prismatic joint's origin moved ``opening``
    along its axis; the meshes stay where the original's ``package://`` paths
    point. Written once per process into a temporary folder, removed at exit.
    """
    source = (_robots_dir() / "panda_description/urdf/panda.urdf").read_text()
    for joint, sign in (("panda_finger_joint1", 1.0), ("panda_finger_joint2", -1.0)):
        pattern = re.compile(rf'<joint name="{joint}" type="prismatic">.*?</joint>', re.S)
        match = pattern.search(source)
        if match is None:
            raise ValueError(f"{joint} not found in the Panda URDF")
        origin = re.search(r'xyz="([^"]+)"', match.group(0))
        parent = re.search(r'<parent link="([^"]+)"/>', match.group(0))
        child = re.search(r'<child link="([^"]+)"/>', match.group(0))
        if origin is None or parent is None or child is None:
            raise ValueError(f"{joint}: no origin, parent or child")
        x, y, z = (float(v) for v in origin.group(1).split())
        fixed = (
            f'<joint name="{joint}" type="fixed">'
            f'<origin rpy="0 0 0" xyz="{x} {y + sign * opening} {z}"/>'
            f'<parent link="{parent.group(1)}"/><child link="{child.group(1)}"/></joint>'
        )
        source = source[: match.start()] + fixed + source[match.end() :]
    folder = tempfile.mkdtemp(prefix="cukekin-panda-")
    atexit.register(shutil.rmtree, folder, ignore_errors=True)
    path = Path(folder) / "panda_held.urdf"
    path.write_text(source)
    return path


def panda_srdf() -> Path:
    """The Panda's SRDF (its disabled self-collision pairs)."""
    return _robots_dir() / "panda_description/srdf/panda.srdf"


def ur5_urdf() -> Path:
    """The UR5's URDF of example-robot-data."""
    return _robots_dir() / "ur_description/urdf/ur5_robot.urdf"


def ur5_srdf() -> Path:
    """The UR5's SRDF."""
    return _robots_dir() / "ur_description/srdf/ur5.srdf"


def panda_scene(seed: int) -> ck.Scene:
    """A table, a 7-box shelf, 6 vertical stems and 6 fruit around the Panda's base.

    The table's top is 4 cm below the base (VAMP's base sphere reaches 3 cm
    below it); the shelf (two sides, a back, four boards: three 30 cm
    compartments) stands 0.55-0.85 m in front; three stems stand on each side
    (y = +-0.62 m), each with a fruit hanging beside it, all apart from each
    other. The seed moves the shelf (+-5 cm) and the plants (+-5-8 cm).

    Args:
        seed: Seed of the displacements.

    Returns:
        The scene: 8 boxes, 6 capsules, 6 spheres.
    """
    rng = np.random.default_rng(seed)
    scene = ck.Scene()
    scene.add_box((0.3, 0.0, -0.06), (1.6, 1.6, 0.04), name="table")
    sx, sy = 0.7 + rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05)
    depth, width, height, wall = 0.3, 0.8, 0.9, 0.02
    scene.add_box((sx, sy - width / 2, height / 2), (depth, wall, height), name="shelf_left")
    scene.add_box((sx, sy + width / 2, height / 2), (depth, wall, height), name="shelf_right")
    scene.add_box((sx + depth / 2, sy, height / 2), (wall, width, height), name="shelf_back")
    for k, z in enumerate((0.0, 0.3, 0.6, 0.9)):
        scene.add_box((sx, sy, z + wall / 2), (depth, width, wall), name=f"shelf_board{k}")
    for k in range(6):
        side = 1.0 if k < 3 else -1.0
        x = 0.2 + 0.2 * (k % 3) + rng.uniform(-0.08, 0.08)
        y = side * (0.62 + rng.uniform(-0.05, 0.05))
        top = 0.6 + rng.uniform(0.0, 0.3)
        scene.add_capsule((x, y, 0.012), (x, y, top), 0.012, name=f"stem{k}")
        fruit = (x, y - side * 0.05, top - rng.uniform(0.1, 0.3))
        scene.add_sphere(fruit, 0.035, name=f"fruit{k}")
    return scene


class ExactChecker:
    """Pinocchio + coal on an arm's own geometry among a scene's boxes, capsules and spheres.

    Every pair of the arm's shapes with every obstacle, and the arm's pairs on
    different joints less the SRDF's disabled ones, are tested by coal
    (``pinocchio.computeCollision``), after a filter that cannot change the
    answer: a pair is skipped only where the arm shape's bounding sphere is
    apart from the other shape's bounding sphere (two arm shapes) or from the
    obstacle itself (exact point-to-box, -segment and -sphere distances).
    Independent of cukekin's checker: the model comes from the URDF, the
    obstacles from the scene's records.
    """

    def __init__(self, model: pin.Model, geometry: pin.GeometryModel, scene: ck.Scene) -> None:
        self.model = model
        self.geometry = geometry
        self.data = model.createData()
        robot = geometry.ngeoms
        self_pairs = [(p.first, p.second) for p in geometry.collisionPairs]
        geometry.removeAllCollisionPairs()
        self._obstacles = list(scene.obstacles)
        for obstacle in self._obstacles:
            self._add(obstacle)
        for i, j in self_pairs:
            geometry.addCollisionPair(pin.CollisionPair(i, j))
        for k in range(len(self._obstacles)):
            for i in range(robot):
                geometry.addCollisionPair(pin.CollisionPair(i, robot + k))
        self.gdata = pin.GeometryData(geometry)
        # Each arm shape's bounding sphere: its centre in its joint's frame and radius.
        objects = list(geometry.geometryObjects)[:robot]
        centers, radii = [], []
        for obj in objects:
            obj.geometry.computeLocalAABB()
            centers.append(obj.placement.act(np.array(obj.geometry.aabb_center)))
            radii.append(float(obj.geometry.aabb_radius))
        self._joint = np.array([obj.parentJoint for obj in objects], dtype=np.int64)
        self._joints = sorted(set(self._joint.tolist()))
        self._local = np.array(centers).reshape(-1, 3)
        self._radius = np.array(radii)
        self._self = np.array(self_pairs, dtype=np.int64).reshape(-1, 2)
        self._robot = robot
        self._prepare_obstacles()

    @classmethod
    def from_urdf(cls, urdf: Path, srdf: Path, scene: ck.Scene) -> ExactChecker:
        """From the URDF's collision meshes and the SRDF's disabled pairs."""
        model = pin.buildModelFromUrdf(str(urdf))
        with warnings.catch_warnings():  # Pinocchio 4.1 warns about its own default argument
            warnings.simplefilter("ignore", UserWarning)
            geometry = pin.buildGeomFromUrdf(
                model,
                str(urdf),
                pin.GeometryType.COLLISION,
                package_dirs=[str(d) for d in package_dirs()],
            )
        geometry.addAllCollisionPairs()  # the pairs on different joints
        pin.removeCollisionPairs(model, geometry, str(srdf))
        return cls(model, geometry, scene)

    @classmethod
    def from_checker(cls, checker: ck.CollisionChecker) -> ExactChecker:
        """On the arm's shapes of the checker (an arm whose shapes only cukekin makes).

        The arm's shapes and self pairs come from ``tests.collision_oracle.geometry_model``; its
        obstacles are left out and added again from the scene's records.
        """
        source = geometry_model(checker)
        keep = [k for k, o in enumerate(source.geometryObjects) if not o.name.startswith("scene/")]
        index = {old: new for new, old in enumerate(keep)}
        geometry = pin.GeometryModel()
        for k in keep:
            geometry.addGeometryObject(source.geometryObjects[k])
        for pair in source.collisionPairs:
            if pair.first in index and pair.second in index:
                geometry.addCollisionPair(pin.CollisionPair(index[pair.first], index[pair.second]))
        return cls(checker.arm.model, geometry, checker.scene)

    def _add(self, obstacle: object) -> None:
        shape: coal.CollisionGeometry
        if isinstance(obstacle, ck.BoxObstacle):
            shape = coal.Box(*obstacle.size)
            place = pin.SE3(np.array(obstacle.rotation_matrix), np.array(obstacle.center))
        elif isinstance(obstacle, ck.SphereObstacle):
            shape = coal.Sphere(obstacle.radius)
            place = pin.SE3(np.eye(3), np.array(obstacle.center))
        elif isinstance(obstacle, ck.CapsuleObstacle):
            p0, p1 = np.array(obstacle.p0), np.array(obstacle.p1)
            length = float(np.linalg.norm(p1 - p0))
            z = np.array([0.0, 0.0, 1.0])
            rotation = pin.Quaternion.FromTwoVectors(z, (p1 - p0) / length).matrix()
            shape = coal.Capsule(obstacle.radius, length)
            place = pin.SE3(rotation, (p0 + p1) / 2)
        else:
            raise TypeError(f"ExactChecker: no coal shape for {type(obstacle).__name__}")
        self.geometry.addGeometryObject(
            pin.GeometryObject(f"obstacle:{obstacle.name}", 0, 0, place, shape)
        )

    def _prepare_obstacles(self) -> None:
        """The obstacles' records as arrays, one set per kind, for :meth:`_distances`."""
        kinds: dict[str, list[int]] = {"box": [], "sphere": [], "capsule": []}
        for k, o in enumerate(self._obstacles):
            kinds[o.kind].append(k)
        obs = self._obstacles
        self._boxes = np.array(kinds["box"], dtype=np.int64)
        self._box_center = np.array([obs[k].center for k in kinds["box"]]).reshape(-1, 3)
        self._box_rotation = np.array([obs[k].rotation_matrix for k in kinds["box"]]).reshape(
            -1, 3, 3
        )
        self._box_half = np.array([obs[k].size for k in kinds["box"]]).reshape(-1, 3) / 2
        self._spheres = np.array(kinds["sphere"], dtype=np.int64)
        self._sphere_center = np.array([obs[k].center for k in kinds["sphere"]]).reshape(-1, 3)
        self._sphere_radius = np.array([obs[k].radius for k in kinds["sphere"]])
        self._capsules = np.array(kinds["capsule"], dtype=np.int64)
        self._capsule_p0 = np.array([obs[k].p0 for k in kinds["capsule"]]).reshape(-1, 3)
        p1 = np.array([obs[k].p1 for k in kinds["capsule"]]).reshape(-1, 3)
        self._capsule_axis = p1 - self._capsule_p0
        self._capsule_length2 = (self._capsule_axis**2).sum(axis=1)
        self._capsule_radius = np.array([obs[k].radius for k in kinds["capsule"]])

    def _distances(self, world: np.ndarray) -> np.ndarray:
        """Distance [m] of each arm sphere centre to each obstacle, shape ``(robot, obstacles)``.

        Exact for boxes, spheres and capsules (0 inside a box, negative inside the others).
        """
        out = np.empty((len(world), len(self._obstacles)))
        if len(self._boxes):
            diff = world[:, None, :] - self._box_center[None]
            local = np.einsum("nbj,bjk->nbk", diff, self._box_rotation)
            gap = np.maximum(np.abs(local) - self._box_half[None], 0.0)
            out[:, self._boxes] = np.sqrt((gap**2).sum(axis=2))
        if len(self._spheres):
            diff = world[:, None, :] - self._sphere_center[None]
            out[:, self._spheres] = np.sqrt((diff**2).sum(axis=2)) - self._sphere_radius
        if len(self._capsules):
            diff = world[:, None, :] - self._capsule_p0[None]
            t = np.clip((diff * self._capsule_axis).sum(axis=2) / self._capsule_length2, 0.0, 1.0)
            off = diff - t[:, :, None] * self._capsule_axis[None]
            out[:, self._capsules] = np.sqrt((off**2).sum(axis=2)) - self._capsule_radius
        return out

    def free(self, q: np.ndarray) -> bool:
        """Whether configuration ``q`` [rad], shape ``(n,)``, is collision-free."""
        pin.forwardKinematics(self.model, self.data, q)
        world = np.empty_like(self._local)
        for j in self._joints:
            m = self.data.oMi[j].homogeneous
            rows = self._joint == j
            world[rows] = self._local[rows] @ m[:3, :3].T + m[:3, 3]
        candidates: list[int] = []
        if len(self._self):
            a, b = self._self[:, 0], self._self[:, 1]
            gap = np.linalg.norm(world[a] - world[b], axis=1)
            candidates += np.flatnonzero(gap <= self._radius[a] + self._radius[b]).tolist()
        if self._obstacles:
            near = self._distances(world) <= self._radius[:, None]
            # Pair index: the self pairs first, then obstacle k's pairs with every arm shape.
            arm, obstacle = np.nonzero(near)
            candidates += (len(self._self) + obstacle * self._robot + arm).tolist()
        if not candidates:
            return True
        pin.updateGeometryPlacements(self.model, self.data, self.geometry, self.gdata)
        return not any(pin.computeCollision(self.geometry, self.gdata, k) for k in candidates)

    def free_all_pairs(self, q: np.ndarray) -> bool:
        """The same answer as :meth:`free` from every pair through coal (no filter)."""
        return not pin.computeCollisions(self.model, self.data, self.geometry, self.gdata, q, True)

    def path_within_limits(self, path: np.ndarray, tolerance: float = 1e-5) -> bool:
        """Whether every waypoint [rad], shape ``(K, n)``, is within the URDF's joint limits.

        A polyline's segments stay within the limits when its waypoints do. The
        tolerance [rad] absorbs a float32 copy of a configuration (VAMP plans in float32).
        """
        path = np.asarray(path, dtype=np.float64)
        if path.ndim != 2 or path.shape[1] != self.model.nq or not len(path):
            return False
        low = self.model.lowerPositionLimit - tolerance
        high = self.model.upperPositionLimit + tolerance
        return bool(((path >= low) & (path <= high)).all())

    def path_free(self, path: np.ndarray, step: float = DENSE) -> bool:
        """Whether every configuration at most ``step`` [rad] apart along the polyline is free.

        Args:
            path: Waypoints [rad], shape ``(K, n)``, K >= 1.
            step: Largest joint step [rad] between checked configurations.

        Returns:
            False also for a path that is not one: empty, of another width, not finite.
        """
        path = np.asarray(path, dtype=np.float64)
        if path.ndim != 2 or path.shape[1] != self.model.nq or not len(path):
            return False
        if not np.isfinite(path).all():
            return False
        if not self.free(path[0]):
            return False
        for a, b in itertools.pairwise(path):
            count = max(1, math.ceil(float(np.abs(b - a).max()) / step))
            for s in np.arange(1, count + 1) / count:
                if not self.free(a + s * (b - a)):
                    return False
        return True


@dataclass(frozen=True, eq=False)  # compared by identity (it holds arrays)
class Problem:
    """One start/goal pair, the checker to plan with and the exact checker to judge with."""

    robot: str  # "panda", "ur5" or "cucumber"
    checker: ck.CollisionChecker
    exact: ExactChecker
    start: np.ndarray
    goal: np.ndarray
    line_collides: bool
    urdf: Path | None = None  # the arm's URDF and SRDF, where other tools can load it
    srdf: Path | None = None


def _line_free(exact: ExactChecker, a: np.ndarray, b: np.ndarray) -> bool:
    return exact.path_free(np.stack([a, b]))


def panda_problems(count: int = 40, blocked: int = 30, seed: int = 0) -> list[Problem]:
    """``count`` Panda start/goal pairs in :func:`panda_scene` of ``seed``.

    Starts and goals are uniform in the joint limits, free under both the exact
    check and cukekin's; ``blocked`` pairs whose straight line collides (under
    the exact check every 0.005 rad), the rest whose line is free.

    Args:
        count: Problems in all.
        blocked: Of them, those with a colliding straight line.
        seed: Seed of the scene and the samples (0: the benchmark's set).
    """
    urdf, srdf = panda_urdf(), panda_srdf()
    scene = panda_scene(seed)
    arm = ck.Arm.from_urdf(urdf, "panda_hand")
    checker = ck.CollisionChecker(arm, scene, package_dirs=package_dirs(), srdf=srdf)
    exact = ExactChecker.from_urdf(urdf, srdf, scene)
    rng = np.random.default_rng(1000 + seed)

    def sample() -> np.ndarray:
        while True:
            q = rng.uniform(arm.lower, arm.upper)
            if exact.free(q) and bool(checker.free(q)):
                return q

    out: list[Problem] = []
    wanted = {True: blocked, False: count - blocked}
    while sum(wanted.values()) > 0:
        a, b = sample(), sample()
        collides = not _line_free(exact, a, b)
        if wanted[collides] > 0:
            wanted[collides] -= 1
            out.append(Problem("panda", checker, exact, a, b, collides, urdf, srdf))
    return out


def ur5_problems(count: int = 4, seed: int = 0) -> list[Problem]:
    """The UR5 (its meshes and SRDF, no gripper) from upright to 10 cm before a fruit.

    ``plant_row(row_distance=0.45, plants=7, fruit_per_plant=3, seed=seed)``; the
    tool's z axis along +x, the numerical IK from the home; the first ``count``
    fruit whose pre-grasp is free under both checks.

    Args:
        count: Problems at most.
        seed: The plant row's seed (0: the benchmark's set).
    """
    urdf, srdf = ur5_urdf(), ur5_srdf()
    arm = ck.Arm.from_urdf(urdf, "tool0")
    row = ck.plant_row(row_distance=0.45, plants=7, fruit_per_plant=3, seed=seed)
    checker = ck.CollisionChecker(arm, row.scene, package_dirs=package_dirs(), srdf=srdf)
    exact = ExactChecker.from_urdf(urdf, srdf, row.scene)
    pose = np.eye(4)
    pose[:3, :3] = [[0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [-1.0, 0.0, 0.0]]
    out: list[Problem] = []
    for center in row.fruit_centers:
        pose[:3, 3] = center - (0.1, 0.0, 0.0)
        goal = np.asarray(arm.ik(pose, q_near=UR5_HOME).q)
        usable = len(out) < count and np.isfinite(goal).all()
        if usable and exact.free(goal) and bool(checker.free(goal)):
            collides = not _line_free(exact, UR5_HOME, goal)
            out.append(Problem("ur5", checker, exact, UR5_HOME, goal, collides, urdf, srdf))
    return out


def cucumber_problems(count: int = 12, seed: int = 0) -> list[Problem]:
    """The cucumber arm from its parked pose to 10 cm before a fruit, among plant rows.

    Plant rows of seeds ``seed``, ``seed + 1``, ...; per row the fruit whose
    pre-grasp is free under both checks, half of the problems with a colliding
    straight line, half with a free one (as ``bench_collision.problems``).

    Args:
        count: Problems in all.
        seed: The first row's seed (0: the benchmark's set).
    """
    arm = ck.CucumberArm()
    wanted = {True: count // 2, False: count - count // 2}
    out: list[Problem] = []
    row_seed = seed
    while sum(wanted.values()) > 0 and row_seed < seed + 200:
        row = ck.plant_row(plants=5, fruit_per_plant=3, seed=row_seed)
        checker = ck.CollisionChecker(arm, row.scene)
        exact = ExactChecker.from_checker(checker)
        for center in row.fruit_centers:
            goal = np.asarray(arm.ik(center - np.array([0.1, 0.0, 0.0])).q)
            if not (np.isfinite(goal).all() and exact.free(goal) and bool(checker.free(goal))):
                continue
            collides = not _line_free(exact, CUCUMBER_HOME, goal)
            if wanted[collides] > 0:
                wanted[collides] -= 1
                out.append(Problem("cucumber", checker, exact, CUCUMBER_HOME, goal, collides))
        row_seed += 1
    return out
