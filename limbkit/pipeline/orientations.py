"""Each sensor of a recording to its orientation ``R_GS``: the first step of processing a session.

The sample times (host receive times regularised to the device's clock), the gyro offset of this power-up from
the rest at the start (:func:`limbkit.sync.motion_bounds`), the magnetometer when it is calibrated (else the 6D
form), then an estimator of :data:`limbkit.orientation.ESTIMATORS` or the device's own orientation channels
(:data:`ONBOARD`).
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from limbkit import frames, sync
from limbkit.calibration import unit_factor
from limbkit.orientation import ESTIMATORS
from limbkit.pipeline.errors import SessionError
from limbkit.placement import Placement

ONBOARD = "onboard"
"""Estimator name for a device's own orientation channels (``<point>_ori_w..z``, e.g. the MTx's on-board filter)."""

REST_S = 1.0
"""The still period that must open a recording for the gyro offset and the reference pose."""


@dataclass
class Sensor:
    """One sensor of a session after orientation."""

    tracksys: str
    point: str
    device: str
    fs_hz: float
    time_s: np.ndarray
    q_gs: np.ndarray
    gyr: np.ndarray
    acc: np.ndarray
    mag: np.ndarray | None
    magnetometer: str
    placement: Placement | None = None
    placement_source: str | None = None
    onset_s: float | None = None
    rest_note: str = ""
    time_note: str = "as recorded"
    gyro_offset_radps: list | None = None
    calibration: dict = field(default_factory=dict)
    flags: list = field(default_factory=list)


def device_kind(recording) -> str:
    """The device kind: ``meta["limbkit"]["device"]``, else the tracksys label without its trailing digits."""
    kind = str(recording.info.get("device") or re.sub(r"\d+$", "", recording.tracksys) or recording.tracksys)
    return re.sub(r"[^0-9A-Za-z]", "", kind) or "sensor"


def _imu_points(recording) -> list[str]:
    kinds = {}
    for name in recording.samples.columns:
        parts = name.split("_")
        if len(parts) == 3:
            kinds.setdefault(parts[0], set()).add(parts[1])
    return [p for p in recording.tracked_points() if {"acc", "gyr"} <= kinds.get(p, set())]


def _vectors_si(recording, point: str, kind: str, path: str) -> np.ndarray:
    name = f"{point}_{kind}_x"
    units = recording.units_of(name)
    factor = unit_factor(kind, units)
    if factor is not None:
        return recording.vectors(point, kind).astype(np.float64) * factor
    raise SessionError(
        f"{path}: channel {name} has units {units!r}, not SI ({'m/s^2' if kind == 'acc' else 'rad/s'}):"
        f" the recording needs calibration (limbkit calibrate)"
    )


def _magnetometer(recording, point: str) -> tuple[np.ndarray | None, str]:
    name = f"{point}_mag_x"
    if name not in recording.samples.columns:
        return None, "absent: 6D (heading integrated from the gyro)"
    row = recording.channel(name)
    units = str(row["units"])
    raw = str(row.get("raw_units", "n/a")) if "raw_units" in recording.channels.columns else "n/a"
    if units in ("uT", "nT", "mT", "T", "a.u.") or (units == "n/a" and raw == "a.u."):
        return recording.vectors(point, "mag").astype(np.float64), f"calibrated ({units if units != 'n/a' else raw})"
    return None, f"not calibrated (units {units}, raw units {raw}): 6D (heading integrated from the gyro)"


def _rest(gyr, fs_hz, time_s):
    try:
        bounds = sync.motion_bounds(gyr, fs_hz, time_s=time_s, rest_s=REST_S)
    except sync.NoMotionError:
        # Still throughout (the upper arm while only the elbow works): all of it is the reference pose.
        still = SimpleNamespace(onset_s=float(time_s[-1]), bias=np.mean(np.asarray(gyr, dtype=float), axis=0))
        return still, "still throughout the recording (no motion onset): every sample is rest"
    except ValueError as error:
        return None, f"no rest of {REST_S} s at the start ({error})"
    return bounds, f"rest from the start to the motion onset at {bounds.onset_s:.2f} s"


GAP_EVENTS = ("samples_missed", "device_disconnected", "recording_interrupted")
"""Event types after which a recording's sample index restarts (:func:`limbkit.sync.regular_time_base`)."""


