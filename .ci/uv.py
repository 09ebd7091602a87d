"""Run uv with this machine's pip settings: ``python .ci/uv.py UV PIP [uv arguments...]``.

uv reads no pip configuration, and this project's locks and installs must see the
indexes, find-links folders, constraints, certificate and timeout that ``pip`` sees here
(pip.conf files and ``PIP_*`` variables: ``pip config list`` merges them, the variables
first). Each is passed on in the ``UV_*`` variable of the same meaning, unless that
variable is already set (constraints only where a lock is made, not where one is
installed with ``--require-hashes``), and uv picks the best version across all indexes as pip does
(``unsafe-best-match``: uv's default would stop at the first index that has the name).

UV is the uv executable, PIP the python whose ``pip config list`` is read.
"""

from __future__ import annotations

import os
import shlex
import subprocess
import sys

# pip's option -> (uv's variable, how uv separates several values).
_OPTIONS = {
    "index-url": ("UV_DEFAULT_INDEX", None),
    "extra-index-url": ("UV_EXTRA_INDEX_URL", " "),
    "find-links": ("UV_FIND_LINKS", ","),
    "constraint": ("UV_CONSTRAINT", " "),
    "build-constraint": ("UV_BUILD_CONSTRAINT", " "),
    "no-index": ("UV_NO_INDEX", None),
    "cert": ("SSL_CERT_FILE", None),
    "default-timeout": ("UV_HTTP_TIMEOUT", None),
    "timeout": ("UV_HTTP_TIMEOUT", None),
    "trusted-host": ("UV_INSECURE_HOST", " "),
    "proxy": ("HTTPS_PROXY", None),
}
# A value set in a narrower place wins: the environment, then pip's install section.
_SECTIONS = (":env:", "install", "global")


def pip_settings(python: str) -> dict[str, str]:
    """The merged ``pip config list`` of ``python``: option -> value, narrowest place first."""
    listed = subprocess.run(
        [python, "-m", "pip", "config", "list"], check=True, capture_output=True, text=True
    ).stdout
    found: dict[tuple[str, str], str] = {}
    for line in listed.splitlines():
        key, sep, value = line.partition("=")
        section, dot, option = key.rpartition(".")
        if sep and dot:
            found[section, option] = " ".join(shlex.split(value))
    settings: dict[str, str] = {}
    for section in reversed(_SECTIONS):
        settings.update({o: v for (s, o), v in found.items() if s == section})
    return settings


def uv_environment(settings: dict[str, str]) -> dict[str, str]:
    """The ``UV_*`` variables that say to uv what ``settings`` say to pip."""
    env = {"UV_INDEX_STRATEGY": "unsafe-best-match"}
    for option, value in settings.items():
        if option not in _OPTIONS:
            continue
        variable, separator = _OPTIONS[option]
        if option == "no-index":
            value = "1" if value.lower() in ("1", "true", "yes", "on") else ""
        elif separator is not None:
            value = separator.join(value.split())
        if value:
            env[variable] = value
    return env


def main() -> None:
    """Run ``UV args...`` with the pip settings of ``PIP`` (this script's two arguments)."""
    uv, python, *args = sys.argv[1:]
    env = dict(os.environ)
    settings = uv_environment(pip_settings(python))
    if "--require-hashes" in args:
        # Installing a lock: its pins were resolved under these constraints already
        # (`make lock`), and uv's hash mode takes no unpinned line such as a cap.
        settings.pop("UV_CONSTRAINT", None)
        settings.pop("UV_BUILD_CONSTRAINT", None)
    for variable, value in settings.items():
        env.setdefault(variable, value)
    os.execve(uv, [uv, *args], env)


if __name__ == "__main__":
    main()
