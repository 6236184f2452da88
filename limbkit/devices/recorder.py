"""``limbkit record``: record several devices at once into a BIDS-motion dataset, losing nothing.

Each device runs on its own thread: its reader (:mod:`limbkit.devices.reader`) configures it, then polls it;
every sample is stamped with the host's monotonic clock on arrival and keeps the device's own counter. What a
device sends is kept twice:

* ``sourcedata/sub-<s>/[ses-<x>/]motion/<stem>_capture.lkcap``: every byte, both ways, with host times
  (:class:`limbkit.devices.transport.CaptureWriter`); it replays through ``--device replay:<file>``.
* ``sub-<s>/[ses-<x>/]motion/<stem>_motion.tsv`` and its sidecars: the decoded samples, in the device's raw
  units, with the same channels as the simulated dataset of that device (so ``limbkit calibrate`` takes them).

Nothing is lost
---------------
Both files are flushed to the operating system and synced at least every :data:`FLUSH_INTERVAL_S`. Rows are
appended in whole lines with one ``write`` call each flush, and the sidecars are replaced atomically, so after
a crash or ``kill -9`` the folder is a readable recording up to the last flush; its ``motion.json`` then still
says ``"complete": false`` under ``limbkit.acquisition``, and :func:`repair` (``limbkit repair``) finishes
it: it drops an incomplete last line or capture record (which only an operating-system crash leaves), recomputes
the duration and marks the interruption in ``events.tsv``.

Samples the device counter says were lost (PS Move mod 16, MTx mod 65536) are counted and marked as
``samples_missed`` events; a device that disconnects is reported, the others keep recording, and the gap to
the end of the recording is a ``device_disconnected`` event.

Guided calibration and placement
--------------------------------
``--protocol six-position`` / ``turn360`` (:mod:`limbkit.devices.guide`) tells the user which pose comes next,
finds the poses at rest in each device's samples as they are written, writes them as events (their levels in
``events.json``), names the protocol's task (``sixpos``, ``turn360``) and ends the recording once every device has
completed it. ``--placement TRACKSYS=PLACEMENT`` (:mod:`limbkit.placement`) fills the BIDS ``placement`` column of
that device's ``channels.tsv`` and ``limbkit.placement`` in its ``motion.json``.

Time base
---------
``time`` is the host's receive time in seconds from the common start of the recording (the same origin for
every device, so devices recorded together are aligned to within their transport latency). It is made
non-decreasing: a report holding two samples dates the older one a period earlier, which could otherwise fall
before the previous report's newer sample. The device counter column lets an analysis use the device's own
clock instead.
"""

from __future__ import annotations

import collections
import datetime
import json
import os
import re
import sys
import threading
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

from limbkit._io import FolderLock

FLUSH_INTERVAL_S = 0.5
"""Longest time between two flushes of a device's files (a crash loses at most this much of a recording)."""
POLL_TIMEOUT_S = 0.05
RECENT_SAMPLES = 4096
"""Samples per device kept in memory for a live view (about 40 s at 100 Hz)."""
CONFIGURE_TIMEOUT_S = 30.0
DEFAULT_SUBJECT = "01"
DEFAULT_TASK = "recording"

HID_IDS = {
    "psmove": (0x054C, (0x03D5, 0x0C5E)),
    "wiimote": (0x057E, (0x0306, 0x0330)),
}

_EVENTS_SIDECAR = {
    "trial_type": {
        "Description": "What happened during acquisition.",
        "Levels": {
            "samples_missed": "the device's sequence counter skipped: 'missed' samples or reports were lost",
            "device_disconnected": "the device stopped answering; no data from onset to the end of the recording",
            "recording_interrupted": "acquisition ended abruptly (crash or kill) and 'limbkit repair' closed the "
                                     "recording at its last complete sample",
        },
    },
    "missed": {"Description": "Number of samples (MTx) or reports (PS Move) the device counter says were lost; "
                              "n/a for other events.", "Units": "count"},
}


_DATASET_README = """# Recordings made with limbkit record

Each `sub-*/motion/*_motion.tsv` holds one device's samples in its raw units (see the `_channels.tsv` beside
it), with `time` the host's receive time in seconds from the recording's common start. `sourcedata/` keeps
every byte each device sent and received (`*_capture.lkcap`), which `limbkit record --device replay:FILE`
plays back. Recordings from device twins (`sim-*`) are SIMULATED and say so in their `_motion.json`
(`limbkit.synthetic`). A recording whose `_motion.json` says `"complete": false` was interrupted: run
`limbkit repair` on this folder.
"""


class RecordError(RuntimeError):
    """A recording could not start or a device specification is wrong; the message says which and why."""


# ----------------------------------------------------------------------------------------------------------------
# Device specifications
# ----------------------------------------------------------------------------------------------------------------

@dataclass
class OpenDevice:
    """A configured-to-be reader with what is needed to release it."""

    reader: object
    kind: str
    simulated: bool
    transport_description: str
    cleanup: Callable[[], None] = lambda: None
    twin: object = None
    """The device twin behind a ``sim-*`` device (its ``sent`` list is what went on the wire)."""
    provenance: dict | None = None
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


DEVICE_HELP = """\
Devices (--device, repeat for several):
  psmove[:SERIAL][,calibration=FILE|none]
                         a PS Move over Bluetooth (hidapi); SERIAL picks one controller by its address.
                         Its calibration is read over USB: pair it, or give psmoveapi's cached
                         ~/.psmoveapi/<address>.calibration file; 'none' records without it
  wiimote[:SERIAL]       a Wii Remote (+ MotionPlus) over Bluetooth (hidapi; unbind hid-wiimote first)
  mtx:PORT[,baud=N]      an Xsens MTx on a serial port, e.g. mtx:/dev/ttyUSB0 (baud rate detected if not given)
  xbus:PORT[,baud=N]     an Xsens Xbus Master and the MTx behind it: one recording, one tracked point per MTx
  replay:FILE.lkcap      play back a capture (sourcedata/*_capture.lkcap) in real time
  sim-mtx[:OPTIONS]      the MTx twin on a pseudo-terminal (simulated data)
  sim-xbus[:OPTIONS]     an Xbus Master twin with mts=N MTx (default 4) on a pseudo-terminal (simulated data)
  sim-psmove[:OPTIONS]   the PS Move twin (simulated data); model=ZCM2 for the PS4 controller
  sim-wiimote[:OPTIONS]  the Wii Remote + MotionPlus twin (simulated data)
Twin options: seed=N, corrupt=FRACTION (sim-mtx, sim-xbus: bytes replaced at random), disconnect=SECONDS."""


HID_WIIMOTE_MODULE = Path("/sys/module/hid_wiimote")


