"""What a ``--device`` specification names, and opening it: a reader over its transport, ready to configure.

:data:`DEVICE_HELP` lists the specifications (``psmove``, ``wiimote``, ``mtx:PORT``, ``xbus:PORT``,
``replay:FILE``, ``sim-*``); :func:`open_device` turns one into an :class:`OpenDevice`, and
:func:`open_device_checked` reports a device that cannot be found or opened as one :class:`RecordError` line that
says what to check.
"""

from __future__ import annotations

import os
import re
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from limbkit.devices import transport as tr
from limbkit.devices.device_catalog import DEVICE_HELP, HID_IDS
from limbkit.devices.errors import DecodeError, RecordError, TransportError
from limbkit.devices.psmove_reader import PSMoveReader
from limbkit.devices.reader import Reader
from limbkit.devices.twins import open_twin
from limbkit.devices.wiimote_reader import WiimoteReader
from limbkit.devices.xsens_reader import MTxReader, XbusMasterReader, find_baudrate


@dataclass
class OpenDevice:
    """A configured-to-be reader with what is needed to release it."""

    reader: Reader
    kind: str
    simulated: bool
    transport_description: str
    cleanup: Callable[[], None] = lambda: None
    twin: object = None
    """The device twin behind a ``sim-*`` device (its ``sent`` list is what went on the wire)."""
    provenance: dict[str, Any] | None = None
    """For simulated data: ``{"generator", "generator_version", "seed"}`` of the simulation."""


_SPEC_RE = re.compile(r"^(?P<name>[a-z-]+)(?::(?P<arg>.*))?$")


def _options(text: str, spec: str) -> dict[str, str]:
    options = {}
    for item in filter(None, (text or "").split(",")):
        key, sep, value = item.partition("=")
        if not sep:
            raise RecordError(f"--device {spec}: option '{item}' must be key=value")
        options[key.strip()] = value.strip()
    return options


def _float_option(options: dict, key: str, spec: str, default=None):
    if key not in options:
        return default
    try:
        return float(options.pop(key))
    except ValueError:
        raise RecordError(f"--device {spec}: option {key} must be a number") from None


HID_WIIMOTE_MODULE = Path("/sys/module/hid_wiimote")


def hid_wiimote_problem(module: Path | None = None) -> str | None:
    """Why the kernel's ``hid-wiimote`` driver would disturb a recording, or None when it is not loaded.

    The driver binds to every Wii Remote and sets the reporting mode itself after each status report, so it
    and limbkit would both configure the remote (PROTOCOLS.md 2.1).
    """
    if not (module or HID_WIIMOTE_MODULE).exists():
        return None
    return (
        "the kernel driver hid-wiimote is loaded: it configures every Wii Remote itself and rewrites the "
        "reporting mode after each status report, which fights limbkit's configuration. Unload it for the "
        "recording with 'sudo modprobe -r hid_wiimote' (or blacklist it), then reconnect the remote."
    )


