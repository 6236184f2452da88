"""A PS Move controller twin: the HID reports a CECH-ZCM1 or CECH-ZCM2 would send, made from simulated samples.

:class:`PSMoveTwin` is a packet :class:`~limbkit.devices.transport.Transport` that behaves like the controller
opened through ``hidapi`` (there is no kernel HID emulation here): it answers feature report 0x10 with its
calibration blocks in turn and feature report 0x04 with its Bluetooth address, takes LED output reports 0x06,
and streams input reports 0x01 built by :func:`limbkit.devices.psmove.encode_input` from the samples of
:func:`limbkit.devices.twins.source.twin_recording` (the simulated six-position session of one unit, 60 Hz,
labelled synthetic), or with ``task=`` of :func:`limbkit.devices.twins.source.arm_playback` (the same unit strapped
to the upper arm or the forearm, performing an arm task; see "Arm tasks" below).

Reports
-------
* ZCM1: report ``n`` carries sim samples ``2n`` (older half-frame) and ``2n + 1`` (newer half-frame), so at the
  sim's 60 samples/s it sends 30 reports/s. The controller has one magnetometer reading per report; the twin
  sends the magnetometer of the newer sample ``2n + 1`` (the reading closest to the report's time). A reader
  therefore gets the sim's ``mag`` exactly for odd sample indices and the following sample's value for even
  ones; :attr:`PSMoveTwin.sent` holds what was actually put on the wire.
* ZCM2: report ``n`` carries sample ``n`` (acc and gyr; the ZCM2 has no magnetometer, the sim's ``mag`` is
  dropped), 60 reports/s.
* Sequence counter ``n mod 16``; battery 5 (full); buttons and trigger released; temperature word fixed at
  :data:`TWIN_TEMPERATURE_RAW`; 16-bit timestamp ``round(n * TIMESTAMP_TICKS_PER_S / report_rate) mod 65536``.
  [unverified] The unit of the controller's timestamp is not stated by the references; the twin uses
  :data:`TIMESTAMP_TICKS_PER_S`.
* ``drop_every=k`` loses every k-th report (reports ``k-1, 2k-1, ...``, 0-based): its samples and counter value
  are used up but it is never delivered, as a report lost over Bluetooth.

Calibration
-----------
The factory calibration blob describes the simulated unit (``recording.meta['limbkit']['true_parameters']``):
with the sim's model ``y = (I + diag(scale_error)) x + offset`` in SI units and ``counts = round(y * k)``
(``k`` = ``counts_per_mps2`` or ``counts_per_rad_s``), each factory pose is the reading of the unit with +-1 g
(:data:`limbkit.frames.GRAVITY_MPS2`) along one raw axis and 0 on the others, and each gyro reference is the
reading at the reference rate (ZCM1: bias at rest and +80 rpm; ZCM2: drift at rest, +90 rpm and -90 rpm).
The unit's ``offset`` and ``scale_error`` (``true_parameters['unit']``) are used, not the power-up turn-on bias or
the drift of one session, which a factory calibration cannot know. The decoded conversion therefore maps the
twin's +-1 g readings to +-1 g within half a count.

Timing
------
``realtime=True`` paces reports by ``time.monotonic`` at the report rate (for ``limbkit record``);
``realtime=False`` returns the next report at once on every read (fast tests). ``disconnect_after_s`` makes reads
raise :class:`DeviceDisconnected` once that much device time has passed (wall time when realtime).

Arm tasks
---------
With ``task=`` the twin plays grid samples of :class:`~limbkit.devices.twins.source.ArmPlayback`, sample ``k``
measured at host time ``epoch + k / 60`` (:class:`~limbkit.devices.twins.source.PlaybackEpoch`, shared by the
twins open at the same time unless one is given). ZCM1 report ``r`` carries samples ``2r`` and ``2r + 1`` and is
due when its newer sample was measured, ``epoch + (2r + 1) / 60`` (ZCM2: sample ``r`` at ``epoch + r / 60``); the
first report sent is the first one due at or after the first read, so a twin that starts streaming late joins
the motion where it is. Without pacing (``realtime=False``) the reports follow each other from there at once. The
sequence counter and the timestamp count the reports sent, as above. The factory calibration describes the same
unit as in the six-position session (``<device>1`` under ``seed``).
"""

from __future__ import annotations

