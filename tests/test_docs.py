"""The docs stay true: the API page is generated, every public name is on it, figures exist."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import cukekin
from cukekin import canbus

DOCS = Path(__file__).resolve().parents[1] / "docs"
sys.path.insert(0, str(DOCS))

import make_api  # type: ignore[import-not-found]  # noqa: E402


def test_api_page_is_what_the_generator_makes() -> None:
    assert (DOCS / "api.md").read_text() == make_api.render(), "run `make api` and commit"


def test_every_public_name_is_documented() -> None:
    text = (DOCS / "api.md").read_text()
    for name in cukekin.__all__:
        assert f"### `{name}" in text, name
    for name in canbus.__all__:
        assert f"### `canbus.{name}" in text, name


def test_every_image_a_page_shows_exists() -> None:
    for page in DOCS.glob("*.md"):
        for image in re.findall(r"!\[[^\]]*\]\(([^)]+)\)", page.read_text()):
            assert (DOCS / image).is_file(), f"{page.name} shows missing {image}"


def test_every_page_is_linked_from_the_index() -> None:
    index = (DOCS / "index.md").read_text()
    for page in DOCS.glob("*.md"):
        if page.name != "index.md":
            assert f"({page.name})" in index, page.name
