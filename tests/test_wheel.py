"""What users install: the sdist and the wheel built from it, in a fresh environment.

An editable install reads package data from the source tree, so it hides files
the wheel leaves out (the DBC once was). This test builds the sdist from the
tree, the wheel from the unpacked sdist (compiling the core once more, in a
build folder of its own), installs the wheel into a new virtual environment
and runs the codec, a streamed move on the virtual bus and the console script
there, from a folder outside the tree.

It costs a full build of the compiled core, so ``make test`` skips it and
``make wheel-test`` (run by ``.ci/run`` after ``make test``) runs it. The
fresh environment takes its dependencies from the build environment (a
``.pth`` line to its site-packages, without the editable install's finder),
so nothing is downloaded.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import sysconfig
import tarfile
import textwrap
import time
import zipfile
from pathlib import Path

import pytest

import cukekin

ROOT = Path(__file__).resolve().parents[1]
ENABLED = os.environ.get("CUKEKIN_WHEEL_TEST") == "1"
pytestmark = pytest.mark.skipif(
    not ENABLED, reason="`make wheel-test` runs it: it compiles the core once more"
)

# Compiled modules have a checked-in stub src/cukekin/<name>.pyi (tests/test_stubs.py).
CORE_MODULES = sorted(p.stem for p in (ROOT / "src" / "cukekin").glob("*.pyi"))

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

    # The single-target IK (the kernel builds the IKSolution) equals the batch row.
    arm = ck.CucumberArm()
    one, rows = arm.ik([0.7, 0.2, 0.67]), arm.ik(np.array([[0.7, 0.2, 0.67]]))
    assert type(one) is ck.IKSolution and one.ok and (one.q == rows.q[0]).all(), one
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

    codec = canbus.Codec()
    goal = np.radians([15.95, 55.82, -33.48, -22.34])
    frame = codec.encode_setpoint(goal, counter=3)
    assert np.abs(codec.decode_setpoint(frame)[0] - goal).max() < 1e-3

    channel = f"wheel-{uuid.uuid4().hex[:8]}"
    sender, listener = canbus.open_bus("virtual", channel), canbus.open_bus("virtual", channel)
    try:
        move = ck.sampled_cycloidal(np.radians([0.0, 45.0, -60.0, 15.0]), goal, 0.2)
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
    print("wheel ok", ck.__version__, len(frames))
    """
)


def _run(args: list[str], cwd: Path, env: dict[str, str] | None = None) -> str:
    result = subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True, check=False)
    assert result.returncode == 0, f"{args}\n{result.stdout}\n{result.stderr}"
    return result.stdout


@pytest.fixture(scope="module")
def built(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    tmp = tmp_path_factory.mktemp("wheel")
    start = time.perf_counter()
    sdist_dir, wheel_dir = tmp / "sdist", tmp / "dist"
    build = "from scikit_build_core.build import {0}; import sys; print({0}(sys.argv[1]))"
    name = _run([sys.executable, "-c", build.format("build_sdist"), str(sdist_dir)], ROOT)
    sdist = sdist_dir / name.split()[-1]
    with tarfile.open(sdist) as archive:
        archive.extractall(tmp / "src", filter="data")
    source = tmp / "src" / sdist.name.removesuffix(".tar.gz")
    env = dict(os.environ)
    env.setdefault("CMAKE_BUILD_PARALLEL_LEVEL", "2")  # the machine is shared
    name = _run([sys.executable, "-c", build.format("build_wheel"), str(wheel_dir)], source, env)
    wheel = wheel_dir / name.split()[-1]
    built_s = time.perf_counter() - start
    venv = tmp / "venv"
    _run([sys.executable, "-m", "venv", "--without-pip", str(venv)], tmp)
    python = venv / "bin" / "python"
    site = _run(
        [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"], tmp
    )
    deps = sysconfig.get_paths()["purelib"]
    # The build environment's packages, and the pin wheel's own .pth hook, but not
    # the editable install of this tree (its finder would shadow the wheel).
    (Path(site.strip()) / "_build_env.pth").write_text(f"{deps}\nimport cmeel_pth\n")
    pip = [sys.executable, "-m", "pip", "--python", str(python), "install", "--no-deps"]
    _run([*pip, "--no-index", "--quiet", str(wheel)], tmp)
    total_s = time.perf_counter() - start
    print(f"\nwheel test: sdist + wheel built in {built_s:.1f} s, installed in {total_s:.1f} s")
    return {"sdist": sdist, "wheel": wheel, "venv": venv, "tmp": tmp}


def test_sdist_holds_what_its_tests_and_docs_need(built: dict[str, Path]) -> None:
    with tarfile.open(built["sdist"]) as archive:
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
    ):
        assert required in names, f"{required} missing from the sdist"
    assert not any(n.startswith((".venv/", "build/")) for n in names)


def test_wheel_holds_the_package_data_and_the_compiled_core(built: dict[str, Path]) -> None:
    with zipfile.ZipFile(built["wheel"]) as archive:
        names = set(archive.namelist())
        info = next(n for n in names if n.endswith(".dist-info/METADATA"))
        metadata = archive.read(info).decode()
    assert {"cukekin/canbus/cukekin.dbc", "cukekin/py.typed", "cukekin/__init__.py"} <= names
    compiled = {Path(n).name.split(".")[0] for n in names if re.match(r"cukekin/[^/]+\.so$", n)}
    assert compiled == set(CORE_MODULES), "each compiled module ships with its stub"
    assert {f"cukekin/{m}.pyi" for m in CORE_MODULES} <= names
    assert f"Version: {cukekin.__version__}\n" in metadata
    assert "License-Expression: BSD-3-Clause\n" in metadata
    assert any(n.endswith(".dist-info/licenses/LICENSE") for n in names)


def test_the_installed_wheel_runs_the_codec_and_a_streamed_move(built: dict[str, Path]) -> None:
    venv, tmp = built["venv"], built["tmp"]
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    script = tmp / "check.py"
    script.write_text(CHECK)
    out = _run([str(venv / "bin" / "python"), str(script), *CORE_MODULES], tmp, env)
    assert out.startswith(f"wheel ok {cukekin.__version__}")
    out = _run([str(venv / "bin" / "cukekin"), "ik", "700", "200", "670"], tmp, env)
    assert out.strip() == "15.95 55.82 -33.48 -22.34"
    out = _run([str(venv / "bin" / "cukekin"), "--version"], tmp, env)
    assert out.strip() == f"cukekin {cukekin.__version__}"
