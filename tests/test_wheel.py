"""What users install: the sdist, the manylinux wheel, each in a fresh environment.

An editable install reads package data from the source tree, so it hides files
the wheel leaves out (the DBC once was), and a build that needs the Makefile's
environment is broken for users. ``make wheel`` builds the sdist and, from it,
the wheel with pip's build isolation (the build requirements pinned by the lock),
and repairs it with auditwheel; ``.ci/install-check`` (``make install-check``, run
by ``.ci/run``) installs the wheel pip built from the sdist (what ``pip install
<sdist>`` installs) and the repaired wheel (with no compiler on PATH) into fresh
venvs and then runs this module, which checks what the archives hold and runs the
closed-form IK, ``Arm.from_urdf``, the codec, a streamed move on the virtual bus
and the console script in each venv from a folder outside the tree, feeds it
unaligned arrays and stops a big FK batch with Ctrl-C. ``make test`` skips it.
"""

from __future__ import annotations

import os
import re
import subprocess
import tarfile
import textwrap
import tomllib
import zipfile
from importlib.metadata import version
from pathlib import Path

import pytest

import cukekin

ROOT = Path(__file__).resolve().parents[1]
ENABLED = os.environ.get("CUKEKIN_WHEEL_TEST") == "1"
pytestmark = pytest.mark.skipif(
    not ENABLED, reason="`make install-check` runs it on the sdist and wheel it builds"
)
SDIST = Path(os.environ.get("CUKEKIN_SDIST", "missing.tar.gz"))
WHEEL = Path(os.environ.get("CUKEKIN_WHEEL", "missing.whl"))
VENVS = [Path(v) for v in os.environ.get("CUKEKIN_VENVS", "").split()]

# The one compiled module, cukekin._core, and its checked-in stub tree src/cukekin/_core/
# (tests/test_stubs.py): its __init__.pyi and one stub per submodule.
CORE_MODULES = ["_core"]
CORE_STUBS = sorted(
    f"cukekin/{p.relative_to(ROOT / 'src' / 'cukekin').as_posix()}"
    for p in (ROOT / "src" / "cukekin" / "_core").glob("*.pyi")
)

