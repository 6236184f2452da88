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

Where it lives
--------------
This module runs the session (one thread per device, the run number, the common clock);
:mod:`limbkit.devices.device_specs` opens the devices, :mod:`limbkit.devices.recording_files` writes one device's
files, :mod:`limbkit.devices.repair` closes interrupted recordings and :mod:`limbkit.devices.live_view` draws a
live view in Jupyter.

Time base
---------
``time`` is the host's receive time in seconds from the common start of the recording (the same origin for
every device, so devices recorded together are aligned to within their transport latency). It is made
non-decreasing: a report holding two samples dates the older one a period earlier, which could otherwise fall
before the previous report's newer sample. The device counter column lets an analysis use the device's own
clock instead.
"""

from __future__ import annotations

import contextlib
import datetime
import os
import re
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

from limbkit._io import FolderLock
from limbkit._version import __version__
from limbkit.devices.device_specs import (
    DEVICE_HELP,
    HID_IDS,
    HID_WIIMOTE_MODULE,
    OpenDevice,
    hid_wiimote_problem,
    open_device,
    open_device_checked,
)
from limbkit.devices.errors import DeviceDisconnected, RecordError
from limbkit.devices.guide import ProtocolError, ProtocolGuide
from limbkit.devices.live_view import LivePlot
from limbkit.devices.reader import ReaderStats
from limbkit.devices.recording_files import IncrementalRecording, write_failure_message
from limbkit.devices.repair import RepairAction, repair
from limbkit.devices.transport import CaptureWriter, TappedTransport, read_capture
from limbkit.placement import Placement, PlacementError, parse_assignment, parse_placement
from limbkit.recording import (
    bids_stem,
    check_label,
    scans_path,
    update_scans,
    write_dataset_description,
    write_readme,
)

FLUSH_INTERVAL_S = 0.5
"""Longest time between two flushes of a device's files (a crash loses at most this much of a recording)."""
POLL_TIMEOUT_S = 0.05
CONFIGURE_TIMEOUT_S = 30.0
DEFAULT_SUBJECT = "01"
DEFAULT_TASK = "recording"

_DATASET_README = """# Recordings made with limbkit record

Each `sub-*/motion/*_motion.tsv` holds one device's samples in its raw units (see the `_channels.tsv` beside
it), with `time` the host's receive time in seconds from the recording's common start. `sourcedata/` keeps
every byte each device sent and received (`*_capture.lkcap`), which `limbkit record --device replay:FILE`
plays back. Recordings from device twins (`sim-*`) are SIMULATED and say so in their `_motion.json`
(`limbkit.synthetic`). A recording whose `_motion.json` says `"complete": false` was interrupted: run
`limbkit repair` on this folder.
"""


@dataclass
class DeviceRun:
    """One device of a recording: its thread's state, for progress lines and the final report."""

    spec: str | OpenDevice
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
    placement: Placement | None = None
    """The :class:`limbkit.placement.Placement` given with ``--placement``, or None."""
    capture: CaptureWriter | None = None
    """The :class:`limbkit.devices.transport.CaptureWriter` of this device's bytes (created when the run is
    claimed)."""
    write_error: str | None = None
    """Why this device's files could not be written (file and reason, e.g. a full disk), or None."""

    @property
    def stats(self) -> ReaderStats | None:
        """The reader's counters (frames, corrupt, missed ...), or None before the device is open."""
        return self.device.reader.stats if self.device is not None else None

    def opened_device(self) -> OpenDevice:
        """The device of this run, which :func:`record` opens before it claims the run or starts its thread."""
        assert self.device is not None, "the device is opened before its run is claimed or started"
        return self.device


@dataclass
class RecordResult:
    """What :func:`record` did: per device its files, counts and problems."""

    root: Path
    runs: list[DeviceRun]
    start_monotonic: float
    duration_s: float
    acq_time: str

    def ok(self) -> bool:
        """True when every device recorded samples without an error."""
        return all(r.error is None and r.writer is not None and r.writer.samples_written > 0 for r in self.runs)


def _tracksys_labels(specs: list[str | OpenDevice]) -> list[tuple[str, int]]:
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
    runs = [
        int(m.group(1))
        for directory in (folder, *others)
        if directory.is_dir()
        for p in directory.iterdir()
        if (m := pattern.match(p.name))
    ]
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
        with contextlib.suppress(OSError):
            path.rmdir()