def sample_times(recording) -> tuple[np.ndarray, str]:
    """The times to analyse a recording on, and how they were made.

    Host receive times (``limbkit record``: ``limbkit.acquisition`` in the sidecar), or any time column that is
    not strictly increasing, become the device's steady clock (:func:`limbkit.sync.regular_time_base`, restarting
    after each gap event); other times are used as they are.
    """
    time_s = recording.time
    received = "acquisition" in recording.info
    if not received and (len(time_s) < 2 or np.all(np.diff(time_s) > 0)):
        return time_s, "as recorded"
    events = recording.events
    breaks = []
    if events is not None and len(events) and "trial_type" in events.columns:
        breaks = [float(v) for v in events.loc[events["trial_type"].isin(GAP_EVENTS), "onset"]]
    # limbkit record counts the device's sequence numbers: every lost sample is an event, so a long step in the
    # receive times is a latency spike, not a gap. Times from elsewhere: a step of 10 periods is taken as a gap.
    fitted = sync.regular_time_base(time_s, breaks_s=breaks, max_step_periods=None if received else 10.0)
    jitter_ms = 1e3 * float(np.max(np.abs(fitted - time_s)))
    return fitted, (
        f"host receive times regularised to the device's steady clock (least-squares line over the "
        f"sample index, {len(breaks)} gap event(s); largest correction {jitter_ms:.1f} ms)"
    )


def orient_sensor(recording, path: str, estimator: str) -> list[Sensor]:
    """Every IMU of one recording, with its orientation ``R_GS`` by ``estimator``."""
    points = _imu_points(recording)
    if not points:
        raise SessionError(
            f"{path}: no tracked point with accelerometer and gyroscope channels (<point>_acc_x.. and <point>_gyr_x..)"
        )
    out = []
    time_s, time_note = sample_times(recording)
    fs = recording.fs_hz
    for point in points:
        gyr = _vectors_si(recording, point, "gyr", path)
        acc = _vectors_si(recording, point, "acc", path)
        mag, mag_note = _magnetometer(recording, point)
        bounds, rest_note = _rest(gyr, fs, time_s)
        offset = None
        rates = gyr
        if bounds is not None:
            offset = bounds.bias
            rates = gyr - offset
        if estimator == ONBOARD:
            if f"{point}_ori_w" not in recording.samples.columns:
                raise SessionError(
                    f"{path}: estimator 'onboard' needs the device's orientation channels "
                    f"{point}_ori_w..z, which this recording does not have"
                )
            q = frames.quat_normalize(recording.vectors(point, "ori").astype(np.float64))
            mag_note = "not used (the device's own orientation)"
        else:
            function = ESTIMATORS[estimator]
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # bridged samples are reported by the gap flag instead
                q = np.asarray(function(rates, acc, mag, fs_hz=fs), dtype=np.float64)
        out.append(
            Sensor(
                recording.tracksys,
                point,
                device_kind(recording),
                fs,
                time_s,
                q,
                gyr,
                acc,
                mag,
                mag_note,
                onset_s=None if bounds is None else float(bounds.onset_s),
                rest_note=rest_note,
                time_note=time_note,
                gyro_offset_radps=None if offset is None else [float(v) for v in offset],
            )
        )
    return out


def estimate_orientation(recording, estimator: str = "limbkit", *, tracked_point: str | None = None) -> np.ndarray:
    """The orientation ``R_GS`` (N, 4) of a calibrated recording's sensor, as ``limbkit process`` estimates it.

    The gyro offset of this power-up is taken from the rest before the first movement (at least 1 s, when there
    is one) and removed; the magnetometer is used only when it is calibrated (otherwise the 6D form: heading
    integrated from the gyro). ``estimator`` is a key of :data:`limbkit.orientation.ESTIMATORS` or ``"onboard"``
    (the device's own orientation channels, e.g. the MTx's). ``tracked_point`` picks one sensor of a recording
    that holds several.
    """
    name = recording.tracksys or "recording"
    if estimator != ONBOARD and estimator not in ESTIMATORS:
        raise SessionError(f"unknown estimator {estimator!r}; known: {', '.join(sorted(ESTIMATORS))}, {ONBOARD}")
    sensors = orient_sensor(recording, name, estimator)
    if tracked_point is None:
        if len(sensors) > 1:
            raise SessionError(
                f"{name}: {len(sensors)} tracked points ({', '.join(s.point for s in sensors)}); "
                f"name one with tracked_point="
            )
        return sensors[0].q_gs
    for sensor in sensors:
        if sensor.point == tracked_point:
            return sensor.q_gs
    raise SessionError(
        f"{name}: no tracked point {tracked_point!r} with accelerometer and gyroscope channels; it has "
        f"{', '.join(s.point for s in sensors)}"
    )
