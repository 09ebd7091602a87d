"""Every output a page shows is what the code prints, not only its stdout doctests.

pytest's ``--doctest-glob=*.md`` compares each ``>>>`` example's stdout. This
file checks the rest of what the pages show:

- a ``>>>`` example whose source says ``# stderr: TEXT`` prints TEXT on stderr
  (``...`` matches anything, as in doctest's ELLIPSIS);
- a shell transcript (``$ cukekin ...`` in a ``sh`` block, optionally fed by
  ``printf '...' |`` and cut by ``| head``) prints the lines shown under it;
- a ``text`` block right after a ``python`` block that is not a doctest is
  what that block prints when run.
"""

from __future__ import annotations

import contextlib
import doctest
import io
import re
import shlex
from pathlib import Path

import pytest

from cukekin.app.cli import main

ROOT = Path(__file__).resolve().parents[1]
PAGES = [*sorted((ROOT / "docs").glob("*.md")), ROOT / "README.md"]
FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.S | re.M)
STDERR = re.compile(r"#\s*stderr:\s*(.+?)\s*$", re.M)


def _blocks(page: Path) -> list[tuple[str, str]]:
    return [(m.group(1), m.group(2)) for m in FENCE.finditer(page.read_text())]


def _matches(shown: str, got: str) -> bool:
    """Whether ``got`` holds ``shown``, ``...`` matching any text."""
    pattern = ".*".join(re.escape(part.strip()) for part in shown.split("..."))
    return re.search(pattern, " ".join(got.split()), re.S) is not None


def _stderr_pages() -> list[Path]:
    return [page for page in PAGES if STDERR.search(page.read_text())]


@pytest.mark.parametrize("page", _stderr_pages(), ids=lambda p: p.name)
def test_what_a_page_says_goes_to_stderr_does(page: Path) -> None:
    parser = doctest.DocTestParser()
    namespace: dict[str, object] = {}
    checked = 0
    for example in parser.get_examples(page.read_text()):
        err = io.StringIO()
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
            exec(compile(example.source, page.name, "single"), namespace)
        claim = next(filter(None, map(STDERR.search, example.source.splitlines())), None)
        if claim is not None:
            assert _matches(claim.group(1), err.getvalue()), (
                f"{page.name} line {example.lineno + 1}: the page says stderr shows "
                f"{claim.group(1)!r}, the code printed {err.getvalue()!r}"
            )
            checked += 1
    assert checked


def _transcripts() -> list[tuple[str, str, list[str]]]:
    """``(page, command, lines shown)`` of each ``$ cukekin`` line that shows output."""
    found = []
    for page in PAGES:
        for lang, body in _blocks(page):
            if lang not in ("sh", "console", "bash"):
                continue
            command: str | None = None
            shown: list[str] = []
            for line in [*body.splitlines(), "$ end"]:
                if line.startswith("$ "):
                    if command is not None and shown:
                        found.append((page.name, command, shown))
                    command, shown = line[2:], []
                elif command is not None:
                    shown.append(line)
    return found


def _run(command: str, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> str:
    """What ``command`` (``[printf ... |] cukekin ... [| head]``) prints."""
    words = shlex.split(command, comments=True)
    stdin = ""
    if words[0] == "printf":
        stdin = words[1].encode().decode("unicode_escape")
        words = words[3:]
    head = None
    if "|" in words:
        cut = words.index("|")
        assert words[cut + 1] == "head", command
        counts = [w for w in words[cut + 2 :] if w.lstrip("-").isdigit()]
        head, words = abs(int(counts[0])) if counts else 10, words[:cut]
    assert words[0] == "cukekin", command
    monkeypatch.setattr("sys.stdin", io.StringIO(stdin))
    capsys.readouterr()
    main(words[1:])
    out = capsys.readouterr().out.splitlines()
    return "\n".join(out if head is None else out[:head])


@pytest.mark.parametrize("page, command, shown", _transcripts(), ids=lambda v: str(v)[:40])
def test_a_shell_transcript_prints_what_it_shows(
    page: str,
    command: str,
    shown: list[str],
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    assert _run(command, monkeypatch, capsys) == "\n".join(shown), f"{page}: $ {command}"


def _scripts() -> list[tuple[str, str, str]]:
    """``(page, code, text shown)`` of each python block followed by a text block."""
    found = []
    for page in PAGES:
        text = page.read_text()
        for first in FENCE.finditer(text):
            if first.group(1) != "python" or first.group(2).lstrip().startswith(">>>"):
                continue
            start = first.end()
            while text[start : start + 1].isspace():
                start += 1
            after = FENCE.match(text, start)
            if after is not None and after.group(1) == "text":
                found.append((page.name, first.group(2), after.group(2)))
    return found


@pytest.mark.parametrize("page, code, shown", _scripts(), ids=lambda v: str(v)[:30])
def test_a_script_prints_the_text_block_after_it(page: str, code: str, shown: str) -> None:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(compile(code, page, "exec"), {})
    assert out.getvalue() == shown, page


def test_the_checks_find_what_the_pages_show() -> None:
    assert {p.name for p in _stderr_pages()} >= {"quickstart.md"}
    assert any(page == "README.md" for page, _, _ in _transcripts())
    assert any(page == "README.md" for page, _, _ in _scripts())


def test_a_wrong_claim_is_caught() -> None:
    assert _matches("... the shortest allowed is 2.444 s", "x: the shortest allowed is 2.444 s")
    assert not _matches("... the shortest allowed is 1.283 s", "the shortest allowed is 2.444 s")