def _claim_run(
    runs: list[DeviceRun],
    folder: Path,
    capture_folder: Path,
    subject: str,
    task: str,
    session: str | None,
    run: int | None,
) -> int:
    """Choose the run number and create every device's capture file, atomically with respect to other recorders.

    The choice is made under an exclusive lock of the capture folder, and each capture is created with
    ``O_EXCL``; should a capture exist nonetheless (a recorder that does not lock), the next number is tried. An
    explicit ``run`` that is taken is a :class:`RecordError` naming the file.
    """
    with FolderLock(capture_folder):
        number = run if run is not None else _next_run(folder, subject, task, session, capture_folder)
        for _ in range(1000):
            stems = {r.tracksys: bids_stem(subject, task, r.tracksys, session, number) for r in runs}
            taken = [
                path
                for stem in stems.values()
                for path in (folder / f"{stem}_motion.tsv", capture_folder / f"{stem}_capture.lkcap")
                if path.exists()
            ]
            if run is not None and taken:
                raise RecordError(f"{taken[0]} exists; choose another --run (or leave it out for the next free one)")
            try:
                if taken:
                    raise FileExistsError(str(taken[0]))
                for device_run in runs:
                    device = device_run.opened_device()
                    device_run.capture = CaptureWriter(
                        capture_folder / f"{stems[device_run.tracksys]}_capture.lkcap",
                        device=device.kind,
                        packet=device.reader.transport.packet,
                        description=device.transport_description + (" (simulated twin)" if device.simulated else ""),
                        provenance=device.provenance,
                        exclusive=True,
                    )
                return number
            except BaseException as error:
                for device_run in runs:  # only the captures this attempt created (O_EXCL): they hold nothing yet
                    if device_run.capture is not None:
                        with contextlib.suppress(OSError):
                            device_run.capture.close()
                        device_run.capture.path.unlink(missing_ok=True)
                        device_run.capture = None
                if not isinstance(error, FileExistsError):
                    raise
                if run is not None:
                    raise RecordError(f"{error.filename or error} exists; choose another --run") from None
                number += 1
    raise RecordError(f"{capture_folder}: no free run number found")


def _device_meta(run: DeviceRun, task: str, acq_time: str) -> dict[str, Any]:
    device = run.opened_device()
    reader = device.reader
    model = reader.model_name + (" (simulated twin)" if device.simulated else "")
    serial = str(reader.info.get("serial_number") or reader.info.get("device_id") or "n/a")
    return {
        "TaskName": task,
        "TaskDescription": "recorded with 'limbkit record'"
        + (" from a device twin: the data are SIMULATED (limbkit.sim)" if device.simulated else ""),
        "TrackingSystemName": run.tracksys,
        "Manufacturer": reader.manufacturer or "n/a",
        "ManufacturersModelName": model or "n/a",
        "DeviceSerialNumber": serial,
        "SoftwareVersions": f"limbkit {__version__}",
        "SamplingFrequency": float(reader.rate_hz),
        "limbkit": {
            "synthetic": bool(device.simulated),
            **(device.provenance or {}),
            "device": device.kind,
            "device_info": reader.info,
            "transport": device.transport_description,
            "time_base": "host monotonic receive time, s from the recording's common start, made non-decreasing",
            "acq_time": acq_time,
            **({"placement": run.placement.as_meta()} if run.placement is not None else {}),
        },
    }


def _acquisition(run: DeviceRun, complete: bool) -> dict[str, Any]:
    stats = run.opened_device().reader.stats
    return {
        "complete": complete,
        "samples": run.writer.samples_added if run.writer else 0,
        "frames": stats.frames,
        "corrupt_frames": stats.corrupt,
        "skipped_bytes": stats.skipped_bytes,
        "missed_samples": stats.missed,
        "ignored_reports": stats.ignored,
        "samples_before_start": run.samples_before_start,
        "disconnected": run.disconnected,
        "capture": str(run.capture_path.name) if run.capture_path else None,
    }


def _close_capture(run: DeviceRun) -> None:
    capture = run.capture
    assert capture is not None  # created when the run was claimed, before any thread started
    try:
        capture.close()
    except OSError as error:
        if run.write_error is None:
            run.write_error = write_failure_message(error, capture.path)
    run.capture_path = capture.path


