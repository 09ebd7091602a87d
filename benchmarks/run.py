"""Run the asv benchmark classes of benchmarks/ in this interpreter, without asv.

asv builds its own environments (`asv run`); `asv run --python=same --quick`
uses this one. This runner does the same discovery (classes with ``params``,
``setup``, ``time_*``, ``track_*``, ``teardown``) and prints medians and
ratios, so `make bench` works with only the project installed.

Usage: python benchmarks/run.py [--filter REGEX] [--json FILE]
"""

from __future__ import annotations

import argparse
import importlib
import inspect
import itertools
import json
import platform
import re
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from benchmarks._timing import median_seconds  # noqa: E402


def _cases(cls: type) -> list[tuple[Any, ...]]:
    params = getattr(cls, "params", None)
    if params is None:
        return [()]
    if params and not isinstance(params[0], list):
        params = [params]
    return list(itertools.product(*params))


def main() -> int:
    """Discover and run the benchmarks; print one line per measurement."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--filter", default="", help="regex on Class.method(params)")
    parser.add_argument("--json", help="write the results to this file")
    args = parser.parse_args()
    pattern = re.compile(args.filter)
    results: list[dict[str, Any]] = []
    print(f"# {platform.processor() or platform.machine()}, Python {platform.python_version()}")
    for path in sorted((ROOT / "benchmarks").glob("bench_*.py")):
        module = importlib.import_module(f"benchmarks.{path.stem}")
        for _, cls in inspect.getmembers(module, inspect.isclass):
            if cls.__module__ != module.__name__:
                continue
            methods = [m for m in dir(cls) if m.startswith(("time_", "track_"))]
            for case in _cases(cls):
                label = ", ".join(
                    f"{n}={v}" for n, v in zip(getattr(cls, "param_names", []), case, strict=False)
                )
                wanted = [m for m in methods if pattern.search(f"{cls.__name__}.{m}({label})")]
                if not wanted:
                    continue
                bench = cls()
                if hasattr(bench, "setup"):
                    bench.setup(*case)
                for name in wanted:
                    method = getattr(bench, name)
                    if name.startswith("time_"):
                        value = median_seconds(lambda m=method, c=case: m(*c), repeat=5)
                        unit = "s"
                    else:
                        value = float(method(*case))
                        unit = getattr(method, "unit", "")
                    results.append(
                        {
                            "benchmark": f"{cls.__name__}.{name}",
                            "params": label,
                            "value": value,
                            "unit": unit,
                        }
                    )
                    print(f"{cls.__name__}.{name}({label}): {value:.4g} {unit}", flush=True)
                if hasattr(bench, "teardown"):
                    bench.teardown(*case)  # raises if the output was wrong
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
