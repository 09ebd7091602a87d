"""The public face: a flat, sorted, importable __all__."""

from __future__ import annotations

import cukekin


def test_all_is_sorted_and_unique() -> None:
    assert list(cukekin.__all__) == sorted(cukekin.__all__)
    assert len(set(cukekin.__all__)) == len(cukekin.__all__)


def test_every_name_in_all_exists() -> None:
    for name in cukekin.__all__:
        assert hasattr(cukekin, name), name


def test_star_import() -> None:
    namespace: dict[str, object] = {}
    exec("from cukekin import *", namespace)
    assert set(cukekin.__all__) <= set(namespace)


def test_errors_share_one_root() -> None:
    for name in cukekin.__all__:
        obj = getattr(cukekin, name)
        if isinstance(obj, type) and issubclass(obj, Exception):
            assert issubclass(obj, cukekin.CukekinError), name
    assert cukekin.CukekinError.__bases__ == (Exception,)  # which are ValueErrors: test_errors