def _device_thread(
    run: DeviceRun,
    folder: Path,
    stem: str,
    task: str,
    start: threading.Event,
    stop: threading.Event,
    clock: dict[str, Any],
    guide: ProtocolGuide | None = None,
) -> None:
    device = run.opened_device()
    reader = device.reader
    capture = run.capture
    assert capture is not None  # created when the run was claimed, before this thread started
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
                    latest = run.writer.latest_time
                    onset = latest if latest is not None else max(clock["now"]() - clock["t0"], 0.0)
                    run.writer.add_event(onset, 0.0, "device_disconnected")
                break
            if start.is_set() and run.writer is None:
                run.writer = IncrementalRecording(
                    folder,
                    stem,
                    reader,
                    run.tracksys,
                    _device_meta(run, task, clock["acq_time"]),
                    placement=run.placement.text() if run.placement is not None else None,
                    event_levels=guide.levels() if guide is not None else None,
                )
                if guide is not None:
                    guide.attach(
                        run.tracksys,
                        run.writer.names,
                        run.writer.channels,
                        device.kind,
                        reader.info,
                        reader.rate_hz,
                    )
            batch = []
            for sample in samples:
                if not start.is_set() or sample.host_time_s < clock["t0"]:
                    run.samples_before_start += 1
                    continue
                if sample.host_time_s >= clock["t_end"]:
                    continue
                assert run.writer is not None  # created at the first poll after the start, before its samples
                t = run.writer.add(sample.host_time_s - clock["t0"], sample.values)
                batch.append(run.writer.recent[-1])
                if sample.missed:
                    run.missed_events += 1
                    run.writer.add_event(
                        max(t - sample.missed * missed_span_s, 0.0),
                        sample.missed * missed_span_s,
                        "samples_missed",
                        sample.missed,
                    )
            if guide is not None and batch:
                assert run.writer is not None  # the batch holds samples written to it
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
                    run.write_error = write_failure_message(
                        error, run.writer.motion_path if run.writer else capture.path
                    )
                    stop.set()
                    break
                last_flush = now
            if start.is_set() and clock["now"]() >= clock["t_end"] + 0.2:
                break
    finally:
        with contextlib.suppress(Exception):  # the device may already be gone; its data are safe
            reader.close()
        _close_capture(run)


def _progress_line(runs: list[DeviceRun], elapsed: float, duration: float) -> str:
    parts = []
    for run in runs:
        stats = run.opened_device().reader.stats
        written = run.writer.samples_added if run.writer else 0
        rate = written / elapsed if elapsed > 0 else 0.0
        state = " DISCONNECTED" if run.disconnected else ""
        parts.append(
            f"{run.tracksys}: {written} samples {rate:5.1f} Hz, missed {stats.missed}, corrupt {stats.corrupt}{state}"
        )
    return f"[{min(elapsed, duration):5.1f}/{duration:.0f} s] " + " | ".join(parts)


def parse_placements(assignments, labels: list[str], kinds: list[str]) -> dict[str, Placement]:
    """``--placement TRACKSYS=PLACEMENT`` texts as ``tracksys -> Placement``; RecordError naming a bad one.

    ``labels`` and ``kinds`` are the recording's tracksys labels and their device kinds (the default axes of a
    placement depend on the device, :data:`limbkit.placement.DEFAULT_AXES`).
    """
    found: dict[str, Placement] = {}
    for text in assignments or ():
        try:
            tracksys, placement = parse_assignment(text)
        except PlacementError as error:
            raise RecordError(str(error)) from None
        if tracksys not in labels:
            raise RecordError(
                f"--placement {text!r}: unknown tracksys '{tracksys}'; this recording's devices are {', '.join(labels)}"
            )
        if tracksys in found:
            raise RecordError(f"--placement {text!r}: tracksys '{tracksys}' is placed twice")
        try:
            found[tracksys] = parse_placement(placement, kinds[labels.index(tracksys)])
        except PlacementError as error:
            raise RecordError(f"--placement {text!r}: {error}") from None
    return found