CHECK = textwrap.dedent(
    """
    import importlib, sys, uuid
    from pathlib import Path
    import numpy as np
    import cukekin as ck
    from cukekin import canbus

    prefix = Path(sys.prefix).resolve()
    here = Path(ck.__file__).resolve()
    assert prefix in here.parents, f"cukekin imported from {here}, not from {prefix}"
    for name in sys.argv[1:]:
        module = importlib.import_module(f"cukekin.{name}")
        assert prefix in Path(module.__file__).resolve().parents, module.__file__

    # The single-target IK (the kernel builds the CucumberIKSolution) equals the batch row.
    arm = ck.CucumberArm()
    one, rows = arm.ik([0.7, 0.2, 0.67]), arm.ik(np.array([[0.7, 0.2, 0.67]]))
    assert type(one) is ck.CucumberIKSolution and one.ok and (one.q == rows.q[0]).all(), one
    assert np.abs(np.degrees(one.q) - [15.95, 55.82, -33.48, -22.34]).max() < 0.005
    rng = np.random.default_rng(0)
    batch = arm.ik(rng.uniform([0.3, -0.5, 0.2], [0.9, 0.5, 0.9], (1000, 3)))
    good = batch.status == 0
    error = np.abs(arm.tool_position(batch.q[good]) - batch.target[good])
    assert good.sum() > 100 and error.max() < 1e-9
    # The arm's own URDF, loaded as any URDF, agrees with the closed form.
    own = ck.Arm.from_urdf(ck.to_urdf(arm.dh), tool_frame="tool")
    assert np.abs(own.fk(one.q)[:3, 3] - [0.7, 0.2, 0.67]).max() < 1e-9
    # Any URDF: the chain kernel, one configuration and a batch, against Pinocchio.
    import pinocchio as pin
    urdf = (
        '<robot name="r"><link name="base"/><link name="l1"/><link name="tool"/>'
        '<joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>'
        '<origin xyz="0 0 0.1"/><axis xyz="0 1 1"/>'
        '<limit lower="-2" upper="2" effort="1" velocity="1"/></joint>'
        '<joint name="j2" type="prismatic"><parent link="l1"/><child link="tool"/>'
        '<origin xyz="0.3 0 0"/><axis xyz="1 0 0"/>'
        '<limit lower="0" upper="0.5" effort="1" velocity="1"/></joint></robot>'
    )
    any_arm = ck.Arm.from_urdf(urdf, tool_frame="tool")
    q = np.array([[0.4, 0.2], [-1.0, 0.1]])
    model = pin.buildModelFromXML(urdf)
    data = model.createData()
    pin.forwardKinematics(model, data, q[0])
    expected = pin.updateFramePlacement(model, data, model.getFrameId("tool")).homogeneous
    assert np.abs(any_arm.fk(q[0]) - expected).max() < 1e-12
    assert (any_arm.fk(q)[0] == any_arm.fk(q[0])).all()
    # The numerical IK (its seed bank built in the installed core) reaches FK images.
    solved = any_arm.ik(any_arm.fk(q))
    assert solved.all_ok and np.abs(any_arm.fk(solved.q) - any_arm.fk(q)).max() < 1e-6, solved

    codec = canbus.Codec()
    goal = np.radians([15.95, 55.82, -33.48, -22.34])
    frame = codec.encode_setpoint(goal, counter=3)
    assert np.abs(codec.decode_setpoint(frame)[0] - goal).max() < 1e-3

    # Unaligned float64 input (an odd address): the aligned answer, bit for bit.
    def unaligned(values):
        array = np.ndarray(buffer=bytearray(8 * 13), offset=1, shape=(len(values),))
        array[...] = values
        assert not array.flags.aligned
        return array
    odd = arm.ik(unaligned([0.7, 0.2, 0.67]))
    assert odd.ok and (odd.q == one.q).all(), odd
    assert (arm.fk(unaligned(one.q)) == arm.fk(one.q)).all()

    # A large batch (>= STREAM_BYTES of output) takes the installed core's output pool: a
    # dropped result's mapping is handed out again, and the rows are the small batch's bits.
    from cukekin._core import kin
    big_q = rng.uniform(arm.dh.lower, arm.dh.upper, (kin.STREAM_BYTES // 128 + 1, 4))
    first = arm.fk(big_q)
    address = first.__array_interface__["data"][0]
    assert address % kin.OUTPUT_ALIGN == 0, address
    del first
    again = arm.fk(big_q)
    assert again.__array_interface__["data"][0] == address
    assert (again[-8:] == arm.fk(big_q[-8:])).all()

    channel = f"wheel-{uuid.uuid4().hex[:8]}"
    sender, listener = canbus.open_bus("virtual", channel), canbus.open_bus("virtual", channel)
    try:
        start = np.radians([0.0, 45.0, -60.0, 15.0])
        duration = float(ck.min_duration(start, goal, 0.5, 1.0))  # the streamer's limits
        move = ck.sampled_cycloidal(start, goal, duration)
        report = canbus.SetpointStreamer(sender).stream(move.q)
        frames = []
        while (message := listener.recv(0.5)) is not None:
            frames.append(message)
    finally:
        sender.shutdown()
        listener.shutdown()
    assert report.completed and report.frames_sent == len(move.q) == len(frames), report
    reached = codec.decode_setpoint(frames[-1].data)[0]
    assert np.abs(reached - goal).max() < 1e-3

    # The compiled checker and planner (fused kernel, coal, the core's RRT-Connect) among
    # a plant row: a batch agrees with one configuration at a time, and a plan around a
    # plant whose straight approach collides is free when resampled every 2 mrad.
    row = ck.plant_row(seed=5)
    checker = ck.CollisionChecker(arm, row.scene)
    lo, hi = arm.lower, arm.upper
    samples = rng.uniform(lo, hi, (300, 4))
    batch_free = checker.free(samples)
    assert 0 < batch_free.sum() < len(samples), batch_free.sum()
    assert [bool(checker.free(s)) for s in samples] == batch_free.tolist()
    home = np.array([-1.5, 1.5, -1.5, 1.5])
    blocked = [
        g for g in (arm.ik(c - (0.1, 0.0, 0.0)).q for c in row.fruit_centers)
        if np.isfinite(g).all() and checker.free(g) and not checker.check_segment(home, g).ok
    ]
    assert blocked, "no fruit whose straight approach collides"
    path = ck.plan_path(checker, home, blocked[0], timeout=5.0, seed=1)
    assert (path[0] == home).all() and (path[-1] == blocked[0]).all() and len(path) >= 3
    for a, b in zip(path[:-1], path[1:]):
        s = np.linspace(0.0, 1.0, max(2, int(np.abs(b - a).max() / 0.002) + 2))[:, None]
        assert checker.free(a + s * (b - a)).all()
    print("wheel ok", ck.__version__, len(frames))
    """
)


# Ctrl-C in a big FK batch of the installed core: KeyboardInterrupt soon after SIGINT.
# The signal comes 0.5 s in, past the validation (~0.1 s) and well before the kernel's end
# (seconds): a core that does not poll raises only when the batch is done, seconds late.
INTERRUPT = textwrap.dedent(
    """
    import os, signal, threading, time
    import numpy as np
    import cukekin as ck
    arm = ck.Arm(ck.CucumberArm().dh)
    q = np.random.default_rng(0).uniform(-1.0, 1.0, (6_000_000, 4))
    sent = []
    def interrupt():
        sent.append(time.monotonic())
        os.kill(os.getpid(), signal.SIGINT)
    threading.Timer(0.5, interrupt).start()
    try:
        arm.fk(q)
    except KeyboardInterrupt:
        print(f"interrupted {time.monotonic() - sent[0]:.3f}")
    else:
        print("finished")
    """
)


