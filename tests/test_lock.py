"""The locks of requirements/ (``make lock``) and the uv front of .ci/uv.py.

A lock that no longer satisfies pyproject.toml's ranges, a pin without a hash, or a build
constraint that misses a build requirement would let a fresh machine drift from the last
green CI: these tests fail first. .ci/uv.py must say to uv what pip.conf says to pip.
"""

from __future__ import annotations

import importlib.util
import re
import tomllib
from pathlib import Path
from types import ModuleType

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

ROOT = Path(__file__).resolve().parents[1]
LOCKS = ROOT / "requirements"
PIN = re.compile(r"^([A-Za-z0-9_.\-]+)(?:\[[^\]]*\])?==([^\s\\;]+)")
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
ENVIRONMENT = {"python_version": "3.11", "sys_platform": "linux", "platform_system": "Linux"}


def pins(name: str) -> dict[str, Version]:
    found: dict[str, Version] = {}
    for line in (LOCKS / name).read_text().splitlines():
        match = PIN.match(line)
        if match:
            found[canonicalize_name(match.group(1))] = Version(match.group(2))
    return found


def requirements_of(*extras: str) -> list[Requirement]:
    project = PYPROJECT["project"]
    lines = list(project["dependencies"])
    for extra in extras:
        lines += project["optional-dependencies"][extra]
    return [Requirement(line) for line in lines]


def build_requirements() -> list[Requirement]:
    return [Requirement(line) for line in PYPROJECT["build-system"]["requires"]]


def assert_satisfied(lock: str, wanted: list[Requirement]) -> None:
    locked = pins(lock)
    for requirement in wanted:
        if requirement.marker is not None and not requirement.marker.evaluate(ENVIRONMENT):
            continue
        name = canonicalize_name(requirement.name)
        assert name in locked, f"{name} ({requirement}) is not in {lock}: run `make lock`"
        assert requirement.specifier.contains(locked[name], prereleases=True), (
            f"{lock} pins {name}=={locked[name]}, outside pyproject.toml's {requirement}: "
            "run `make lock`"
        )


def test_dev_lock_satisfies_the_runtime_build_and_check_requirements() -> None:
    assert_satisfied("dev.txt", requirements_of("test", "can", "plot", "view"))
    assert_satisfied("dev.txt", build_requirements())


def test_bench_lock_satisfies_the_bench_extra_at_the_dev_versions() -> None:
    assert_satisfied("bench.txt", requirements_of("bench"))
    dev, bench = pins("dev.txt"), pins("bench.txt")
    differ = {n: (dev[n], bench[n]) for n in dev.keys() & bench.keys() if dev[n] != bench[n]}
    assert not differ, f"bench.txt and dev.txt pin different versions: {differ}"


def requirements_in(name: str) -> list[Requirement]:
    lines = (LOCKS / name).read_text().splitlines()
    return [Requirement(line.split("#")[0]) for line in lines if line.split("#")[0].strip()]


@pytest.mark.parametrize(
    ("lock", "inputs"),
    [
        ("dev.txt", ["dev.in", "build-dynamic.in"]),
        ("build.txt", ["build-dynamic.in"]),
        ("tools.txt", ["tools.in"]),
        ("uv.txt", ["uv.in"]),
    ],
)
def test_each_lock_satisfies_its_inputs(lock: str, inputs: list[str]) -> None:
    for name in inputs:
        assert_satisfied(lock, requirements_in(name))


@pytest.mark.parametrize("lock", ["tools.txt", "build.txt", "bench.txt"])
def test_a_package_has_one_version_in_every_lock(lock: str) -> None:
    dev = pins("dev.txt")
    differ = {n: (str(v), str(dev[n])) for n, v in pins(lock).items() if n in dev and dev[n] != v}
    assert not differ, f"{lock} and dev.txt pin different versions (name: theirs, dev's): {differ}"


def test_build_constraints_pin_every_build_requirement_as_dev_does() -> None:
    assert_satisfied("build.txt", build_requirements())
    dev = pins("dev.txt")
    for name, version in pins("build.txt").items():
        assert dev.get(name) == version, f"build.txt: {name}=={version}, dev.txt: {dev.get(name)}"
    lines = [line for line in (LOCKS / "build.txt").read_text().splitlines() if line[:1].isalnum()]
    loose = [line for line in lines if not PIN.match(line)]
    assert not loose, f"build.txt has requirements that are not exact pins: {loose}"
    # The build's whole closure is pinned: the build requirements and, by dev.txt's "via"
    # notes, every package that one of them (or one of theirs) pulls in.
    closure: set[str] = {canonicalize_name(r.name) for r in build_requirements()}
    closure |= {canonicalize_name(r.name) for r in requirements_in("build-dynamic.in")}
    parents = via("dev.txt")
    grown = True
    while grown:
        more = {n for n, ps in parents.items() if ps & closure} - closure
        closure |= more
        grown = bool(more)
    missing = closure - set(pins("build.txt"))
    assert not missing, f"build.txt leaves these build dependencies unpinned: {sorted(missing)}"


def via(lock: str) -> dict[str, set[str]]:
    """Each pinned package of a uv lock and the packages its "# via" note names."""
    found: dict[str, set[str]] = {}
    name = ""
    for line in (LOCKS / lock).read_text().splitlines():
        match = PIN.match(line)
        if match:
            name = canonicalize_name(match.group(1))
            found[name] = set()
        elif name and line.lstrip().startswith("#"):
            words = line.strip().lstrip("#").split()
            if words[:1] == ["via"]:
                words = words[1:]
            if len(words) == 1 and re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9._-]*", words[0]):
                found[name].add(canonicalize_name(words[0]))
    return found


