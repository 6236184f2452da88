r"""Transports: how bytes reach a device reader (HID, serial, a replayed capture) and how they are kept.

Every reader in :mod:`limbkit.devices` talks to its device through a :class:`Transport`:

* :class:`HidTransport` -- a HID device through ``hidapi`` (PS Move, Wii Remote). ``read`` returns one input
  report, report id first, as Linux hidraw delivers it.
* :class:`SerialTransport` -- a serial port through ``pyserial`` (Xsens MTx on an FTDI cable). ``read`` returns
  whatever bytes have arrived; framing is the reader's job.
* :class:`ReplayTransport` -- a capture written by :class:`CaptureWriter`, played back with its timing (or as
  fast as the reader asks). A recording's ``sourcedata`` capture replays through it bit for bit.
* the device twins of :mod:`limbkit.devices.twins`, which implement the same interface from simulated samples.

:class:`TappedTransport` wraps any transport and writes every byte in both directions, with host timestamps,
to a capture file: that is how ``limbkit record`` keeps every received byte in ``sourcedata/``.

Capture file format (``.lkcap``, version 1)
-------------------------------------------
One header line ``LIMBKIT-CAPTURE 1 <json>\n``, the JSON holding ``device`` (e.g. ``"mtx"``), ``packet``
(true when each read is one HID report), ``description`` and, for a device twin, ``provenance`` (the
simulation that made the data); then records of a 13-byte little-endian header
``<d B I`` (host time in seconds since the capture started, record kind, payload length) followed by the
payload. The kinds are :class:`RecordKind`. A record cut short by a crash is dropped on reading and reported
(:attr:`Capture.truncated_bytes`), never misread.
"""

from __future__ import annotations

import enum
import json
import os
import struct
import threading
import time
from abc import ABC, abstractmethod
from dataclasses import dataclass, field
from pathlib import Path
from typing import BinaryIO

from limbkit.devices.errors import DecodeError, DeviceDisconnected, DeviceNotFound, TransportError

CAPTURE_MAGIC = b"LIMBKIT-CAPTURE 1 "
_RECORD_HEADER = struct.Struct("<dBI")
MAX_RECORD_PAYLOAD = 1 << 20
"""Largest payload a capture record may announce (1 MiB); a larger length means a corrupt file."""


class RecordKind(enum.IntEnum):
    """What a capture record holds."""

    READ = 1
    """Bytes the device sent (one HID report, or a chunk of a serial stream)."""
    WRITE = 2
    """Bytes the host sent (an output report or serial command)."""
    FEATURE_REQUEST = 3
    """A HID get-feature request: payload = report id (1 byte) + requested length (u16 LE)."""
    FEATURE_REPLY = 4
    """The device's answer to the preceding FEATURE_REQUEST."""
    FEATURE_SEND = 5
    """A HID set-feature report the host sent."""
    BAUDRATE = 6
    """The host changed the serial baud rate: payload = u32 LE."""
    DISCONNECT = 7
    """The device went away (payload: the error message, UTF-8)."""


# ----------------------------------------------------------------------------------------------------------------
# The interface
# ----------------------------------------------------------------------------------------------------------------


class Transport(ABC):
    """A connection to one device.

    Attributes
    ----------
    description : str
        What the transport is connected to, for messages (e.g. ``"hid /dev/hidraw3 (054c:03d5)"``).
    packet : bool
        True when each :meth:`read` returns exactly one report (HID); False for a byte stream (serial).
    """

    description: str = "transport"
    packet: bool = True

    @abstractmethod
    def read(self, timeout_s: float) -> bytes:
        """Bytes from the device: one report (packet transports) or what has arrived (streams).

        Returns ``b""`` when nothing arrived within ``timeout_s``. Raises :class:`DeviceDisconnected` when the
        device has gone away.
        """

    @abstractmethod
    def write(self, data: bytes) -> None:
        """Send bytes (an output report with its id first, or serial bytes)."""

    def get_feature_report(self, report_id: int, length: int) -> bytes:
        """HID get-feature: the report (id first) of at most ``length`` bytes."""
        raise TransportError(f"{self.description}: feature reports need a HID transport")

    def send_feature_report(self, data: bytes) -> None:
        """HID set-feature with ``data`` (report id first)."""
        raise TransportError(f"{self.description}: feature reports need a HID transport")

    def set_baudrate(self, baudrate: int) -> None:
        """Change the serial baud rate (serial transports only)."""
        raise TransportError(f"{self.description}: only a serial transport has a baud rate")

    def close(self) -> None:  # noqa: B027 - a transport with nothing to release keeps this no-op
        """Release the device. Closing twice is harmless."""

    def __enter__(self) -> Transport:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