def _run(args: list[str], cwd: Path, env: dict[str, str] | None = None) -> str:
    result = subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True, check=False)
    assert result.returncode == 0, f"{args}\n{result.stdout}\n{result.stderr}"
    return result.stdout


def _bare_env(venv: Path) -> dict[str, str]:
    """The venv's bin alone on PATH: no compiler, no other Python, no source tree."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env["PATH"] = str(venv / "bin")
    env.pop("CUKEKIN_SIMD", None)
    return env


def test_sdist_holds_what_its_tests_and_docs_need() -> None:
    with tarfile.open(SDIST) as archive:
        names = {Path(n).relative_to(Path(n).parts[0]).as_posix() for n in archive.getnames()}
    for required in (
        "LICENSE",
        "CMakeLists.txt",
        "pyproject.toml",
        "urdf/cucumber_arm.urdf",
        "docs/index.md",
        "docs/make_api.py",
        "tests/conftest.py",
        "benchmarks/run.py",
        "src/cukekin/canbus/cukekin.dbc",
        "src/core/common/simd.hpp",
    ):
        assert required in names, f"{required} missing from the sdist"
    assert not any(n.startswith((".venv/", "build/", "dist/")) for n in names)


def test_wheel_is_manylinux_and_leaves_pinocchio_to_the_pin_wheel() -> None:
    assert re.fullmatch(r"cukekin-[\w.]+-cp3\d+-cp3\d+-manylinux_2_\d+_x86_64\.whl", WHEEL.name)
    with zipfile.ZipFile(WHEEL) as archive:
        names = set(archive.namelist())
        info = next(n for n in names if n.endswith(".dist-info/METADATA"))
        metadata = archive.read(info).decode()
    assert {"cukekin/canbus/cukekin.dbc", "cukekin/py.typed", "cukekin/__init__.py"} <= names
    compiled = {Path(n).name.split(".")[0] for n in names if re.match(r"cukekin/[^/]+\.so$", n)}
    assert compiled == set(CORE_MODULES), "one compiled module, with its stub tree"
    assert "cukekin/_core/__init__.pyi" in CORE_STUBS and set(CORE_STUBS) <= names
    vendored = [n for n in names if ".libs/" in n]
    assert not any(re.search(r"pinocchio|boost|coal|urdfdom", n) for n in vendored), vendored
    assert f"Version: {cukekin.__version__}\n" in metadata
    assert f"Requires-Dist: pin=={version('pin')}\n" in metadata
    assert "License-Expression: BSD-3-Clause\n" in metadata
    # The wheel is this tree's: the same extras as pyproject.toml (a stale wheel has others).
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"][
        "optional-dependencies"
    ]
    provided = {
        line.split(":", 1)[1].strip()
        for line in metadata.splitlines()
        if line.startswith("Provides-Extra:")
    }
    assert provided == set(extras)
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names)


def test_install_check_installed_the_sdist_and_the_wheel() -> None:
    assert [v.name for v in VENVS] == ["from-sdist", "from-wheel"], VENVS


@pytest.mark.parametrize("venv", VENVS, ids=[v.name for v in VENVS])
def test_the_installed_package_solves_streams_and_runs_its_command(
    venv: Path, tmp_path: Path
) -> None:
    env = _bare_env(venv)
    script = tmp_path / "check.py"
    script.write_text(CHECK)
    out = _run([str(venv / "bin" / "python"), str(script), *CORE_MODULES], tmp_path, env)
    assert out.startswith(f"wheel ok {cukekin.__version__}")
    out = _run([str(venv / "bin" / "cukekin"), "ik", "700", "200", "670"], tmp_path, env)
    assert out.strip() == "15.95 55.82 -33.48 -22.34"
    out = _run([str(venv / "bin" / "cukekin"), "--version"], tmp_path, env)
    assert out.strip() == f"cukekin {cukekin.__version__}"


@pytest.mark.parametrize("venv", VENVS, ids=[v.name for v in VENVS])
def test_ctrl_c_stops_a_big_fk_batch_of_the_installed_core(venv: Path, tmp_path: Path) -> None:
    script = tmp_path / "interrupt.py"
    script.write_text(INTERRUPT)
    out = _run([str(venv / "bin" / "python"), str(script)], tmp_path, _bare_env(venv)).split()
    assert out[0] == "interrupted", "the batch ran to its end: SIGINT was not polled"
    assert float(out[1]) < 1.0, out  # from the signal to the raise
