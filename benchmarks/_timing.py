"""Timing helper shared by the track_* benchmarks (median of repeats)."""

from __future__ import annotations

from cukekin.app.bench import median_seconds

__all__ = ["median_seconds"]