# ----------------------------------------------------------------------------------------------------------------
# HID (hidapi)
# ----------------------------------------------------------------------------------------------------------------

UDEV_RULES = {
    "psmove": (
        "/etc/udev/rules.d/99-limbkit-psmove.rules",
        "# Sony PlayStation Move (CECH-ZCM1 054c:03d5, CECH-ZCM2 054c:0c5e), USB and Bluetooth\n"
        'KERNEL=="hidraw*", KERNELS=="0003:054C:03D5.*", MODE="0660", TAG+="uaccess"\n'
        'KERNEL=="hidraw*", KERNELS=="0005:054C:03D5.*", MODE="0660", TAG+="uaccess"\n'
        'KERNEL=="hidraw*", KERNELS=="0003:054C:0C5E.*", MODE="0660", TAG+="uaccess"\n'
        'KERNEL=="hidraw*", KERNELS=="0005:054C:0C5E.*", MODE="0660", TAG+="uaccess"\n',
    ),
    "wiimote": (
        "/etc/udev/rules.d/99-limbkit-wiimote.rules",
        "# Nintendo Wii Remote (057e:0306) and Wii Remote Plus (057e:0330), Bluetooth\n"
        'KERNEL=="hidraw*", KERNELS=="0005:057E:0306.*", MODE="0660", TAG+="uaccess"\n'
        'KERNEL=="hidraw*", KERNELS=="0005:057E:0330.*", MODE="0660", TAG+="uaccess"\n',
    ),
}
"""Per device kind: where to install the udev rule and its text (hidraw access for the logged-in user)."""


def udev_hint(kind: str) -> str:
    """How to give the current user access to a HID device kind's hidraw nodes."""
    path, rules = UDEV_RULES[kind]
    return (
        f"On Linux, give your user access to the device with a udev rule: write\n{rules}to {path}, then run "
        f"'sudo udevadm control --reload-rules && sudo udevadm trigger' and reconnect the device."
    )


@dataclass(frozen=True)
class HidDeviceInfo:
    """One entry of :func:`enumerate_hid`."""

    path: bytes
    vendor_id: int
    product_id: int
    serial_number: str
    product: str
    interface_number: int

    @property
    def label(self) -> str:
        """The device in one line for messages: product, vendor:product ids, path and serial."""
        return (
            f"{self.product or 'HID device'} {self.vendor_id:04x}:{self.product_id:04x} "
            f"at {self.path.decode(errors='replace')}"
            + (f" (serial {self.serial_number})" if self.serial_number else "")
        )


def _hid_module():
    try:
        import hid  # hidapi is needed only for a HID device; serial and replay work without it
    except ImportError as error:  # the hidapi wheel bundles libhidapi; a failure here is an install problem
        raise TransportError(
            f"the 'hidapi' package is not usable ({error}); install limbkit's environment.txt"
        ) from error
    return hid


def enumerate_hid(vendor_id: int, product_ids: tuple[int, ...]) -> list[HidDeviceInfo]:
    """HID devices with this vendor id and one of these product ids, in hidapi's order."""
    hid = _hid_module()
    found = []
    for entry in hid.enumerate(vendor_id, 0):
        if entry.get("product_id") not in product_ids:
            continue
        found.append(
            HidDeviceInfo(
                path=entry.get("path") or b"",
                vendor_id=int(entry.get("vendor_id", 0)),
                product_id=int(entry.get("product_id", 0)),
                serial_number=entry.get("serial_number") or "",
                product=entry.get("product_string") or "",
                interface_number=int(entry.get("interface_number", -1)),
            )
        )
    return found


def _hidraw_nodes_without_access() -> list[str]:
    """Hidraw nodes this process may not open: the usual cause of 'no device found' on Linux."""
    nodes = sorted(str(p) for p in Path("/dev").glob("hidraw*"))
    return [n for n in nodes if not os.access(n, os.R_OK | os.W_OK)]