@pytest.mark.parametrize("lock", ["dev.txt", "tools.txt", "bench.txt", "uv.txt"])
def test_every_pin_is_exact_and_hashed(lock: str) -> None:
    text = (LOCKS / lock).read_text()
    entries = re.split(r"\n(?=[A-Za-z0-9])", text.split("\n", 2)[2])
    named = [e for e in entries if PIN.match(e)]
    assert named, f"{lock} pins nothing"
    for entry in named:
        assert "--hash=sha256:" in entry, f"{lock}: {entry.splitlines()[0]} has no hash"
    lines = [line for line in text.splitlines() if re.match(r"^[A-Za-z0-9]", line)]
    loose = [line for line in lines if not PIN.match(line)]
    assert not loose, f"{lock} has requirements that are not exact pins: {loose}"


def test_the_tools_that_judge_the_code_are_locked() -> None:
    dev = pins("dev.txt")
    for tool in ("mypy", "ruff", "pytest", "hypothesis", "nanobind", "scikit-build-core", "pip"):
        assert canonicalize_name(tool) in dev, f"{tool} is not locked in dev.txt"
    tools = pins("tools.txt")
    for tool in ("auditwheel", "patchelf", "scikit-build-core", "pip"):
        assert canonicalize_name(tool) in tools, f"{tool} is not locked in tools.txt"
    assert "uv" in pins("uv.txt")


def load_ci(name: str) -> ModuleType:
    spec = importlib.util.spec_from_file_location(f"ci_{name}", ROOT / ".ci" / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_uv_gets_what_pip_config_says() -> None:
    uv = load_ci("uv")
    env = uv.uv_environment(
        {
            "index-url": "https://mirror.example/simple",
            "extra-index-url": "file:///opt/a/simple file:///opt/b/simple",
            "find-links": "/opt/wheels /srv/more",
            "constraint": "/etc/c1.txt /etc/c2.txt",
            "cert": "/etc/ssl/ca.pem",
            "default-timeout": "180",
            "no-index": "false",
            "disable-pip-version-check": "1",
        }
    )
    assert env == {
        "UV_INDEX_STRATEGY": "unsafe-best-match",
        "UV_DEFAULT_INDEX": "https://mirror.example/simple",
        "UV_EXTRA_INDEX_URL": "file:///opt/a/simple file:///opt/b/simple",
        "UV_FIND_LINKS": "/opt/wheels,/srv/more",
        "UV_CONSTRAINT": "/etc/c1.txt /etc/c2.txt",
        "SSL_CERT_FILE": "/etc/ssl/ca.pem",
        "UV_HTTP_TIMEOUT": "180",
    }
    assert uv.uv_environment({"no-index": "true"})["UV_NO_INDEX"] == "1"


def test_pip_settings_prefer_the_environment_to_the_files(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import sys

    config = tmp_path / "pip.conf"
    config.write_text("[global]\nfind-links = /from/file\nextra-index-url = file:///x y\n")
    monkeypatch.setenv("PIP_CONFIG_FILE", str(config))
    monkeypatch.setenv("PIP_FIND_LINKS", "/from/env")
    settings = load_ci("uv").pip_settings(sys.executable)
    assert settings["find-links"] == "/from/env"
    assert settings["extra-index-url"] == "file:///x y"


def test_lock_diff_lists_added_removed_and_changed_pins(tmp_path: Path) -> None:
    diff = load_ci("lock_diff")
    old = tmp_path / "old.txt"
    old.write_text("mypy==1.20.2 \\\n    --hash=sha256:00\nruff==0.6.0\nold-one==1.0\n")
    new = tmp_path / "new.txt"
    new.write_text("mypy==2.5.0 \\\n    --hash=sha256:11\nruff==0.6.0\nNew_One[x]==2.0\n")
    assert diff.changes(diff.pins(old), diff.pins(new)) == [
        ("mypy", "1.20.2", "2.5.0"),
        ("new-one", "-", "2.0"),
        ("old-one", "1.0", "-"),
    ]
    assert diff.pins(tmp_path / "absent.txt") == {}


def test_several_line_and_quoted_pip_values_reach_uv_whole(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import sys

    config = tmp_path / "pip.conf"
    config.write_text(
        "[global]\n"
        "extra-index-url =\n    https://a.example/simple\n    https://b.example/simple\n"
        "index-url = https://u:p'a\"ss@c.example/simple\n"
        "only-binary = :all:\n"
        "[install]\nrequire-hashes = true\n"
    )
    monkeypatch.setenv("PIP_CONFIG_FILE", str(config))
    uv = load_ci("uv")
    settings = uv.pip_settings(sys.executable)
    env = uv.uv_environment(settings)
    assert env["UV_EXTRA_INDEX_URL"] == "https://a.example/simple https://b.example/simple"
    assert env["UV_DEFAULT_INDEX"] == "https://u:p'a\"ss@c.example/simple"
    assert env["UV_REQUIRE_HASHES"] == "1"
    assert uv.uv_flags(settings, ["pip", "install", "x"]) == ["--only-binary", ":all:"]
    assert uv.uv_flags(settings, ["venv", "x"]) == []


@pytest.mark.parametrize("script", ["run", "lock", "install-check", "upgrade-check"])
def test_ci_scripts_parse(script: str) -> None:
    # .ci/install-check once had an apostrophe in a ${VAR:?message}: a quote that bash
    # read to the end of the file, so CI failed at its last phase.
    import subprocess

    checked = subprocess.run(
        ["bash", "-n", str(ROOT / ".ci" / script)], capture_output=True, text=True, check=False
    )
    assert checked.returncode == 0, checked.stderr
