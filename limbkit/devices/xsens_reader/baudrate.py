"""Finding the baud rate of an MTx or Xbus Master: GoToConfig at each candidate rate until it is acknowledged."""

from __future__ import annotations

import time
from collections.abc import Iterable

from limbkit.devices import xsens
from limbkit.devices.errors import DeviceProtocolError
from limbkit.devices.transport import SerialTransport, Transport

BAUDRATE_CANDIDATES = (115200, 460800, 921600, 230400, 57600, 38400, 19200, 9600)
"""Baud rates tried by :func:`find_baudrate`, most likely first (115200 is the MTx default; the order is that
of the ethz driver's ``find_baudrate``)."""

GO_TO_CONFIG_RESEND_S = 0.1
"""How often GoToConfig is repeated while waiting for its ack, s."""
DIALOGUE_READ_S = 0.05
"""The longest single transport read inside the dialogue, s (keeps its deadlines accurate)."""


def serial_inside(transport: Transport) -> SerialTransport | None:
    """The :class:`SerialTransport` a transport is or wraps (TappedTransport keeps it in ``inner``)."""
    seen = 0
    current: Transport | None = transport
    while current is not None and seen < 8:
        if isinstance(current, SerialTransport):
            return current
        current = getattr(current, "inner", None)
        seen += 1
    return None


def probe_go_to_config(transport: Transport, timeout_s: float) -> bool:
    """Whether the device answers GoToConfig with its ack within ``timeout_s`` at the current baud rate."""
    parser = xsens.XbusStreamParser(bids=(xsens.BID_MASTER,))
    deadline = time.monotonic() + timeout_s
    next_send = 0.0
    while True:
        now = time.monotonic()
        if now >= deadline:
            return False
        if now >= next_send:
            transport.write(xsens.go_to_config())
            next_send = now + GO_TO_CONFIG_RESEND_S
        data = transport.read(min(DIALOGUE_READ_S, max(deadline - now, 0.001)))
        for frame in parser.feed(data):
            if xsens.is_ack(frame, xsens.MID.GO_TO_CONFIG):
                return True
            if frame.mid == xsens.MID.WAKE_UP:
                transport.write(xsens.wake_up_ack())  # keeps a device that just powered up in config mode


def probe_transport(transport: Transport, candidates: Iterable[int], timeout_s: float, device: str = "MTx") -> int:
    """Set each candidate rate on ``transport`` and return the first at which GoToConfig is acknowledged."""
    tried = []
    for baudrate in candidates:
        tried.append(baudrate)
        transport.set_baudrate(baudrate)
        inner = serial_inside(transport)
        if inner is not None:
            inner.discard_input()  # bytes received at the previous rate are noise at this one
        if probe_go_to_config(transport, timeout_s):
            return baudrate
    raise DeviceProtocolError(
        f"GoToConfig (baud-rate detection): {transport.description}: no GoToConfigAck at any of "
        f"{', '.join(str(b) for b in tried)} Bd. Is the {device} powered and connected to this port?"
    )


def find_baudrate(port: str, candidates: Iterable[int] = BAUDRATE_CANDIDATES, *, timeout_s: float = 0.3) -> int:
    """The baud rate at which the MTx (or Xbus Master) on ``port`` answers GoToConfig.

    Opens a :class:`~limbkit.devices.transport.SerialTransport` at each candidate rate in turn, sends
    GoToConfig (repeated every 0.1 s) and returns the first rate that brings GoToConfigAck within
    ``timeout_s``. The device is left in configuration mode.

    Parameters
    ----------
    port : str
        Serial device, e.g. ``/dev/ttyUSB0``.
    candidates : iterable of int
        Rates in Bd, tried in order (default :data:`BAUDRATE_CANDIDATES`).
    timeout_s : float
        How long to wait for the ack at each rate, in seconds.

    Raises
    ------
    DeviceNotFound
        The port cannot be opened.
    DeviceProtocolError
        No candidate rate brought an ack (the message lists the rates tried).
    """
    tried = []
    for baudrate in candidates:
        tried.append(baudrate)
        transport = SerialTransport(port, baudrate)
        with transport:
            transport.discard_input()
            if probe_go_to_config(transport, timeout_s):
                return baudrate
    raise DeviceProtocolError(
        f"GoToConfig (baud-rate detection): serial {port}: no GoToConfigAck at any of "
        f"{', '.join(str(b) for b in tried)} Bd. Is the MTx powered and connected to this port?"
    )