def find_hid(
    kind: str, vendor_id: int, product_ids: tuple[int, ...], *, serial: str | None = None, index: int = 0
) -> HidDeviceInfo:
    """The ``index``-th device of a kind (or the one with ``serial``); :class:`DeviceNotFound` says why not."""
    found = enumerate_hid(vendor_id, product_ids)
    if serial is not None:
        found = [d for d in found if d.serial_number.lower() == serial.lower()]
    if index < len(found):
        return found[index]
    wanted = " or ".join(f"{vendor_id:04x}:{p:04x}" for p in product_ids)
    what = f"{kind} HID device {wanted}" + (f" with serial {serial}" if serial else "")
    message = (
        f"no {what} found" if not found else f"only {len(found)} {what} found, device number {index + 1} was asked for"
    )
    denied = _hidraw_nodes_without_access()
    if denied:
        message += (
            f"; this user may not open {', '.join(denied)}, so a connected device would be invisible. "
            + udev_hint(kind)
        )
    else:
        message += ". Check that it is paired and connected (Bluetooth) or plugged in (USB); " + udev_hint(kind)
    raise DeviceNotFound(message)


class HidTransport(Transport):
    """A HID device opened through ``hidapi`` by its path (see :func:`find_hid`)."""

    packet = True

    def __init__(self, info: HidDeviceInfo, *, max_report_length: int = 64) -> None:
        hid = _hid_module()
        self.info = info
        self.description = f"hid {info.label}"
        self._max = max_report_length
        self._device = hid.device()
        try:
            self._device.open_path(info.path)
        except OSError as error:
            raise TransportError(
                f"cannot open {self.description}: {error}. "
                + (
                    udev_hint("psmove" if info.vendor_id == 0x054C else "wiimote")
                    if info.vendor_id in (0x054C, 0x057E)
                    else ""
                )
            ) from error
        self._open = True

    def read(self, timeout_s: float) -> bytes:
        """One input report (report id first), ``b""`` when none arrived within ``timeout_s``."""
        try:
            data = self._device.read(self._max, max(int(timeout_s * 1000), 1))
        except (OSError, ValueError) as error:
            raise DeviceDisconnected(f"{self.description}: read failed ({error})") from error
        return bytes(data)

    def write(self, data: bytes) -> None:
        """Send an output report (report id first)."""
        try:
            written = self._device.write(bytes(data))
        except (OSError, ValueError) as error:
            raise DeviceDisconnected(f"{self.description}: write failed ({error})") from error
        if written < 0:
            raise DeviceDisconnected(f"{self.description}: write of {len(data)} bytes failed")

    def get_feature_report(self, report_id: int, length: int) -> bytes:
        """HID get-feature of report ``report_id``: at most ``length`` bytes, id first."""
        try:
            return bytes(self._device.get_feature_report(report_id, length))
        except (OSError, ValueError) as error:
            # not necessarily a disconnect: a PS Move over Bluetooth refuses its calibration report
            raise TransportError(
                f"{self.description}: get feature report 0x{report_id:02x} failed ({error})"
            ) from error

    def send_feature_report(self, data: bytes) -> None:
        """HID set-feature with ``data`` (report id first)."""
        try:
            self._device.send_feature_report(bytes(data))
        except (OSError, ValueError) as error:
            raise DeviceDisconnected(f"{self.description}: send feature report failed ({error})") from error

    def close(self) -> None:
        """Close the hidapi device; closing twice is harmless."""
        if self._open:
            self._open = False
            self._device.close()


# ----------------------------------------------------------------------------------------------------------------
# Serial (pyserial)
# ----------------------------------------------------------------------------------------------------------------


