"""The errors of :mod:`limbkit.devices`: one for bytes that do not decode, a few for devices that misbehave.

Every decoder and importer in :mod:`limbkit.devices` reports input that does not follow the device's format
(wrong length, unknown report id, bad checksum, unreadable line, unsafe archive member) by raising
:class:`DecodeError`, never ``IndexError``, ``struct.error`` or similar. Callers that read untrusted bytes (a
serial port, a HID device, a file from a phone) therefore need to catch exactly one exception type.
:class:`RecordError` is what ``limbkit record`` and ``limbkit repair`` report: a device specification, a start or a
write that failed.
"""

from __future__ import annotations


class DecodeError(ValueError):
    """Bytes or text that do not follow the expected device format.

    The message names what was being decoded (report, field, file and line) and what was wrong with it.
    It subclasses ``ValueError`` so code that already guards numeric parsing with ``except ValueError`` keeps
    working.
    """


class TransportError(OSError):
    """A device could not be opened, read or written (as opposed to bytes that do not decode)."""


class DeviceNotFound(TransportError):
    """No device matched; the message says what was looked for and how to make the device visible."""


class DeviceDisconnected(TransportError):
    """The device went away while it was being read (unplugged, out of Bluetooth range, powered off)."""


class DeviceProtocolError(TransportError):
    """The device answered, but not as its protocol says (no acknowledge, wrong reply, timeout in a dialogue)."""


class RecordError(RuntimeError):
    """A recording could not start or a device specification is wrong; the message says which and why."""


__all__ = [
    "DecodeError",
    "TransportError",
    "DeviceNotFound",
    "DeviceDisconnected",
    "DeviceProtocolError",
    "RecordError",
]
