"""What changed between two folders of locks: ``python .ci/lock_diff.py OLD NEW``.

Prints, for each ``*.txt`` lock of OLD or NEW, the packages whose pinned version differs from
OLD's (added, removed or changed), then the total (`make upgrade-check`).
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

_PIN = re.compile(r"^([A-Za-z0-9_.\-]+)(?:\[[^\]]*\])?==([^\s\\;]+)")


def pins(path: Path) -> dict[str, str]:
    """The ``name==version`` pins of a lock file (an absent file pins nothing)."""
    found: dict[str, str] = {}
    if path.exists():
        for line in path.read_text().splitlines():
            match = _PIN.match(line)
            if match:
                found[re.sub(r"[-_.]+", "-", match.group(1)).lower()] = match.group(2)
    return found


def changes(old: dict[str, str], new: dict[str, str]) -> list[tuple[str, str, str]]:
    """(name, old version or "-", new version or "-") for each pin that differs."""
    names = sorted(old.keys() | new.keys())
    return [(n, old.get(n, "-"), new.get(n, "-")) for n in names if old.get(n) != new.get(n)]


def main() -> int:
    """Print the changes from the OLD folder's locks to the NEW folder's."""
    old_dir, new_dir = (Path(a) for a in sys.argv[1:3])
    total = 0
    names = sorted({p.name for p in (*old_dir.glob("*.txt"), *new_dir.glob("*.txt"))})
    for name in names:
        rows = changes(pins(old_dir / name), pins(new_dir / name))
        total += len(rows)
        gone = "" if (new_dir / name).exists() else " (the lock is gone)"
        print(f"upgrade-check: {name}: {len(rows)} change(s){gone}")
        for name, before, after in rows:
            print(f"  {name:32s} {before:>14s} -> {after}")
    print(f"upgrade-check: {total} change(s) against {old_dir}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