class SerialTransport(Transport):
    """A serial port through ``pyserial``: 8 data bits, no parity, 1 stop bit, no flow control."""

    packet = False

    def __init__(self, port: str, baudrate: int = 115200) -> None:
        try:
            import serial  # pyserial is needed only for a serial device; HID and replay work without it
        except ImportError as error:
            raise TransportError(f"the 'pyserial' package is not usable ({error})") from error
        self._serial_module = serial
        self.port = port
        self.description = f"serial {port} at {baudrate} Bd"
        try:
            self._serial = serial.Serial(
                port, baudrate=baudrate, bytesize=8, parity="N", stopbits=1, timeout=0.0, rtscts=False, xonxoff=False
            )
        except (serial.SerialException, OSError, ValueError) as error:
            hint = ""
            if isinstance(error, OSError) or "ermission" in str(error):
                hint = (
                    " On Linux, add your user to the group that owns the port (usually 'dialout': "
                    "'sudo usermod -aG dialout $USER', then log in again)."
                )
            raise DeviceNotFound(f"cannot open serial port {port}: {error}.{hint}") from error

    @property
    def baudrate(self) -> int:
        """The port's current baud rate (Bd)."""
        return int(self._serial.baudrate)

    def read(self, timeout_s: float) -> bytes:
        """What has arrived: waits up to ``timeout_s`` for a first byte, then takes what is buffered."""
        serial = self._serial_module
        try:
            if self._serial.timeout != timeout_s:  # pyserial reconfigures the port on every change
                self._serial.timeout = timeout_s
            first = self._serial.read(1)
            if not first:
                return b""
            waiting = self._serial.in_waiting
            return first + (self._serial.read(waiting) if waiting else b"")
        except (serial.SerialException, OSError) as error:
            raise DeviceDisconnected(f"{self.description}: read failed ({error})") from error

    def write(self, data: bytes) -> None:
        """Send ``data`` and wait until the port has written it."""
        serial = self._serial_module
        try:
            self._serial.write(bytes(data))
            self._serial.flush()
        except (serial.SerialException, OSError) as error:
            raise DeviceDisconnected(f"{self.description}: write failed ({error})") from error

    def set_baudrate(self, baudrate: int) -> None:
        """Switch the port to ``baudrate`` (Bd)."""
        self._serial.baudrate = baudrate
        self.description = f"serial {self.port} at {baudrate} Bd"

    def discard_input(self) -> None:
        """Drop whatever the port has buffered (used between baud-rate probes)."""
        self._serial.reset_input_buffer()

    def close(self) -> None:
        """Close the port; closing twice is harmless."""
        if self._serial.is_open:
            self._serial.close()


# ----------------------------------------------------------------------------------------------------------------
# Captures: writing, reading, replaying
# ----------------------------------------------------------------------------------------------------------------


class CaptureWriter:
    """Appends capture records to a file; thread-safe. Call :meth:`flush` at least once a second.

    With ``exclusive=True`` the file is created and must not exist yet (``O_EXCL``): a recording's capture is
    never written over another one, even by a concurrent recorder. A failed write (a full disk, for instance) is
    kept and raised by the next :meth:`flush` or :meth:`close` as an ``OSError`` naming the file; records after
    it are dropped, so the file stays what was written before the failure (which ``limbkit repair`` closes).
    """

    def __init__(
        self,
        path: str | os.PathLike,
        *,
        device: str,
        packet: bool,
        description: str = "",
        provenance: dict | None = None,
        clock=time.monotonic,
        exclusive: bool = False,
    ) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._clock = clock
        self._start = clock()
        self._lock = threading.Lock()
        self.error: OSError | None = None
        """The first write that failed (named after the file), or None."""
        self._file: BinaryIO = open(self.path, "xb" if exclusive else "wb")  # noqa: SIM115 - closed by close()
        header = {"device": device, "packet": bool(packet), "description": description}
        if provenance:
            header["provenance"] = provenance
        try:
            self._file.write(CAPTURE_MAGIC + json.dumps(header, sort_keys=True).encode() + b"\n")
        except OSError as error:
            self._fail(error)
        self.bytes_written = 0

    def _fail(self, error: OSError) -> None:
        # Called with the lock held (or before the writer is shared). The error is re-raised with the file's
        # name, since a write on an open file says only "No space left on device".
        if self.error is None:
            self.error = OSError(error.errno, error.strerror or str(error), str(self.path))

    def _raise_error(self) -> None:
        if self.error is not None:
            raise self.error

    def add(self, kind: RecordKind, payload: bytes, host_time: float | None = None) -> None:
        """Append one record; ``host_time`` is on the writer's clock (``time.monotonic`` by default)."""
        elapsed = (self._clock() if host_time is None else host_time) - self._start
        with self._lock:
            if self._file.closed or self.error is not None:
                return
            # one write per record: a record is either wholly in the OS's buffers or not at all
            try:
                self._file.write(_RECORD_HEADER.pack(elapsed, int(kind), len(payload)) + bytes(payload))
            except OSError as error:  # raised by flush(): the reader calling add() must not see it as a device's
                self._fail(error)
                return
            self.bytes_written += len(payload)

    def flush(self) -> None:
        """Hand buffered records to the operating system and ask it to put them on disk.

        Raises ``OSError`` (with the file's name) when a write failed since the file was opened.
        """
        with self._lock:
            if not self._file.closed and self.error is None:
                try:
                    self._file.flush()
                    os.fsync(self._file.fileno())
                except OSError as error:
                    self._fail(error)
            self._raise_error()

    def close(self) -> None:
        """Flush, sync and close; raises ``OSError`` (with the file's name) when a write failed."""
        with self._lock:
            if not self._file.closed:
                try:
                    if self.error is None:
                        self._file.flush()
                        os.fsync(self._file.fileno())
                except OSError as error:
                    self._fail(error)
                finally:
                    try:
                        self._file.close()
                    except OSError as error:  # the buffer's last write failed again: nothing more to keep
                        self._fail(error)
            self._raise_error()


