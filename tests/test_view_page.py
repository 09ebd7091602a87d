"""The exported page's frame ticker: where it goes in viser's page (its effect in a browser is
tested in test_view_browser.py)."""

from __future__ import annotations

from pathlib import Path

import pytest

from cukekin import CukekinError
from cukekin.view._page import FRAME_TICKER, frame_ticked

PAGE = "<!doctype html><html><head><title>t</title><script>a()</script><script>b()</script>"


def test_the_ticker_runs_before_the_first_script() -> None:
    page = frame_ticked(PAGE)
    assert page.count(FRAME_TICKER) == 1
    assert page.index(FRAME_TICKER) < page.index("<script>a()")
    assert page.replace(FRAME_TICKER, "") == PAGE


def test_the_ticker_goes_in_once() -> None:
    assert frame_ticked(frame_ticked(PAGE)) == frame_ticked(PAGE)


@pytest.mark.parametrize("page", ["", "<html><head></head><body>no client</body></html>"])
def test_a_page_without_a_script_is_refused(page: str) -> None:
    with pytest.raises(CukekinError, match="no <script>"):
        frame_ticked(page)


def test_the_clis_page_carries_the_ticker_before_visers_client(exported_page: Path) -> None:
    text = exported_page.read_text()
    assert text.count(FRAME_TICKER) == 1
    ticker = text.index(FRAME_TICKER)
    assert ticker < text.index("<script data-p=")  # viser's compressed client
    assert ticker < text.index("__VISER_EMBED_DATA__")