import time

from limbkit.devices import psmove
from limbkit.devices.errors import DecodeError, DeviceDisconnected, TransportError
from limbkit.devices.transport import HidDeviceInfo, Transport
from limbkit.devices.twins.source import TaskPlayback, sample_at, twin_recording
from limbkit.frames import GRAVITY_MPS2

TIMESTAMP_TICKS_PER_S = 1000.0
"""Ticks per second of the twin's 16-bit report timestamp [unverified for a real controller]."""
TWIN_TEMPERATURE_RAW = 0x5C0
"""The twin's fixed 12-bit temperature word (an arbitrary plausible value; not converted by limbkit)."""
TWIN_BT_ADDRESS = "00:06:f7:00:00:01"
"""The twin controller's Bluetooth address (reported by feature report 0x04)."""
TWIN_HOST_ADDRESS = "00:1a:7d:da:71:13"
"""The host address the twin says it is paired with."""

BUSES = ("any", "bluetooth", "usb")


def _counts(value_si: float, counts_per_unit: float) -> int:
    return int(max(-0x8000, min(0x7FFF, round(value_si * counts_per_unit))))


def calibration_for_recording(recording, model: str = psmove.ZCM1) -> psmove.PSMoveCalibrationData:
    """The factory calibration a controller would hold for the simulated unit of ``recording`` (see module doc).

    Parameters
    ----------
    recording : limbkit.recording.Recording
        A simulated PS Move recording with ``meta['limbkit']['true_parameters']``.
    model : {"ZCM1", "ZCM2"}
        Which blob layout the calibration is for (ZCM1: bias and +80 rpm; ZCM2: drift, +-90 rpm).
    """
    params = recording.info["true_parameters"]
    unit = params["unit"]
    acc_k = float(params["acc"]["counts_per_mps2"])
    gyr_k = float(params["gyr"]["counts_per_rad_s"])
    acc_gain = [1.0 + float(s) for s in unit["acc"]["scale_error"]]
    acc_offset = [float(o) for o in unit["acc"]["offset"]]
    gyr_gain = [1.0 + float(s) for s in unit["gyr"]["scale_error"]]
    gyr_offset = [float(o) for o in unit["gyr"]["offset"]]

    def accel_reading(axis: int, sign: int) -> tuple[int, int, int]:
        x, y, z = (
            _counts(acc_gain[j] * (sign * GRAVITY_MPS2 if j == axis else 0.0) + acc_offset[j], acc_k) for j in range(3)
        )
        return x, y, z

    # Which pose (index 0..5) reads -1 g / +1 g on each raw axis: the layout of PROTOCOLS.md 1.4.
    minus_plus = {psmove.ZCM1: ((1, 3), (5, 4), (2, 0)), psmove.ZCM2: ((1, 0), (3, 2), (5, 4))}[model]
    poses: list = [None] * 6
    for axis, (minus_pose, plus_pose) in enumerate(minus_plus):
        poses[minus_pose] = accel_reading(axis, -1)
        poses[plus_pose] = accel_reading(axis, +1)

    def gyro_reading(rate_rad_s: float) -> tuple[int, int, int]:
        x, y, z = (_counts(gyr_gain[j] * rate_rad_s + gyr_offset[j], gyr_k) for j in range(3))
        return x, y, z

    rest = gyro_reading(0.0)
    if model == psmove.ZCM1:
        plus = gyro_reading(psmove.ZCM1_GYRO_REFERENCE_RAD_S)
        return psmove.PSMoveCalibrationData(model=model, accel_poses=tuple(poses), gyro_bias=rest, gyro_plus=plus)
    half = psmove.ZCM2_GYRO_SPAN_RAD_S / 2
    return psmove.PSMoveCalibrationData(
        model=model,
        accel_poses=tuple(poses),
        gyro_bias=rest,
        gyro_plus=gyro_reading(half),
        gyro_minus=gyro_reading(-half),
    )