def record(
    devices: list[str | OpenDevice],
    duration_s: float,
    out: str | os.PathLike,
    *,
    subject: str = DEFAULT_SUBJECT,
    task: str | None = None,
    session: str | None = None,
    run: int | None = None,
    progress: Callable[[str], None] | None = None,
    stop: threading.Event | None = None,
    on_update: Callable[[list[DeviceRun]], None] | None = None,
    protocol=None,
    placements=None,
    clock: Callable[[], float] | None = None,
) -> RecordResult:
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
            check_label(label, entity)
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
    runs = [
        DeviceRun(spec, tracksys, placement=placed.get(tracksys))
        for spec, (tracksys, _) in zip(devices, labels, strict=True)
    ]

    stop = stop or threading.Event()
    start = threading.Event()
    timing: dict[str, Any] = {"t0": float("inf"), "t_end": float("inf"), "acq_time": "", "now": now_fn}
    opened: list[DeviceRun] = []
    try:
        # Every device is opened before anything is created: a device that is missing leaves no trace.
        for device_run, (_, index) in zip(runs, labels, strict=True):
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
        threads: list[threading.Thread] = []
        for device_run in runs:
            stem = bids_stem(subject, task, device_run.tracksys, session, run_number)
            thread = threading.Thread(
                target=_device_thread,
                name=f"limbkit-record-{device_run.tracksys}",
                args=(device_run, folder, stem, task, start, stop, timing, guide),
                daemon=True,
            )
            device_run.thread = thread
            threads.append(thread)
            thread.start()
        deadline = time.monotonic() + CONFIGURE_TIMEOUT_S
        for device_run in runs:
            device = device_run.opened_device()
            label = device_run.spec if isinstance(device_run.spec, str) else device.kind
            if not device_run.configured.wait(max(deadline - time.monotonic(), 0.0)):
                assert device_run.capture is not None  # created when the run was claimed
                raise RecordError(
                    f"{label} ({device_run.tracksys}): configuration did not finish in "
                    f"{CONFIGURE_TIMEOUT_S:.0f} s; its dialogue is kept in {device_run.capture.path}"
                )
            if device_run.error is not None:
                hint = ""
                if device.kind == "psmove" and "feature report 0x10" in str(device_run.error):
                    hint = (
                        "\nOn the command line: --device psmove:calibration=FILE (psmoveapi's "
                        "~/.psmoveapi/<address>.calibration) or --device psmove:calibration=none"
                    )
                kept = f"; its dialogue is kept in {device_run.capture.path}" if device_run.capture else ""
                raise RecordError(
                    f"{label} ({device_run.tracksys}): {device_run.error}{kept}{hint}"
                ) from device_run.error
        timing["acq_time"] = datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%dT%H:%M:%S.%fZ")
        timing["t_end"] = (t0 := now_fn()) + duration_s
        timing["t0"] = t0
        start.set()
        while any(thread.is_alive() for thread in threads):
            for thread in threads:
                thread.join(timeout=0.5 / len(runs))
            if progress is not None:
                progress(_progress_line(runs, now_fn() - t0, duration_s))
            if on_update is not None:
                on_update(runs)
            if guide is not None:
                guide.show()
                if guide.stop_when_done and len(guide.devices) == len(runs) and guide.complete:
                    stop.set()
            if stop.is_set():
                timing["t_end"] = min(timing["t_end"], now_fn())
    finally:
        stop.set()
        for device_run in runs:
            if device_run.thread is not None:
                device_run.thread.join(timeout=10.0)
            elif device_run.capture is not None:  # claimed, but its thread never started
                _close_capture(device_run)
        for device_run in opened:
            device_run.opened_device().cleanup()

    end = min(now_fn(), timing["t_end"]) - timing["t0"]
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
        writer.extend_disconnections(end)
        try:
            writer.flush(acquisition=_acquisition(device_run, complete=True))
        except (OSError, RecordError) as error:
            device_run.write_error = write_failure_message(error, writer.motion_path)
        finally:
            writer.close()
        if writer.samples_written and device_run.write_error is None:
            scans[f"motion/{writer.stem}_motion.tsv"] = timing["acq_time"][:19]
    failures = [r.write_error for r in runs if r.write_error is not None]
    if scans:
        scans_file = scans_path(root, subject, session)
        try:
            update_scans(scans_file, scans)
        except OSError as error:
            failures.append(write_failure_message(error, scans_file))
    if failures:
        raise RecordError(
            f"{'; '.join(failures)}; the recording stopped there and what was written before is "
            f"kept: fix the cause (free disk space), then run 'limbkit repair {root}'"
        )
    if guide is not None:
        guide.show()
    return RecordResult(root, runs, timing["t0"], duration_s, timing["acq_time"])


_last_progress_print_s = 0.0
"""When :func:`print_progress` last wrote a line to a stream that is not a terminal (host monotonic s)."""


def print_progress(line: str, stream: TextIO | None = None) -> None:
    """Show a progress line: rewritten in place on a terminal, one line every few seconds otherwise."""
    stream = stream or sys.stderr
    if stream.isatty():
        stream.write("\r" + line[:200].ljust(120))
        stream.flush()
        return
    global _last_progress_print_s
    now = time.monotonic()
    if now - _last_progress_print_s >= 5.0:
        _last_progress_print_s = now
        stream.write(line + "\n")
        stream.flush()


__all__ = [
    "record",
    "repair",
    "parse_placements",
    "open_device",
    "open_device_checked",
    "LivePlot",
    "RecordResult",
    "RecordError",
    "DeviceRun",
    "IncrementalRecording",
    "DEVICE_HELP",
    "FLUSH_INTERVAL_S",
    "OpenDevice",
    "HID_IDS",
    "HID_WIIMOTE_MODULE",
    "hid_wiimote_problem",
    "RepairAction",
    "print_progress",
]