def hid_wiimote_problem(module: Path | None = None) -> str | None:
    """Why the kernel's ``hid-wiimote`` driver would disturb a recording, or None when it is not loaded.

    The driver binds to every Wii Remote and sets the reporting mode itself after each status report, so it
    and limbkit would both configure the remote (PROTOCOLS.md 2.1).
    """
    if not (module or HID_WIIMOTE_MODULE).exists():
        return None
    return ("the kernel driver hid-wiimote is loaded: it configures every Wii Remote itself and rewrites the "
            "reporting mode after each status report, which fights limbkit's configuration. Unload it for the "
            "recording with 'sudo modprobe -r hid_wiimote' (or blacklist it), then reconnect the remote.")


def open_device(spec: str, index_of_kind: int = 0) -> OpenDevice:
    """Open the device a ``--device`` specification names (see :data:`DEVICE_HELP`)."""
    match = _SPEC_RE.match(spec.strip())
    if not match:
        raise RecordError(f"--device {spec!r} is not a device specification.\n{DEVICE_HELP}")
    name, arg = match["name"], match["arg"]
    from limbkit.devices import transport as tr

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
        from limbkit.devices.psmove_reader import PSMoveReader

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
        from limbkit.devices.xsens_reader import find_baudrate

        if port.startswith("/") and not os.path.exists(port):
            unit = "MTx" if name == "mtx" else "Xbus Master"
            raise RecordError(f"--device {spec}: serial port {port} does not exist; check that the {unit}'s "
                              f"USB-serial cable is plugged in and name its port (an FTDI cable is usually "
                              f"/dev/ttyUSB0; 'limbkit record --list-devices' lists the serial ports)")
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
        return OpenDevice(_reader_for(kind, replay), kind, bool(provenance), replay.description,
                          provenance=provenance)
    if name.startswith("sim-"):
        from limbkit.devices.twins import open_twin

        kind = name[len("sim-"):]
        options = _options(arg, spec)
        try:
            twin, transport, cleanup = open_twin(kind, **options)
        except (TypeError, ValueError) as error:
            raise RecordError(f"--device {spec}: {error}") from None
        from limbkit.sim.experiments import GENERATOR, SIM_MODEL_VERSION

        provenance = {"generator": GENERATOR, "generator_version": SIM_MODEL_VERSION,
                      "seed": int(options.get("seed", 0)), "twin": name}
        return OpenDevice(_reader_for(kind, transport), kind, True, transport.description, cleanup, twin,
                          provenance)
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
    :class:`RecordError` naming the ``--device`` and what to check (instead of the transport's error)."""
    from limbkit.devices import transport as tr
    from limbkit.devices.errors import DecodeError, TransportError

    if isinstance(spec, OpenDevice):
        return spec
    try:
        return open_device(spec, index_of_kind)
    except (TransportError, DecodeError, OSError) as error:
        name = str(spec).split(":", 1)[0]
        kind = name[len("sim-"):] if name.startswith("sim-") else name
        message = str(error)
        if kind in tr.UDEV_RULES:
            # The transport's hint spells out the udev rule over several lines; here it is named by its file.
            message = message.replace(tr.udev_hint(kind), "")
            message = (message.rstrip(" .;") + f"; a connected {kind} is invisible without access to its "
                       f"/dev/hidraw* node: install the udev rule {tr.UDEV_RULES[kind][0]}")
        hint = _WHAT_TO_CHECK.get(kind)
        if hint and "check that" not in message.lower():
            message = f"{message.rstrip(' .')}; {hint}"
        raise RecordError(f"--device {spec}: {_one_line(message)} ('limbkit record --list-devices' lists what is "
                          f"visible)") from error


def _reader_for(kind: str, transport):
    if kind == "psmove":
        from limbkit.devices.psmove_reader import PSMoveReader

        return PSMoveReader(transport)
    if kind == "wiimote":
        from limbkit.devices.wiimote_reader import WiimoteReader

        return WiimoteReader(transport)
    if kind == "xbus":
        from limbkit.devices.xsens_reader import XbusMasterReader

        return XbusMasterReader(transport)
    from limbkit.devices.xsens_reader import MTxReader

    return MTxReader(transport)


# ----------------------------------------------------------------------------------------------------------------
# One device's files, written as the samples arrive
# ----------------------------------------------------------------------------------------------------------------

def _channel_table(reader, tracksys: str, placement: str | None = None):
    """Recording.channels (and the integer flag per column) for a reader's channel list.

    With ``placement`` (:meth:`limbkit.placement.Placement.text`), the BIDS ``placement`` column holds it on every
    channel of the device.
    """
    import pandas as pd

    from limbkit.recording import CHANNEL_TYPES

    rows, integer = [], []
    components = {1: ("",), 3: ("x", "y", "z"), 4: ("w", "x", "y", "z")}
    for spec in reader.channels():
        point = spec.tracked_point or tracksys
        for component in components[spec.width]:
            name = f"{point}_{spec.kind}_{component}" if component else f"{point}_{spec.kind}"
            bids_component = (f"quat_{component}" if spec.kind == "ori" else component) or "n/a"
            rows.append({"name": name, "component": bids_component, "type": CHANNEL_TYPES[spec.kind],
                         "tracked_point": point, "units": spec.units, "reference_frame": spec.reference_frame,
                         "raw_units": spec.raw_units, "description": spec.description})
            integer.append(spec.integer)
    columns = ["name", "component", "type", "tracked_point", "units", "reference_frame", "raw_units",
               "description"]
    if placement is not None:
        columns.insert(5, "placement")
        for row in rows:
            row["placement"] = placement
    return pd.DataFrame({c: pd.Series([r[c] for r in rows], dtype="str") for c in columns}), integer


class IncrementalRecording:
    """The BIDS files of one device, appended to while it records.

    Parameters
    ----------
    root : Path
        Dataset root.
    stem : str
        BIDS stem, e.g. ``sub-01_task-recording_tracksys-mtx1_run-1``.
    folder : Path
        ``root/sub-<s>/[ses-<x>/]motion``.
    reader : Reader
        Configured reader (its channels, rate and device facts go into the sidecars).
    tracksys : str
    meta : dict
        ``*_motion.json`` content (TaskName, Manufacturer, ... and ``limbkit``).
    """

    def __init__(self, folder: Path, stem: str, reader, tracksys: str, meta: dict, *,
                 placement: str | None = None, event_levels: dict | None = None) -> None:
        import copy

        import numpy as np
        import pandas as pd

        self._np, self._pd = np, pd
        self.folder, self.stem, self.reader, self.tracksys = Path(folder), stem, reader, tracksys
        self.motion_path = self.folder / f"{stem}_motion.tsv"
        self.channels, self._integer = _channel_table(reader, tracksys, placement)
        self.events_sidecar = copy.deepcopy(_EVENTS_SIDECAR)
        """The ``*_events.json`` content: the acquisition levels, and a protocol's (``event_levels``)."""
        self.events_sidecar["trial_type"]["Levels"].update(event_levels or {})
        self.names = self.channels["name"].tolist()
        self.meta = dict(meta)
        self._times: list[float] = []
        self._pending: list[tuple[float, list]] = []
        self.events: list[dict] = []
        self._events_dirty = True
        self._last_time = -np.inf
        self._file = None
        self.samples_written = 0
        self.recent: collections.deque = collections.deque(maxlen=RECENT_SAMPLES)
        """The latest samples as (time, row), for a live view (:class:`LivePlot`)."""

    # -- samples and events ----------------------------------------------------------------------------------
    def add(self, time_s: float, values: dict) -> float:
        """Queue one sample (``values``: kind -> tuple); returns the time written (made non-decreasing)."""
        time_s = max(float(time_s), self._last_time)
        self._last_time = time_s
        row: list = []
        for spec in self.reader.channels():
            value = values[spec.key]
            row.extend(value if isinstance(value, (tuple, list)) else (value,))
        self._pending.append((time_s, row))
        self.recent.append((time_s, row))
        return time_s

    def add_event(self, onset_s: float, duration_s: float, trial_type: str, missed=None) -> dict:
        event = {"onset": float(onset_s), "duration": max(float(duration_s), 0.0), "trial_type": trial_type,
                 "missed": missed}
        self.events.append(event)
        self._events_dirty = True
        return event

    # -- writing ---------------------------------------------------------------------------------------------
    def _samples_frame(self, rows):
        np, pd = self._np, self._pd
        data = {}
        columns = list(zip(*(row for _, row in rows)))
        for j, name in enumerate(self.names):
            dtype = np.int64 if self._integer[j] else np.float64
            data[name] = np.asarray(columns[j], dtype=dtype)
        times = np.asarray([t for t, _ in rows], dtype=np.float64)
        return times, pd.DataFrame(data, index=pd.Index(times, name="time"))

    def _recording(self, samples):
        from limbkit.recording import Recording

        events = self._pd.DataFrame(self.events, columns=["onset", "duration", "trial_type", "missed"])
        if len(events):
            events["missed"] = events["missed"].astype("object")
            # a protocol's pose is written when its rest ends, after later events such as a counter gap
            events = events.sort_values("onset", kind="stable").reset_index(drop=True)
        return Recording(samples=samples, channels=self.channels, meta=self.meta, events=events,
                         tracksys=self.tracksys, events_sidecar=self.events_sidecar)

    def flush(self, *, acquisition: dict) -> None:
        """Append the queued rows in one write, sync them, and refresh the sidecars.

        The motion sidecar is rewritten last, with the content digest of everything written so far
        (:func:`limbkit.recording.recording_content_digest`): a running SHA-256 of the motion file's bytes and the
        texts of the other files. A crash between the append and the sidecar leaves a recording marked
        incomplete, whose digest is not checked until ``limbkit repair`` closes it.
        """
        import hashlib

        from limbkit._io import atomic_write_text
        from limbkit.recording import (_dump_json, _events_columns, _join_tsv, format_motion_rows,
                                       motion_sidecar, recording_content_digest, with_content_digest,
                                       write_recording)

        self.meta.setdefault("limbkit", {})["acquisition"] = acquisition
        rows, self._pending = self._pending, []
        if self._file is None:
            if not rows:
                return  # BIDS allows no empty motion file: the files appear with the first samples
            times, samples = self._samples_frame(rows)
            # Claimed before anything is written: a motion file that exists belongs to another recording (one
            # that took this run concurrently) and is never written over.
            try:
                os.close(os.open(self.motion_path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
            except FileExistsError:
                raise RecordError(f"{self.motion_path} exists: another recording has this run; nothing was written "
                                  f"over it") from None
            write_recording(self._recording(samples), self.folder, self.stem)
            self._motion_sha = hashlib.sha256(self.motion_path.read_bytes())
            self._texts = {suffix: self._text_of(suffix) for suffix in ("channels.tsv", "channels.json",
                                                                         "events.tsv", "events.json")}
            self._file = open(self.motion_path, "ab", buffering=0)
            self._times.extend(times.tolist())
            self.samples_written += len(rows)
            self._events_dirty = False
            return
        if rows:
            times, samples = self._samples_frame(rows)
            text = format_motion_rows(times, samples, self.motion_path)
            encoded = text.encode()
            data = memoryview(encoded)
            while data:  # unbuffered: one write call of whole lines, unless the disk takes only part of them
                data = data[self._file.write(data):]
            os.fsync(self._file.fileno())
            self._motion_sha.update(encoded)
            self._times.extend(times.tolist())
            self.samples_written += len(rows)
        # the sidecar's duration and counts follow the data
        np = self._np
        index = self._pd.Index(np.asarray(self._times, dtype=np.float64), name="time")
        shell = self._recording(self._pd.DataFrame(index=index))
        if self._events_dirty:
            events_path = self.folder / f"{self.stem}_events.tsv"
            header, cells = _events_columns(shell.events, events_path)
            self._texts["events.tsv"] = atomic_write_text(events_path, _join_tsv(cells, header)).read_text("utf-8")
            events_json = self.folder / f"{self.stem}_events.json"
            self._texts["events.json"] = atomic_write_text(
                events_json, _dump_json(self.events_sidecar, events_json)).read_text("utf-8")
            self._events_dirty = False
        json_path = self.folder / f"{self.stem}_motion.json"
        sidecar = json.loads(_dump_json(motion_sidecar(shell), json_path))
        digest = recording_content_digest(self._motion_sha.hexdigest(), self._texts["channels.tsv"],
                                          self._texts["events.tsv"], sidecar,
                                          channels_json_text=self._texts["channels.json"],
                                          events_json_text=self._texts["events.json"])
        atomic_write_text(json_path, _dump_json(with_content_digest(sidecar, digest), json_path))

    def _text_of(self, suffix: str) -> str | None:
        path = self.folder / f"{self.stem}_{suffix}"
        return path.read_text(encoding="utf-8") if path.exists() else None

    def close(self) -> None:
        if self._file is not None:
            self._file.close()


# ----------------------------------------------------------------------------------------------------------------
# The recording session
# ----------------------------------------------------------------------------------------------------------------

@dataclass
class DeviceRun:
    """One device of a recording: its thread's state, for progress lines and the final report."""

    spec: object
    """The ``--device`` string, or the :class:`OpenDevice` given."""
    tracksys: str
    device: OpenDevice | None = None
    writer: IncrementalRecording | None = None
    capture_path: Path | None = None
    configured: threading.Event = field(default_factory=threading.Event)
    error: BaseException | None = None
    disconnected: str | None = None
    samples_before_start: int = 0
    missed_events: int = 0
    thread: threading.Thread | None = None
    placement: object = None
    """The :class:`limbkit.placement.Placement` given with ``--placement``, or None."""
    capture: object = None
    """The :class:`limbkit.devices.transport.CaptureWriter` of this device's bytes (created when the run is
    claimed)."""
    write_error: str | None = None
    """Why this device's files could not be written (file and reason, e.g. a full disk), or None."""

    @property
    def stats(self):
        return self.device.reader.stats if self.device is not None else None


@dataclass
class RecordResult:
    """What :func:`record` did: per device its files, counts and problems."""

    root: Path
    runs: list[DeviceRun]
    start_monotonic: float
    duration_s: float
    acq_time: str

    def ok(self) -> bool:
        return all(r.error is None and r.writer is not None and r.writer.samples_written > 0 for r in self.runs)


def _tracksys_labels(specs: list[str]) -> list[tuple[str, int]]:
    """``psmove1``, ``psmove2``, ``mtx1`` ... in order of appearance (and each one's index within its kind)."""
    counts: dict[str, int] = {}
    labels = []
    for spec in specs:
        if isinstance(spec, OpenDevice):
            index = counts.get(spec.kind, 0)
            counts[spec.kind] = index + 1
            labels.append((f"{spec.kind}{index + 1}", index))
            continue
        name = spec.split(":")[0]
        kind = name[4:] if name.startswith("sim-") else name
        if name == "replay":
            from limbkit.devices.transport import read_capture

            path = spec.split(":", 1)[1] if ":" in spec else ""
            try:
                kind = read_capture(path).device if path else "replay"
            except (OSError, ValueError) as error:
                raise RecordError(f"--device {spec}: {error}") from None
        index = counts.get(kind, 0)
        counts[kind] = index + 1
        labels.append((f"{kind}{index + 1}", index))
    return labels


def _next_run(folder: Path, subject: str, task: str, session: str | None, *others: Path) -> int:
    """The run after every run of this subject, session and task found in ``folder`` and ``others``.

    A run counts as taken when any file of it is there: motion files, and (in ``sourcedata``) a capture, which
    a recording whose device failed during configuration leaves as evidence.
    """
    prefix = re.escape(f"sub-{subject}" + (f"_ses-{session}" if session else "") + f"_task-{task}_")
    pattern = re.compile(rf"^{prefix}tracksys-[A-Za-z0-9]+_run-(\d+)_(?:motion|capture)\b")
    runs = [int(m.group(1)) for directory in (folder, *others) if directory.is_dir()
            for p in directory.iterdir() if (m := pattern.match(p.name))]
    return max(runs, default=0) + 1


def _make_folders(folders: list[Path], created: list[Path]) -> None:
    """Create ``folders`` (and parents), appending each folder this call created to ``created``."""
    for folder in folders:
        missing = []
        parent = folder
        while not parent.exists():
            missing.append(parent)
            parent = parent.parent
        for path in reversed(missing):
            try:
                path.mkdir()
            except FileExistsError:  # a concurrent recorder made it: not ours to remove
                continue
            created.append(path)


def _remove_created(created: list[Path]) -> None:
    """Remove the folders a failed start created, newest first, if they are still empty (never anything else)."""
    for path in reversed(created):
        try:
            path.rmdir()
        except OSError:
            pass


def _claim_run(runs: list, folder: Path, capture_folder: Path, subject: str, task: str, session: str | None,
               run: int | None) -> int:
    """Choose the run number and create every device's capture file, atomically with respect to other recorders.

    The choice is made under an exclusive lock of the capture folder, and each capture is created with
    ``O_EXCL``; should a capture exist nonetheless (a recorder that does not lock), the next number is tried. An
    explicit ``run`` that is taken is a :class:`RecordError` naming the file.
    """
    from limbkit.devices.transport import CaptureWriter
    from limbkit.recording import bids_stem

    with FolderLock(capture_folder):
        number = run if run is not None else _next_run(folder, subject, task, session, capture_folder)
        for _ in range(1000):
            stems = {r.tracksys: bids_stem(subject, task, r.tracksys, session, number) for r in runs}
            taken = [path for stem in stems.values()
                     for path in (folder / f"{stem}_motion.tsv", capture_folder / f"{stem}_capture.lkcap")
                     if path.exists()]
            if run is not None and taken:
                raise RecordError(f"{taken[0]} exists; choose another --run (or leave it out for the next free one)")
            try:
                if taken:
                    raise FileExistsError(str(taken[0]))
                for device_run in runs:
                    device = device_run.device
                    device_run.capture = CaptureWriter(
                        capture_folder / f"{stems[device_run.tracksys]}_capture.lkcap", device=device.kind,
                        packet=device.reader.transport.packet,
                        description=device.transport_description + (" (simulated twin)" if device.simulated else ""),
                        provenance=device.provenance, exclusive=True)
                return number
            except BaseException as error:
                for device_run in runs:  # only the captures this attempt created (O_EXCL): they hold nothing yet
                    if device_run.capture is not None:
                        try:
                            device_run.capture.close()
                        except OSError:
                            pass
                        device_run.capture.path.unlink(missing_ok=True)
                        device_run.capture = None
                if not isinstance(error, FileExistsError):
                    raise
                if run is not None:
                    raise RecordError(f"{error.filename or error} exists; choose another --run") from None
                number += 1
    raise RecordError(f"{capture_folder}: no free run number found")


def _device_meta(run: DeviceRun, task: str, acq_time: str) -> dict:
    from limbkit import __version__

    reader = run.device.reader
    model = reader.model_name + (" (simulated twin)" if run.device.simulated else "")
    serial = str(reader.info.get("serial_number") or reader.info.get("device_id") or "n/a")
    return {
        "TaskName": task,
        "TaskDescription": "recorded with 'limbkit record'" + (
            " from a device twin: the data are SIMULATED (limbkit.sim)" if run.device.simulated else ""),
        "TrackingSystemName": run.tracksys,
        "Manufacturer": reader.manufacturer or "n/a",
        "ManufacturersModelName": model or "n/a",
        "DeviceSerialNumber": serial,
        "SoftwareVersions": f"limbkit {__version__}",
        "SamplingFrequency": float(reader.rate_hz),
        "limbkit": {
            "synthetic": bool(run.device.simulated),
            **(run.device.provenance or {}),
            "device": run.device.kind,
            "device_info": reader.info,
            "transport": run.device.transport_description,
            "time_base": "host monotonic receive time, s from the recording's common start, made non-decreasing",
            "acq_time": acq_time,
            **({"placement": run.placement.as_meta()} if run.placement is not None else {}),
        },
    }


def _acquisition(run: DeviceRun, complete: bool) -> dict:
    stats = run.stats
    return {
        "complete": complete,
        "samples": run.writer.samples_written + len(run.writer._pending) if run.writer else 0,
        "frames": stats.frames, "corrupt_frames": stats.corrupt, "skipped_bytes": stats.skipped_bytes,
        "missed_samples": stats.missed, "ignored_reports": stats.ignored,
        "samples_before_start": run.samples_before_start,
        "disconnected": run.disconnected,
        "capture": str(run.capture_path.name) if run.capture_path else None,
    }


def _write_failure(error: BaseException, path: Path) -> str:
    """One line naming the file a write failed on (the error's own file name when it has one) and why."""
    if isinstance(error, OSError):
        return f"{error.filename or path}: {error.strerror or error}"
    return str(error)


def _close_capture(run: DeviceRun) -> None:
    try:
        run.capture.close()
    except OSError as error:
        if run.write_error is None:
            run.write_error = _write_failure(error, run.capture.path)
    run.capture_path = run.capture.path


def _device_thread(run: DeviceRun, folder: Path, stem: str, task: str, start: threading.Event,
                   stop: threading.Event, clock: dict, guide=None) -> None:
    from limbkit.devices.errors import DeviceDisconnected
    from limbkit.devices.transport import TappedTransport

    reader = run.device.reader
    capture = run.capture
    reader.transport = TappedTransport(reader.transport, capture)
    try:
        try:
            reader.configure()
        except BaseException as error:  # reported by the main thread, which stops the others
            run.error = error
            return
        finally:
            run.configured.set()
        period = 1.0 / reader.rate_hz if reader.rate_hz > 0 else 0.0
        # a missed PS Move report held two samples (ZCM1); the counter counts reports
        missed_span_s = period * getattr(reader, "samples_per_report", 1)
        last_flush = time.monotonic()
        while not stop.is_set():
            try:
                samples = reader.poll(POLL_TIMEOUT_S)
            except DeviceDisconnected as error:
                run.disconnected = str(error)
                if run.writer is not None:
                    onset = (run.writer._last_time if run.writer._times or run.writer._pending
                             else max(clock["now"]() - clock["t0"], 0.0))
                    run.writer.add_event(onset, 0.0, "device_disconnected")
                break
            if start.is_set() and run.writer is None:
                run.writer = IncrementalRecording(
                    folder, stem, reader, run.tracksys, _device_meta(run, task, clock["acq_time"]),
                    placement=run.placement.text() if run.placement is not None else None,
                    event_levels=guide.levels() if guide is not None else None)
                if guide is not None:
                    guide.attach(run.tracksys, run.writer.names, run.writer.channels, run.device.kind, reader.info,
                                 reader.rate_hz)
            batch = []
            for sample in samples:
                if not start.is_set() or sample.host_time_s < clock["t0"]:
                    run.samples_before_start += 1
                    continue
                if sample.host_time_s >= clock["t_end"]:
                    continue
                t = run.writer.add(sample.host_time_s - clock["t0"], sample.values)
                batch.append(run.writer.recent[-1])
                if sample.missed:
                    run.missed_events += 1
                    run.writer.add_event(max(t - sample.missed * missed_span_s, 0.0), sample.missed * missed_span_s,
                                         "samples_missed", sample.missed)
            if guide is not None and batch:
                for event in guide.feed(run.tracksys, batch):
                    run.writer.add_event(event["onset"], event["duration"], event["trial_type"])
            now = time.monotonic()
            if now - last_flush >= FLUSH_INTERVAL_S:
                try:
                    if run.writer is not None:
                        run.writer.flush(acquisition=_acquisition(run, complete=False))
                    capture.flush()
                except (OSError, RecordError) as error:
                    # a full disk, say: the files keep what was flushed before; every device stops
                    run.write_error = _write_failure(error, run.writer.motion_path if run.writer else capture.path)
                    stop.set()
                    break
                last_flush = now
            if start.is_set() and clock["now"]() >= clock["t_end"] + 0.2:
                break
    finally:
        try:
            reader.close()
        except Exception:  # the device may already be gone; its data are safe
            pass
        _close_capture(run)


def _progress_line(runs: list[DeviceRun], elapsed: float, duration: float) -> str:
    parts = []
    for run in runs:
        stats = run.stats
        written = run.writer.samples_written + len(run.writer._pending) if run.writer else 0
        rate = written / elapsed if elapsed > 0 else 0.0
        state = " DISCONNECTED" if run.disconnected else ""
        parts.append(f"{run.tracksys}: {written} samples {rate:5.1f} Hz, missed {stats.missed}, corrupt "
                     f"{stats.corrupt}{state}")
    return f"[{min(elapsed, duration):5.1f}/{duration:.0f} s] " + " | ".join(parts)


def parse_placements(assignments, labels: list[str], kinds: list[str]) -> dict:
    """``--placement TRACKSYS=PLACEMENT`` texts as ``tracksys -> Placement``; RecordError naming a bad one.

    ``labels`` and ``kinds`` are the recording's tracksys labels and their device kinds (the default axes of a
    placement depend on the device, :data:`limbkit.placement.DEFAULT_AXES`).
    """
    from limbkit.placement import PlacementError, parse_assignment, parse_placement

    found = {}
    for text in assignments or ():
        try:
            tracksys, placement = parse_assignment(text)
        except PlacementError as error:
            raise RecordError(str(error)) from None
        if tracksys not in labels:
            raise RecordError(f"--placement {text!r}: unknown tracksys '{tracksys}'; this recording's devices are "
                              f"{', '.join(labels)}")
        if tracksys in found:
            raise RecordError(f"--placement {text!r}: tracksys '{tracksys}' is placed twice")
        try:
            found[tracksys] = parse_placement(placement, kinds[labels.index(tracksys)])
        except PlacementError as error:
            raise RecordError(f"--placement {text!r}: {error}") from None
    return found


def record(devices: list, duration_s: float, out: str | os.PathLike, *, subject: str = DEFAULT_SUBJECT,
           task: str | None = None, session: str | None = None, run: int | None = None,
           progress: Callable[[str], None] | None = None, stop: threading.Event | None = None,
           on_update: Callable[[list[DeviceRun]], None] | None = None, protocol=None, placements=None,
           clock: Callable[[], float] | None = None) -> RecordResult:
    """Record ``devices`` (``--device`` specifications) for ``duration_s`` seconds into the dataset ``out``.

    Parameters
    ----------
    devices : list
        ``--device`` strings (:data:`DEVICE_HELP`), or :class:`OpenDevice` objects for devices opened by the
        caller (a reader of one's own, for instance).
    progress : callable, optional
        Called about twice a second with a one-line summary (samples, rate, missed and corrupt per device).
    stop : threading.Event, optional
        Set it to end the recording early (``limbkit record`` sets it on Ctrl-C).
    on_update : callable, optional
        Called about twice a second with the :class:`DeviceRun` list, e.g. a :class:`LivePlot` in Jupyter.
    task : str, optional
        BIDS task label; default the protocol's (``sixpos``, ``turn360``), else ``recording``.
    protocol : str or ProtocolGuide, optional
        A guided calibration protocol (:mod:`limbkit.devices.guide`: ``six-position``, ``turn360``): the user is
        told which pose comes next (printed lines, or an updating display in Jupyter), the poses found at rest
        become events, and the recording ends once every device has completed it (or after ``duration_s``).
    placements : list of str, optional
        ``TRACKSYS=PLACEMENT`` (``--placement``, :mod:`limbkit.placement`): written to that device's
        ``channels.tsv`` (BIDS ``placement``) and ``motion.json`` (``limbkit.placement``).
    clock : callable, optional
        The host clock the readers stamp samples with (default ``time.monotonic``); a test whose reader stamps
        samples on its own schedule passes that schedule's clock.

    Returns
    -------
    RecordResult
        Raises :class:`RecordError` when a device cannot be opened (every device is opened before anything is
        created, so nothing is left behind) or configured (all devices are then released and nothing is left but
        the captures of the dialogue, in ``sourcedata``: they keep their run number, which a rerun does not
        reuse), and when a file cannot be written (a full disk: the recording stops, what was flushed before stays,
        marked incomplete for :func:`repair`; the message names the file).

    Notes
    -----
    The run number (the next free one, or ``run``) is claimed under an exclusive lock of the capture folder by
    creating every device's capture with ``O_EXCL``; motion files are created with ``O_EXCL`` too. Recorders
    writing into one dataset at the same time therefore each get their own run, and no file is written over.
    """
    from limbkit.recording import (_check_label, _scans_path, _update_scans, bids_stem, write_dataset_description,
                                   write_readme)

    from limbkit.devices.guide import ProtocolError, ProtocolGuide

    if not duration_s > 0:
        raise RecordError(f"--duration must be positive, got {duration_s}")
    if not devices:
        raise RecordError("name at least one --device")
    guide = None
    if protocol is not None:
        try:
            guide = protocol if isinstance(protocol, ProtocolGuide) else ProtocolGuide(protocol)
        except ProtocolError as error:
            raise RecordError(str(error)) from None
    task = task or (guide.task if guide is not None else DEFAULT_TASK)
    now_fn = clock or time.monotonic
    for label, entity in ((subject, "subject"), (task, "task")) + (((session, "session"),) if session else ()):
        try:
            _check_label(label, entity)
        except ValueError as error:
            raise RecordError(str(error)) from None
    labels = _tracksys_labels(devices)
    kinds = [re.sub(r"\d+$", "", tracksys) for tracksys, _ in labels]
    placed = parse_placements(placements, [tracksys for tracksys, _ in labels], kinds)
    root = Path(out)
    if root.exists() and not root.is_dir():
        raise RecordError(f"--out {root}: exists and is not a folder")
    relative = Path(f"sub-{subject}") / (f"ses-{session}" if session else "") / "motion"
    folder, capture_folder = root / relative, root / "sourcedata" / relative
    runs = [DeviceRun(spec, tracksys, placement=placed.get(tracksys)) for spec, (tracksys, _) in zip(devices, labels)]

    stop = stop or threading.Event()
    start = threading.Event()
    clock = {"t0": float("inf"), "t_end": float("inf"), "acq_time": "", "now": now_fn}
    opened: list[DeviceRun] = []
    try:
        # Every device is opened before anything is created: a device that is missing leaves no trace.
        for device_run, (_, index) in zip(runs, labels):
            device_run.device = open_device_checked(device_run.spec, index)
            opened.append(device_run)
        created: list[Path] = []
        try:
            _make_folders([folder, capture_folder], created)
            run_number = _claim_run(runs, folder, capture_folder, subject, task, session, run)
        except BaseException:
            _remove_created(created)
            raise
        # From here on a capture exists: the run is taken, and what it records is kept whatever happens.
        if not (root / "dataset_description.json").exists():
            write_dataset_description(root, "limbkit recordings")
            if not (root / "README.md").exists():
                write_readme(root, _DATASET_README)
        for device_run in runs:
            stem = bids_stem(subject, task, device_run.tracksys, session, run_number)
            device_run.thread = threading.Thread(
                target=_device_thread, name=f"limbkit-record-{device_run.tracksys}",
                args=(device_run, folder, stem, task, start, stop, clock, guide), daemon=True)
            device_run.thread.start()
        deadline = time.monotonic() + CONFIGURE_TIMEOUT_S
        for device_run in runs:
            label = device_run.spec if isinstance(device_run.spec, str) else device_run.device.kind
            if not device_run.configured.wait(max(deadline - time.monotonic(), 0.0)):
                raise RecordError(f"{label} ({device_run.tracksys}): configuration did not finish in "
                                  f"{CONFIGURE_TIMEOUT_S:.0f} s; its dialogue is kept in {device_run.capture.path}")
            if device_run.error is not None:
                hint = ""
                if device_run.device.kind == "psmove" and "feature report 0x10" in str(device_run.error):
                    hint = ("\nOn the command line: --device psmove:calibration=FILE (psmoveapi's "
                            "~/.psmoveapi/<address>.calibration) or --device psmove:calibration=none")
                kept = f"; its dialogue is kept in {device_run.capture.path}" if device_run.capture else ""
                raise RecordError(f"{label} ({device_run.tracksys}): {device_run.error}{kept}{hint}") \
                    from device_run.error
        clock["acq_time"] = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M:%S.%fZ")
        clock["t_end"] = (t0 := now_fn()) + duration_s
        clock["t0"] = t0
        start.set()
        while any(r.thread.is_alive() for r in runs):
            for device_run in runs:
                device_run.thread.join(timeout=0.5 / len(runs))
            if progress is not None:
                progress(_progress_line(runs, now_fn() - t0, duration_s))
            if on_update is not None:
                on_update(runs)
            if guide is not None:
                guide.show()
                if guide.stop_when_done and len(guide.devices) == len(runs) and guide.complete:
                    stop.set()
            if stop.is_set():
                clock["t_end"] = min(clock["t_end"], now_fn())
    finally:
        stop.set()
        for device_run in runs:
            if device_run.thread is not None:
                device_run.thread.join(timeout=10.0)
            elif device_run.capture is not None:  # claimed, but its thread never started
                _close_capture(device_run)
        for device_run in opened:
            device_run.device.cleanup()

    end = min(now_fn(), clock["t_end"]) - clock["t0"]
    scans = {}
    for device_run in runs:
        writer = device_run.writer
        if writer is None:
            continue
        if device_run.write_error is not None:
            writer.close()  # what the last flush wrote stays, marked incomplete, for 'limbkit repair'
            continue
        if guide is not None:
            for event in guide.finish(device_run.tracksys):
                writer.add_event(event["onset"], event["duration"], event["trial_type"])
        for event in writer.events:
            if event["trial_type"] == "device_disconnected":
                event["duration"] = max(end - event["onset"], 0.0)
                writer._events_dirty = True
        try:
            writer.flush(acquisition=_acquisition(device_run, complete=True))
        except (OSError, RecordError) as error:
            device_run.write_error = _write_failure(error, writer.motion_path)
        finally:
            writer.close()
        if writer.samples_written and device_run.write_error is None:
            scans[f"motion/{writer.stem}_motion.tsv"] = clock["acq_time"][:19]
    failures = [r.write_error for r in runs if r.write_error is not None]
    if scans:
        scans_path = _scans_path(root, subject, session)
        try:
            _update_scans(scans_path, scans)
        except OSError as error:
            failures.append(_write_failure(error, scans_path))
    if failures:
        raise RecordError(f"{'; '.join(failures)}; the recording stopped there and what was written before is "
                          f"kept: fix the cause (free disk space), then run 'limbkit repair {root}'")
    if guide is not None:
        guide.show()
    return RecordResult(root, runs, clock["t0"], duration_s, clock["acq_time"])


# ----------------------------------------------------------------------------------------------------------------
# Repair
# ----------------------------------------------------------------------------------------------------------------

@dataclass
class RepairAction:
    path: Path
    what: str


def repair(root: str | os.PathLike) -> list[RepairAction]:
    """Close the recordings under ``root`` that acquisition did not finish (crash, ``kill -9``, power loss).

    For each ``*_motion.tsv`` whose sidecar says ``"complete": false``: drop an incomplete last line, recompute
    ``RecordingDuration`` and the effective rate, add a ``recording_interrupted`` event at the last sample and
    mark the sidecar complete. Capture files (``sourcedata/**/*.lkcap``) lose an incomplete last record. Every
    recording made by ``limbkit record`` that the subject's (or session's) ``*_scans.tsv`` does not list yet (an
    interrupted one never reached it) is added to it, with the ``acq_time`` of its sidecar. A recording already
    complete whose motion file was cut later (no line end after its last line) loses that incomplete line, and its
    content digest is re-stamped; other complete recordings are left alone. Returns what was done, file by file.

    ``root`` is the dataset folder, or a folder inside it (then only what is below it is repaired).

    Raises
    ------
    RecordError
        ``root`` is not a folder in a BIDS dataset (no ``dataset_description.json`` in it or above), or a file could not
        be written (a full disk, say): the message names the file; what was there is kept, and a second run
        after the cause is fixed finishes the work.
    """
    root = Path(root)
    if not root.exists():
        raise RecordError(f"{root}: no such folder; name the dataset folder that 'limbkit record --out' wrote")
    if not root.is_dir():
        raise RecordError(f"{root}: not a folder; name the dataset folder that 'limbkit record --out' wrote")
    # A folder inside a dataset (a subject's motion folder, say) repairs what is below it.
    dataset = next((folder for folder in (root, *root.resolve().parents)
                    if (folder / "dataset_description.json").is_file()), None)
    if dataset is None:
        raise RecordError(f"{root}: not a BIDS dataset (no dataset_description.json in it or above it); name the "
                          f"dataset folder that 'limbkit record --out' wrote")
    inside = root.resolve().relative_to(dataset.resolve()) if dataset is not root else Path()
    captures = root if "sourcedata" in inside.parts else dataset / "sourcedata" / inside
    actions: list[RepairAction] = []
    current = root
    try:
        for capture_path in sorted(captures.rglob("*.lkcap")) if captures.is_dir() else []:
            current = capture_path
            _repair_capture(capture_path, actions)
        scans: dict[Path, dict[str, str]] = {}
        for motion_path in sorted(root.rglob("*_motion.tsv")):
            if "sourcedata" in (inside / motion_path.relative_to(root)).parts:
                continue
            current = motion_path
            _repair_motion(dataset, motion_path, actions, scans)
        for scans_path, entries in scans.items():
            current = scans_path
            _update_scans_file(scans_path, entries, actions)
    except OSError as error:
        raise RecordError(f"{_write_failure(error, current)}; nothing already there was lost: fix the cause (free "
                          f"disk space), then run 'limbkit repair {root}' again") from None
    return actions


def _repair_capture(capture_path: Path, actions: list[RepairAction]) -> None:
    from limbkit.devices.transport import read_capture

    capture = read_capture(capture_path)
    if capture.truncated_bytes:
        size = capture_path.stat().st_size
        with open(capture_path, "r+b") as handle:
            handle.truncate(size - capture.truncated_bytes)
        actions.append(RepairAction(capture_path, f"removed an incomplete last record "
                                                  f"({capture.truncated_bytes} bytes)"))


def _repair_motion(root: Path, motion_path: Path, actions: list[RepairAction],
                   scans: dict[Path, dict[str, str]]) -> None:
    import pandas as pd

    from limbkit._io import read_json_checked
    from limbkit.recording import CONTENT_DIGEST_FIELD, read_recording, restamp_recording, write_recording

    json_path = motion_path.with_name(motion_path.name[:-len("_motion.tsv")] + "_motion.json")
    try:
        meta = read_json_checked(json_path, what="motion sidecar")
    except (OSError, ValueError):
        return
    limbkit_meta = meta.get("limbkit") if isinstance(meta, dict) else None
    acquisition = limbkit_meta.get("acquisition") if isinstance(limbkit_meta, dict) else None
    interrupted = isinstance(acquisition, dict) and not acquisition.get("complete", True)
    if not interrupted and _cut_last_line(motion_path, actions) and isinstance(limbkit_meta, dict) \
            and CONTENT_DIGEST_FIELD in limbkit_meta:
        # the file was cut after it was closed (a full disk, a crash while copying it): what is left is what
        # was written, less the incomplete line just removed
        restamp_recording(motion_path)
        actions.append(RepairAction(motion_path, "content digest re-stamped after removing the incomplete line"))
    if not isinstance(acquisition, dict):
        return  # not written by 'limbkit record'
    if interrupted:
        _cut_last_line(motion_path, actions)
        if not motion_path.stat().st_size:
            actions.append(RepairAction(motion_path, "no complete sample: the recording is empty; left as it is"))
            return
        # the sidecar's digest is of an earlier flush (or none yet): the recording is re-stamped when written below
        recording = read_recording(motion_path, check_content_digest=False)
        last = float(recording.time[-1])
        event = pd.DataFrame([{"onset": last, "duration": 0.0, "trial_type": "recording_interrupted",
                               "missed": None}])
        events = recording.events
        if "missed" not in events.columns:
            events = events.assign(missed=None)
        recording.events = pd.concat([events, event], ignore_index=True) if len(events) else event
        recording.events["missed"] = recording.events["missed"].astype("object")
        levels = dict(((recording.events_sidecar or {}).get("trial_type") or {}).get("Levels") or {})
        recording.events_sidecar = json.loads(json.dumps(_EVENTS_SIDECAR))
        recording.events_sidecar["trial_type"]["Levels"] = {**levels, **_EVENTS_SIDECAR["trial_type"]["Levels"]}
        recording.meta = {k: v for k, v in recording.meta.items()
                          if k not in ("RecordingDuration", "SamplingFrequencyEffective")}
        acquisition = dict(acquisition, complete=True, samples=recording.n_samples,
                           repaired="closed by 'limbkit repair' after an interrupted acquisition")
        recording.meta["limbkit"] = dict(recording.meta.get("limbkit", {}), acquisition=acquisition)
        stem = motion_path.name[:-len("_motion.tsv")]
        write_recording(recording, motion_path.parent, stem)
        actions.append(RepairAction(motion_path, f"closed at its last complete sample ({recording.n_samples} "
                                                 f"samples, {last:.3f} s); 'recording_interrupted' event added"))
    elif not motion_path.stat().st_size:
        return
    _scans_entry(root, motion_path, limbkit_meta.get("acq_time"), scans)


def _cut_last_line(motion_path: Path, actions: list[RepairAction]) -> bool:
    """Remove an incomplete last line (no line end) from ``motion_path``; True when there was one."""
    size = motion_path.stat().st_size
    if not size:
        return False
    with open(motion_path, "r+b") as handle:
        handle.seek(size - 1)
        if handle.read(1) == b"\n":
            return False
        # the incomplete line is at most one line long: look back in blocks for the line end before it
        cut, block = 0, 1 << 16
        position = size
        while position > 0:
            start = max(0, position - block)
            handle.seek(start)
            chunk = handle.read(position - start)
            newline = chunk.rfind(b"\n")
            if newline >= 0:
                cut = start + newline + 1
                break
            position = start
        handle.truncate(cut)
    actions.append(RepairAction(motion_path, f"removed an incomplete last line ({size - cut} bytes)"))
    return True


def _scans_entry(root: Path, motion_path: Path, acq_time, scans: dict[Path, dict[str, str]]) -> None:
    """Note ``motion_path`` for its ``*_scans.tsv`` unless it is listed there already."""
    from limbkit.recording import _read_scans, _scans_path, parse_bids_filename

    try:
        entities = parse_bids_filename(motion_path.name)
    except ValueError:
        return
    subject, session = entities.get("sub"), entities.get("ses")
    if subject is None:
        return
    scans_path = _scans_path(root, subject, session)
    try:
        filename = motion_path.resolve().relative_to(scans_path.parent.resolve()).as_posix()
    except ValueError:  # not in the BIDS layout (sub-<s>/[ses-<x>/]motion): no scans table lists it
        return
    if scans_path.exists():
        _, rows = _read_scans(scans_path)
        if any(row.get("filename") == filename for row in rows):
            return
    text = acq_time if isinstance(acq_time, str) and acq_time else None
    scans.setdefault(scans_path, {})[filename] = text[:19] if text else None


def _update_scans_file(scans_path: Path, entries: dict[str, str], actions: list[RepairAction]) -> None:
    from limbkit.recording import _update_scans

    _update_scans(scans_path, entries)
    for filename in sorted(entries):
        actions.append(RepairAction(scans_path, f"listed {filename}" + (
            f" (acq_time {entries[filename]})" if entries[filename] else " (no acq_time in its sidecar)")))


def _snapshot(samples: collections.deque) -> list:
    """A copy of a deque another thread appends to (copying can meet an append; then it is tried again)."""
    for _ in range(10):
        try:
            return list(samples)
        except RuntimeError:
            continue
    return []


class LivePlot:
    """A live view for Jupyter: the last ``window_s`` seconds of one quantity of every device, redrawn in place.

    ``record(devices, 60, out, on_update=LivePlot("acc"))`` in a notebook shows one panel per device with its
    x, y, z channels against the recording's time (s), in the channel's units (raw counts for the PS Move and
    the Wii Remote).
    """

    def __init__(self, kind: str = "acc", window_s: float = 10.0) -> None:
        self.kind, self.window_s = kind, window_s
        self.figure = None
        self._handle = None

    def __call__(self, runs: list[DeviceRun]) -> None:
        import matplotlib.pyplot as plt

        shown = [r for r in runs if r.writer is not None]
        if not shown:
            return
        if self.figure is None:
            self.figure, axes = plt.subplots(len(shown), 1, figsize=(9, 2.2 * len(shown)), squeeze=False,
                                             sharex=True)
            plt.close(self.figure)  # drawn through display(), not by the notebook's inline backend
        for ax, run in zip(self.figure.axes, shown):
            ax.clear()
            names = run.writer.names
            pattern = re.compile(rf"_{self.kind}(_[a-z]+)?$")
            columns = [j for j, n in enumerate(names) if pattern.search(n)]
            points = {run.writer.channels["tracked_point"].iloc[j] for j in columns}
            recent = _snapshot(run.writer.recent)
            if recent and columns:
                end = recent[-1][0]
                recent = [(t, row) for t, row in recent if t >= end - self.window_s]
                times = [t for t, _ in recent]
                for j in columns:
                    label = names[j].rsplit("_", 1)[-1] if len(points) == 1 else names[j]
                    ax.plot(times, [row[j] for _, row in recent], lw=0.8, label=label)
                ax.legend(loc="upper left", fontsize=7)
            unit = run.writer.channels["units"].iloc[columns[0]] if columns else "n/a"
            raw = run.writer.channels["raw_units"].iloc[columns[0]] if columns else "n/a"
            ax.set_ylabel(f"{self.kind} [{unit if unit != 'n/a' else raw}]")
            ax.set_title(f"{run.tracksys} ({run.device.kind})" + (" SIMULATED" if run.device.simulated else ""),
                         fontsize=9)
        self.figure.axes[-1].set_xlabel("time since start [s]")
        try:
            from IPython.display import display
        except ImportError:
            return
        if self._handle is None:
            self._handle = display(self.figure, display_id=True)
        else:
            self._handle.update(self.figure)


def print_progress(line: str, stream=None) -> None:
    """Show a progress line: rewritten in place on a terminal, one line every few seconds otherwise."""
    stream = stream or sys.stderr
    if stream.isatty():
        stream.write("\r" + line[:200].ljust(120))
        stream.flush()
        return
    now = time.monotonic()
    if now - getattr(print_progress, "_last", 0.0) >= 5.0:
        print_progress._last = now
        stream.write(line + "\n")
        stream.flush()


__all__ = ["record", "repair", "parse_placements", "open_device", "open_device_checked", "LivePlot", "RecordResult",
           "RecordError", "DeviceRun", "IncrementalRecording", "DEVICE_HELP", "FLUSH_INTERVAL_S"]