@dataclass(frozen=True)
class CaptureRecord:
    """One capture record: host time (s since the capture started), kind and payload."""

    time_s: float
    kind: RecordKind
    payload: bytes


@dataclass
class Capture:
    """A capture file read back: its header and records; :attr:`truncated_bytes` > 0 after a crash."""

    path: Path
    device: str
    packet: bool
    description: str
    records: list[CaptureRecord] = field(default_factory=list)
    truncated_bytes: int = 0
    provenance: dict | None = None
    """For a capture of a device twin: the simulation that produced it (``synthetic``, ``generator``, ``seed``)."""

    def received(self) -> bytes:
        """Every byte the device sent, concatenated."""
        return b"".join(r.payload for r in self.records if r.kind == RecordKind.READ)


def read_capture(path: str | os.PathLike) -> Capture:
    """Read a ``.lkcap`` file; :class:`DecodeError` names the file and byte offset of anything malformed."""
    path = Path(path)
    data = path.read_bytes()
    if not data.startswith(CAPTURE_MAGIC):
        raise DecodeError(f"{path}: not a limbkit capture (it does not start with {CAPTURE_MAGIC!r})")
    end = data.find(b"\n")
    if end < 0:
        raise DecodeError(f"{path}: capture header line is not terminated")
    try:
        header = json.loads(data[len(CAPTURE_MAGIC) : end])
        capture = Capture(
            path=path,
            device=str(header["device"]),
            packet=bool(header["packet"]),
            description=str(header.get("description", "")),
            provenance=header.get("provenance"),
        )
    except (ValueError, KeyError, TypeError) as error:
        raise DecodeError(f"{path}: capture header is not valid ({error})") from None
    offset = end + 1
    while offset < len(data):
        if offset + _RECORD_HEADER.size > len(data):
            capture.truncated_bytes = len(data) - offset
            break
        elapsed, kind, length = _RECORD_HEADER.unpack_from(data, offset)
        if kind not in RecordKind._value2member_map_ or length > MAX_RECORD_PAYLOAD:
            raise DecodeError(f"{path}: byte {offset}: not a capture record (kind {kind}, length {length})")
        start = offset + _RECORD_HEADER.size
        if start + length > len(data):
            capture.truncated_bytes = len(data) - offset
            break
        capture.records.append(CaptureRecord(elapsed, RecordKind(kind), data[start : start + length]))
        offset = start + length
    return capture


class TappedTransport(Transport):
    """A transport whose traffic, both ways, is written to a :class:`CaptureWriter`."""

    def __init__(self, inner: Transport, writer: CaptureWriter) -> None:
        self.inner = inner
        self.writer = writer
        self.description = inner.description
        self.packet = inner.packet

    def read(self, timeout_s: float) -> bytes:
        """Read through the inner transport, capturing what arrived (or the disconnection)."""
        try:
            data = self.inner.read(timeout_s)
        except DeviceDisconnected as error:
            self.writer.add(RecordKind.DISCONNECT, str(error).encode())
            raise
        if data:
            self.writer.add(RecordKind.READ, data)
        return data

    def write(self, data: bytes) -> None:
        """Capture ``data``, then send it through the inner transport."""
        self.writer.add(RecordKind.WRITE, data)
        self.inner.write(data)

    def get_feature_report(self, report_id: int, length: int) -> bytes:
        """Get-feature through the inner transport, capturing the request and the reply."""
        self.writer.add(RecordKind.FEATURE_REQUEST, struct.pack("<BH", report_id, length))
        reply = self.inner.get_feature_report(report_id, length)
        self.writer.add(RecordKind.FEATURE_REPLY, reply)
        return reply

    def send_feature_report(self, data: bytes) -> None:
        """Capture ``data``, then send it as a set-feature through the inner transport."""
        self.writer.add(RecordKind.FEATURE_SEND, data)
        self.inner.send_feature_report(data)

    def set_baudrate(self, baudrate: int) -> None:
        """Change the inner transport's baud rate, then capture the change."""
        self.inner.set_baudrate(baudrate)
        self.writer.add(RecordKind.BAUDRATE, struct.pack("<I", baudrate))

    def close(self) -> None:
        """Close the inner transport (the capture writer is closed by its owner)."""
        self.inner.close()