def open_device(spec: str, index_of_kind: int = 0) -> OpenDevice:
    """Open the device a ``--device`` specification names (see :data:`DEVICE_HELP`)."""
    match = _SPEC_RE.match(spec.strip())
    if not match:
        raise RecordError(f"--device {spec!r} is not a device specification.\n{DEVICE_HELP}")
    name, arg = match["name"], match["arg"]
    if name in ("psmove", "wiimote"):
        vendor, products = HID_IDS[name]
        items = [item for item in (arg or "").split(",") if item]
        serials = [item for item in items if "=" not in item]
        options = _options(",".join(item for item in items if "=" in item), spec)
        calibration = options.pop("calibration", None) if name == "psmove" else None
        if options or len(serials) > 1:
            raise RecordError(f"--device {spec}: unknown option(s) {sorted(options) or serials[1:]}.\n{DEVICE_HELP}")
        serial = serials[0] if serials else None
        info = tr.find_hid(name, vendor, products, serial=serial, index=0 if serial else index_of_kind)
        hid = tr.HidTransport(info)
        if name == "wiimote":
            problem = hid_wiimote_problem()
            if problem:
                warnings.warn(problem, RuntimeWarning, stacklevel=2)
            return OpenDevice(_reader_for(name, hid), name, False, hid.description)
        if calibration in (None, "device"):
            reader = PSMoveReader(hid)
        elif calibration == "none":
            reader = PSMoveReader(hid, require_calibration=False)
        else:
            try:
                blob = Path(calibration).expanduser().read_bytes()
            except OSError as error:
                raise RecordError(f"--device {spec}: cannot read the calibration file: {error}") from None
            reader = PSMoveReader(hid, calibration=blob)
        return OpenDevice(reader, name, False, hid.description)
    if name in ("mtx", "xbus"):
        options = _options(",".join((arg or "").split(",")[1:]), spec)
        port = (arg or "").split(",")[0]
        if not port:
            raise RecordError(f"--device {spec}: name the serial port, e.g. {name}:/dev/ttyUSB0")
        if port.startswith("/") and not os.path.exists(port):
            unit = "MTx" if name == "mtx" else "Xbus Master"
            raise RecordError(
                f"--device {spec}: serial port {port} does not exist; check that the {unit}'s "
                f"USB-serial cable is plugged in and name its port (an FTDI cable is usually "
                f"/dev/ttyUSB0; 'limbkit record --list-devices' lists the serial ports)"
            )
        baud = int(_float_option(options, "baud", spec, 0)) or find_baudrate(port)
        if options:
            raise RecordError(f"--device {spec}: unknown option(s) {sorted(options)}; only baud=N")
        serial = tr.SerialTransport(port, baud)
        return OpenDevice(_reader_for(name, serial), name, False, serial.description)
    if name == "replay":
        if not arg:
            raise RecordError(f"--device {spec}: name the capture file, e.g. replay:sourcedata/.../x_capture.lkcap")
        replay = tr.ReplayTransport(Path(arg))
        kind = replay.capture.device
        if kind not in ("psmove", "wiimote", "mtx", "xbus"):
            raise RecordError(f"{arg}: capture of device '{kind}', which limbkit cannot read")
        provenance = replay.capture.provenance
        return OpenDevice(_reader_for(kind, replay), kind, bool(provenance), replay.description, provenance=provenance)
    if name.startswith("sim-"):
        kind = name[len("sim-") :]
        options = _options(arg, spec)
        try:
            twin, transport, cleanup = open_twin(kind, **options)
        except (TypeError, ValueError) as error:
            raise RecordError(f"--device {spec}: {error}") from None
        # limbkit.sim pulls in scipy and the twin's models (about a second more to start 'limbkit record'): only
        # a twin needs its names
        from limbkit.sim.experiments import GENERATOR, SIM_MODEL_VERSION

        provenance = {
            "generator": GENERATOR,
            "generator_version": SIM_MODEL_VERSION,
            "seed": int(options.get("seed", 0)),
            "twin": name,
        }
        return OpenDevice(_reader_for(kind, transport), kind, True, transport.description, cleanup, twin, provenance)
    raise RecordError(f"--device {spec!r}: unknown device '{name}'.\n{DEVICE_HELP}")


_WHAT_TO_CHECK = {
    "psmove": "check that the PS Move is paired and connected over Bluetooth (or plugged in over USB)",
    "wiimote": "check that the Wii Remote is paired and connected over Bluetooth (press 1+2 to make it visible)",
    "mtx": "check that the MTx is powered and its USB-serial cable plugged in, and the port and baud rate",
    "xbus": "check that the Xbus Master is switched on and its cable plugged in, and the port and baud rate",
}


def _one_line(text: str) -> str:
    return " ".join(str(text).split())


def open_device_checked(spec, index_of_kind: int = 0) -> OpenDevice:
    """:func:`open_device`, with a device that cannot be found, opened or read reported as a one-line
    :class:`RecordError` naming the ``--device`` and what to check (instead of the transport's error).
    """
    if isinstance(spec, OpenDevice):
        return spec
    try:
        return open_device(spec, index_of_kind)
    except (TransportError, DecodeError, OSError) as error:
        name = str(spec).split(":", 1)[0]
        kind = name[len("sim-") :] if name.startswith("sim-") else name
        message = str(error)
        if kind in tr.UDEV_RULES:
            # The transport's hint spells out the udev rule over several lines; here it is named by its file.
            message = message.replace(tr.udev_hint(kind), "")
            message = (
                message.rstrip(" .;") + f"; a connected {kind} is invisible without access to its "
                f"/dev/hidraw* node: install the udev rule {tr.UDEV_RULES[kind][0]}"
            )
        hint = _WHAT_TO_CHECK.get(kind)
        if hint and "check that" not in message.lower():
            message = f"{message.rstrip(' .')}; {hint}"
        raise RecordError(
            f"--device {spec}: {_one_line(message)} ('limbkit record --list-devices' lists what is visible)"
        ) from error


def _reader_for(kind: str, transport: tr.Transport) -> Reader:
    if kind == "psmove":
        return PSMoveReader(transport)
    if kind == "wiimote":
        return WiimoteReader(transport)
    if kind == "xbus":
        return XbusMasterReader(transport)
    return MTxReader(transport)


__all__ = [
    "OpenDevice",
    "open_device",
    "open_device_checked",
    "hid_wiimote_problem",
    "HID_IDS",
    "HID_WIIMOTE_MODULE",
    "DEVICE_HELP",
]