class PSMoveTwin(TaskPlayback, Transport):
    """A simulated PS Move behind the HID transport interface.

    Parameters
    ----------
    recording : Recording, optional
        The simulated raw recording to play (default ``twin_recording("psmove", seed=seed)``).
    model : {"ZCM1", "ZCM2"}
        Which controller to be.
    seed : int
        The simulated unit (``psmove1`` under this seed) and seed of the default recording.
    task : str, optional
        Play this arm task (``elbowExtension``, ``abductionHealthy``, ...; see the module's "Arm tasks") instead
        of the six-position session.
    segment : {"upperarm", "forearm"}
        With ``task``: the segment the controller is strapped to (default upper arm), with the task's nominal
        mounting of a PS Move there (x along the segment towards the proximal joint, z out of the lateral side).
    run : int, optional
        With ``task``: the run of a task that has several (``abductionHealthy`` 1 or 2; default 1).
    epoch : PlaybackEpoch or float, optional
        With ``task``: when the task starts on ``clock``; default the epoch shared by the twins open now
        (:func:`~limbkit.devices.twins.source.join_shared_epoch`).
    realtime : bool
        Pace reports at the report rate (True) or return one on every read (False).
    disconnect_after_s : float, optional
        Reads raise :class:`DeviceDisconnected` after this much device time (wall time when realtime).
    drop_every : int, optional
        Lose every ``drop_every``-th report (counter and samples advance, nothing is delivered).
    bus : {"any", "bluetooth", "usb"}
        ``"any"`` answers feature reports and streams (convenient for tests). ``"bluetooth"`` streams but refuses
        feature report 0x10 (as the calibration is read over USB, PROTOCOLS.md 1.1). ``"usb"`` answers feature
        reports and takes LED reports but streams no sensors (reads time out).
    clock, sleep : callables
        Time source and sleep used when ``realtime`` (``time.monotonic``, ``time.sleep``).

    Attributes
    ----------
    sent : list of PSMoveInput
        The reports put on the wire, decoded, in order (dropped reports excluded).
    sent_sample_indices : list of tuple of int
        The sim sample indices of each sent report (ZCM1: ``(2n, 2n + 1)``; ZCM2: ``(n,)``); with ``task`` the
        grid sample indices (negative before the task's start).
    sent_times_s : list of float
        With ``task``: the host time (``clock``) at which each sent sample was measured, in the order of
        ``sent_sample_indices`` flattened.
    leds : PSMoveLeds or None
        The last LED state the host set.
    led_history : list of (float, PSMoveLeds)
        Every LED report received, with the twin's device time (s) when it arrived.
    written : list of bytes
        Every output report received.
    info : HidDeviceInfo
        Vendor/product id (Sony, 0x03D5 or 0x0C5E) as :class:`~limbkit.devices.transport.HidTransport` has it.
    calibration_blob : bytes
        The factory calibration blob the twin answers feature report 0x10 with.
    """

    packet = True

    def __init__(
        self,
        recording=None,
        *,
        model: str = psmove.ZCM1,
        seed: int = 0,
        realtime: bool = True,
        disconnect_after_s: float | None = None,
        drop_every: int | None = None,
        bus: str = "any",
        clock=time.monotonic,
        sleep=time.sleep,
        task: str | None = None,
        segment: str | None = None,
        run: int | None = None,
        epoch=None,
    ) -> None:
        if model not in psmove.MODELS:
            raise ValueError(f"PS Move model must be one of {psmove.MODELS}, got {model!r}")
        if drop_every is not None and (not isinstance(drop_every, int) or drop_every < 2):
            raise ValueError(f"drop_every must be an integer >= 2 (or None), got {drop_every!r}")
        if bus not in BUSES:
            raise ValueError(f"bus must be one of {BUSES}, got {bus!r}")
        recording = self._init_task("psmove", task, segment, seed, run, epoch, clock, recording)
        self.recording = recording if recording is not None else twin_recording("psmove", seed=seed)
        self.model = model
        self.realtime = realtime
        self.disconnect_after_s = disconnect_after_s
        self.drop_every = drop_every
        self.bus = bus
        self._clock = clock
        self._sleep = sleep
        self.samples_per_report = 2 if model == psmove.ZCM1 else 1
        self.sample_rate_hz = float(self.recording.fs_hz)
        self.report_rate_hz = self.sample_rate_hz / self.samples_per_report
        product_id = psmove.PRODUCT_ID_ZCM1 if model == psmove.ZCM1 else psmove.PRODUCT_ID_ZCM2
        self.info = HidDeviceInfo(
            path=f"twin:psmove-{model.lower()}-{bus}".encode(),
            vendor_id=psmove.VENDOR_ID,
            product_id=product_id,
            serial_number=TWIN_BT_ADDRESS,
            product="Motion Controller (twin)",
            interface_number=0,
        )
        self.description = (
            f"PS Move twin (CECH-{model}, {bus}, simulated, {'realtime' if realtime else 'as fast as read'})"
        )
        self.calibration = calibration_for_recording(self.recording, model)
        self.calibration_blob = psmove.encode_calibration_blob(self.calibration)
        self._calibration_reports = psmove.calibration_feature_reports(self.calibration_blob, model)
        self._next_block = 0
        self.feature_requests: list[tuple[int, int]] = []
        self.sent: list[psmove.PSMoveInput] = []
        self.sent_sample_indices: list[tuple[int, ...]] = []
        self.leds: psmove.PSMoveLeds | None = None
        self.led_history: list[tuple[float, psmove.PSMoveLeds]] = []
        self.written: list[bytes] = []
        self.written_errors: list[str] = []
        self.dropped = 0
        self._report_index = 0  # next report to produce (dropped ones included)
        self._grid_offset = 0  # task mode: grid report index = report index + offset
        self._epoch_seen: float | None = None
        self._start: float | None = None
        self._closed = False

    # ---------------------------------------------------------------------------------------------- timing

    @property
    def device_time_s(self) -> float:
        """Seconds the twin has been streaming: wall time since the first read (realtime), else the time of
        the next report (reports produced / report rate).
        """
        if self.realtime:
            return 0.0 if self._start is None else self._clock() - self._start
        return self._report_index / self.report_rate_hz

    def _check_open(self) -> None:
        if self._closed:
            raise DeviceDisconnected(f"{self.description}: closed")

    # ---------------------------------------------------------------------------------------------- reports

    def _sample(self, index: int) -> dict:
        if self.playback is not None:
            return self.playback.sample(index)
        return sample_at(self.recording, index)

    def _build_report(self, n: int) -> tuple[psmove.PSMoveInput, tuple[int, ...]]:
        grid = n + self._grid_offset
        if self.model == psmove.ZCM1:
            indices: tuple[int, ...] = (2 * grid, 2 * grid + 1)
            older, newer = (self._sample(i) for i in indices)
            data = psmove.PSMoveInput(
                model=psmove.ZCM1,
                buttons=0,
                sequence=n % psmove.SEQUENCE_MODULUS,
                trigger_frames=(0, 0),
                timestamp=self._timestamp(n),
                battery=psmove.BATTERY_FULL,
                accel_frames=(tuple(older["acc"]), tuple(newer["acc"])),
                gyro_frames=(tuple(older["gyr"]), tuple(newer["gyr"])),
                temperature_raw=TWIN_TEMPERATURE_RAW,
                magnetometer=tuple(newer["mag"]),
                ext_connected=False,
                ext_data=bytes(5),
            )
        else:
            indices = (grid,)
            sample = self._sample(grid)
            data = psmove.PSMoveInput(
                model=psmove.ZCM2,
                buttons=0,
                sequence=n % psmove.SEQUENCE_MODULUS,
                trigger_frames=(0, 0),
                timestamp=self._timestamp(n),
                battery=psmove.BATTERY_FULL,
                accel_frames=(tuple(sample["acc"]),) * 2,
                gyro_frames=(tuple(sample["gyr"]),) * 2,
                temperature_raw=TWIN_TEMPERATURE_RAW,
            )
        return data, indices

    def _timestamp(self, n: int) -> int:
        return int(round(n * TIMESTAMP_TICKS_PER_S / self.report_rate_hz)) & 0xFFFF

    def _is_dropped(self, n: int) -> bool:
        return self.drop_every is not None and (n + 1) % self.drop_every == 0

    def _emit(self) -> bytes:
        """The next delivered report (skipping dropped ones)."""
        while self._is_dropped(self._report_index):
            self._report_index += 1
            self.dropped += 1
        data, indices = self._build_report(self._report_index)
        self._report_index += 1
        self.sent.append(data)
        self.sent_sample_indices.append(indices)
        if self.playback is not None:
            epoch_s = self._started_epoch_s()
            self.sent_times_s.extend(epoch_s + i / self.sample_rate_hz for i in indices)
        return psmove.encode_input(data)

    def _align_to_epoch(self, now: float) -> None:
        """Task mode: make the next report the first one due at or after ``now`` (at the first read, and again
        when the epoch has moved).
        """
        if self.playback is None or self._epoch_seen == self._task_epoch().start(now):
            return
        first = self._grid_first(now, self.samples_per_report / self.sample_rate_hz, self.samples_per_report - 1)
        self._grid_offset = first - self._report_index
        self._epoch_seen = self._started_epoch_s()

    def _due(self, index: int) -> float:
        """Host time at which report ``index`` (counting every report, dropped ones included) is due."""
        if self.playback is None:
            assert self._start is not None  # set by the first read
            return self._start + index / self.report_rate_hz
        last = self.samples_per_report * (index + self._grid_offset) + self.samples_per_report - 1
        return self._started_epoch_s() + last / self.sample_rate_hz

    def read(self, timeout_s: float) -> bytes:
        """The next input report 0x01 (``b""`` when none is due within ``timeout_s`` or over USB)."""
        self._check_open()
        if self.bus == "usb":  # sensors do not stream over USB (PROTOCOLS.md 1.1)
            if self.realtime:
                self._sleep(max(timeout_s, 0.0))
            return b""
        if not self.realtime:
            if self.disconnect_after_s is not None and self.device_time_s >= self.disconnect_after_s:
                raise DeviceDisconnected(f"{self.description}: disconnected after {self.disconnect_after_s} s")
            if self.playback is not None and self._epoch_seen is None:
                self._align_to_epoch(self._clock())
            return self._emit()
        now = self._clock()
        if self._start is None:
            self._start = now
        self._align_to_epoch(now)
        # Reports the skipped-over dropped ones included: the next delivered report's index and due time.
        index = self._report_index
        while self._is_dropped(index):
            index += 1
        due = self._due(index)
        end = None if self.disconnect_after_s is None else self._start + self.disconnect_after_s
        event = due if end is None else min(due, end)
        if event - now > timeout_s:
            self._sleep(max(timeout_s, 0.0))
            return b""
        if event > now:
            self._sleep(event - now)
        if end is not None and event >= end:
            raise DeviceDisconnected(f"{self.description}: disconnected after {self.disconnect_after_s} s")
        return self._emit()

    def write(self, data: bytes) -> None:
        """Take an output report; LED report 0x06 sets :attr:`leds` and is logged in :attr:`led_history`."""
        self._check_open()
        data = bytes(data)
        self.written.append(data)
        if data[:1] == bytes([psmove.LED_REPORT_ID]):
            try:
                leds = psmove.decode_led_report(data)
            except DecodeError as error:  # hidapi would send it; a real controller ignores a malformed report
                self.written_errors.append(str(error))
                return
            self.leds = leds
            self.led_history.append((self.device_time_s, leds))

    def get_feature_report(self, report_id: int, length: int) -> bytes:
        """Feature 0x10: the calibration blocks in turn (cycling); 0x04: the Bluetooth addresses."""
        self._check_open()
        self.feature_requests.append((report_id, length))
        if report_id == psmove.CALIBRATION_REPORT_ID:
            if self.bus == "bluetooth":
                # [unverified] what a real controller does over Bluetooth; hidapi reports a failed request.
                raise TransportError(
                    f"{self.description}: get feature report 0x10 failed (the calibration is read over USB)"
                )
            report = self._calibration_reports[self._next_block % len(self._calibration_reports)]
            self._next_block += 1
            return report[:length]
        if report_id == 0x04:
            controller = bytes(int(b, 16) for b in reversed(TWIN_BT_ADDRESS.split(":")))
            host = bytes(int(b, 16) for b in reversed(TWIN_HOST_ADDRESS.split(":")))
            report = bytes([0x04]) + controller + bytes(3) + host
            return report[:length]
        raise TransportError(f"{self.description}: the twin does not implement feature report 0x{report_id:02x}")

    def send_feature_report(self, data: bytes) -> None:
        """Keep a feature report sent to the controller in :attr:`written` (the twin does not act on it)."""
        self._check_open()
        self.written.append(bytes(data))

    def close(self) -> None:
        """Close the twin and leave its shared playback epoch."""
        self._closed = True
        self._release_epoch()


__all__ = ["PSMoveTwin", "calibration_for_recording", "TIMESTAMP_TICKS_PER_S", "TWIN_BT_ADDRESS", "BUSES"]