class ReplayTransport(Transport):
    """Plays a capture back: the device's bytes with their original timing, replies to feature requests.

    Parameters
    ----------
    capture : Capture or path
        What to play.
    speed : float or None
        1.0 plays in real time, 2.0 twice as fast; ``None`` returns every record as soon as it is read.

    Writes from the reader are accepted and kept in :attr:`written` (a replay cannot react to them). When the
    capture is exhausted, :meth:`read` raises :class:`DeviceDisconnected`, as a device that went away would.
    """

    def __init__(
        self, capture: Capture | str | os.PathLike, *, speed: float | None = 1.0, clock=time.monotonic, sleep=time.sleep
    ) -> None:
        self.capture = capture if isinstance(capture, Capture) else read_capture(capture)
        self.packet = self.capture.packet
        self.description = f"replay of {self.capture.path.name} ({self.capture.description})"
        self._reads = [r for r in self.capture.records if r.kind == RecordKind.READ]
        self._features: dict[int, list[bytes]] = {}
        pending: int | None = None
        for record in self.capture.records:
            if record.kind == RecordKind.FEATURE_REQUEST and record.payload:
                pending = record.payload[0]
            elif record.kind == RecordKind.FEATURE_REPLY and pending is not None:
                self._features.setdefault(pending, []).append(record.payload)
                pending = None
        self._speed = speed
        self._clock = clock
        self._sleep = sleep
        self._next = 0
        self._start: float | None = None
        self._t0 = self._reads[0].time_s if self._reads else 0.0
        self.written: list[bytes] = []

    def read(self, timeout_s: float) -> bytes:
        """The next captured read at its original time (scaled by ``speed``); ``b""`` if not due in ``timeout_s``."""
        if self._next >= len(self._reads):
            raise DeviceDisconnected(f"{self.description}: end of capture")
        record = self._reads[self._next]
        if self._speed is not None:
            now = self._clock()
            if self._start is None:
                self._start = now
            due = self._start + (record.time_s - self._t0) / self._speed
            if due - now > timeout_s:
                self._sleep(timeout_s)
                return b""
            if due > now:
                self._sleep(due - now)
        self._next += 1
        return record.payload

    def write(self, data: bytes) -> None:
        """Keep ``data`` in :attr:`written` (a replay cannot react to it)."""
        self.written.append(bytes(data))

    def get_feature_report(self, report_id: int, length: int) -> bytes:
        """The next captured reply to feature report ``report_id``, cut to ``length`` bytes."""
        replies = self._features.get(report_id)
        if not replies:
            raise TransportError(
                f"{self.description}: the capture holds no (further) reply to feature report 0x{report_id:02x}"
            )
        return replies.pop(0)[:length]

    def send_feature_report(self, data: bytes) -> None:
        """Keep ``data`` in :attr:`written` (a replay cannot react to it)."""
        self.written.append(bytes(data))

    def set_baudrate(self, baudrate: int) -> None:
        """Accepted and ignored: the captured bytes are already at the recorded rate."""
        pass


__all__ = [
    "Transport",
    "HidTransport",
    "SerialTransport",
    "ReplayTransport",
    "TappedTransport",
    "CaptureWriter",
    "Capture",
    "CaptureRecord",
    "RecordKind",
    "read_capture",
    "enumerate_hid",
    "find_hid",
    "HidDeviceInfo",
    "UDEV_RULES",
    "udev_hint",
]
