"""python-can, imported on first use so the core library does not need it."""

from __future__ import annotations

import os
from typing import Any

from .._errors import BusError, InvalidArgumentError, MissingDependency
from .._validate import describe
from ._check import as_name

__all__ = ["as_bus", "can_module", "open_bus", "vcan_available"]


def can_module() -> Any:
    """The ``can`` module of python-can, or a clear error saying how to get it."""
    try:
        import can
    except ImportError as exc:  # pragma: no cover - the can extra is a test dependency
        raise MissingDependency("python-can", "can") from exc
    return can


def as_bus(value: Any, name: str = "bus") -> Any:
    """``value`` if it is a python-can bus (a ``can.BusABC``).

    Args:
        value: The bus.
        name: Argument name, for the message.

    Raises:
        InvalidArgumentError: not a ``can.BusABC``.
    """
    if not isinstance(value, can_module().BusABC):
        raise InvalidArgumentError(name, "a can.BusABC (see canbus.open_bus)", describe(value))
    return value


def open_bus(interface: str = "virtual", channel: str = "cukekin", **kwargs: Any) -> Any:
    """Open a bus: ``virtual`` (in-process, tests and the demo) or ``socketcan``.

    Args:
        interface: A python-can interface name.
        channel: The channel (``vcan0``, ``can0``; any name for ``virtual``).
        **kwargs: Passed to ``can.Bus`` (``bitrate=1_000_000`` for real hardware).

    Raises:
        InvalidArgumentError: ``interface`` or ``channel`` is not a name.
        BusError: python-can cannot open it (unknown interface, no such
            device, a bad option), naming the interface and channel.
    """
    interface = as_name(interface, "interface")
    channel = as_name(channel, "channel")
    can = can_module()
    try:
        return can.Bus(interface=interface, channel=channel, **kwargs)
    except (can.CanError, OSError, ValueError, TypeError, KeyError, ImportError) as exc:
        raise BusError(
            f"cannot open the bus (interface {interface!r}, channel {channel!r}, "
            f"options {sorted(kwargs)}): {type(exc).__name__}: {exc}"
        ) from exc


def vcan_available(name: str = "vcan0") -> bool:
    """Whether a SocketCAN interface ``name`` exists on this machine.

    Args:
        name: The interface name (no path separators).
    """
    name = as_name(name, "name")
    if "/" in name or name in (".", ".."):
        return False
    return os.path.exists(f"/sys/class/net/{name}")
