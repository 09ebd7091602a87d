"""Run uv with this machine's pip settings: ``python .ci/uv.py UV PIP [uv arguments...]``.

uv reads no pip configuration, and this project's locks and installs must see the
indexes, find-links folders, constraints, certificate and timeout that ``pip`` sees here
(pip.conf files and ``PIP_*`` variables: ``pip config list`` merges them, the variables
first). Each is passed on in the ``UV_*`` variable of the same meaning (``only-binary``
and ``no-binary`` as flags of uv's pip commands), unless that
variable is already set (constraints only where a lock is made, not where one is
installed with ``--require-hashes``), and uv picks the best version across all indexes as pip does
(``unsafe-best-match``: uv's default would stop at the first index that has the name).

UV is the uv executable, PIP the python whose ``pip config list`` is read. pip options
with no uv counterpart that changes what is installed here (``user``, ``src``, ...) are
not passed on.
"""

from __future__ import annotations

import ast
import os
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
    "client-cert": ("SSL_CLIENT_CERT", None),
    "retries": ("UV_HTTP_RETRIES", None),
    "require-hashes": ("UV_REQUIRE_HASHES", None),
    "pre": ("UV_PRERELEASE", None),
}
# pip options that are yes/no switches.
_SWITCHES = {"no-index", "require-hashes", "pre"}
# pip options that uv takes only as flags of its pip subcommands (no variable).
_FLAGS = ("only-binary", "no-binary")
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
            # pip prints each value as a Python literal (repr): quotes, backslashes and the
            # new lines of a several-line value (one index a line) come back as written.
            try:
                text = ast.literal_eval(value)
            except (SyntaxError, ValueError):
                text = value
            found[section, option] = " ".join(str(text).split())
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
        if option in _SWITCHES:
            on = value.lower() in ("1", "true", "yes", "on")
            value = ("allow" if option == "pre" else "1") if on else ""
        elif option == "cert" and os.path.isdir(value):
            variable = "SSL_CERT_DIR"
        elif separator is not None:
            value = separator.join(value.split())
        if value:
            env[variable] = value
            if option == "proxy":
                env["HTTP_PROXY"] = value
    return env


def uv_flags(settings: dict[str, str], args: list[str]) -> list[str]:
    """The flags that say to uv's ``pip install/sync/compile`` what pip's binary options say."""
    if len(args) < 2 or args[0] != "pip" or args[1] not in ("install", "sync", "compile"):
        return []
    flags = []
    for option in _FLAGS:
        for value in settings.get(option, "").replace(",", " ").split():
            flags += [f"--{option}", value]
    return flags


def main() -> None:
    """Run ``UV args...`` with the pip settings of ``PIP`` (this script's two arguments)."""
    uv, python, *args = sys.argv[1:]
    env = dict(os.environ)
    pip = pip_settings(python)
    settings = uv_environment(pip)
    args = args[:2] + uv_flags(pip, args) + args[2:]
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
