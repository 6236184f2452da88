"""Quality flags of one recording for the session report: gaps, saturation, magnetic disturbance, calibration age.

Each check returns a :class:`Flag` (``ok``, ``warning`` or ``n/a``) with the numbers behind it, so a report says
what was measured and not only that something is wrong. The checks orchestrate nothing and change no data.

Thresholds (stated in every flag's text):

* gaps: a step between time stamps longer than :data:`GAP_PERIODS` nominal sample periods, any NaN sample, or a
  ``samples_missed`` / ``device_disconnected`` event (written by ``limbkit record``);
* saturation: raw counts at the limit of a signed or unsigned 10-16-bit converter (checked on the raw recording,
  before calibration), or calibrated values within 2 % of a sensor's full scale where the full scale is known
  (:data:`FULL_SCALE`, datasheets);
* magnetic disturbance: the field norm more than ``mag_norm_tol`` (the limbkit filter's tolerance, 5 %) from its
  median, or the dip angle (between field and gravity, on quasi-static samples: |acc| within 2 % of g, rate
  below 0.1 rad/s) more than ``mag_dip_tol_rad`` (3 deg) from its median, each in more than 1 % of the samples;
* calibration age: more than :data:`MAX_CALIBRATION_AGE_DAYS` days between the calibration and the acquisition,
  or a calibration dated after the acquisition.
"""

from __future__ import annotations

import datetime as _dt
from dataclasses import dataclass, field

import numpy as np

GAP_PERIODS = 1.5
"""A time step longer than this many nominal sample periods is a gap."""

MAX_CALIBRATION_AGE_DAYS = 30
"""A calibration older than this at acquisition is flagged (sensor offsets drift over weeks; a choice, not a norm)."""

FULL_SCALE = {
    # device kind -> (acc m/s^2, gyr rad/s). Xsens MTx-28A53G25 datasheet: +-5 g, +-1200 deg/s.
    "mtx": (5.0 * 9.80665, float(np.deg2rad(1200.0))),
}
"""Full scale of calibrated outputs by device kind, where limbkit knows it from a datasheet."""

_GAP_EVENTS = ("samples_missed", "device_disconnected")


@dataclass(frozen=True)
class Flag:
    """One quality check: ``status`` ``"ok"``, ``"warning"`` or ``"n/a"``; ``text`` says what was measured."""

    name: str
    status: str
    text: str
    values: dict = field(default_factory=dict)

    def as_dict(self) -> dict:
        """The flag as a JSON-ready mapping (``name``, ``status``, ``text``, ``values``)."""
        return {"name": self.name, "status": self.status, "text": self.text, "values": self.values}


def gaps(recording) -> Flag:
    """Time gaps, NaN samples and the recorder's gap events of one recording."""
    time_s = recording.time
    fs = recording.fs_hz
    steps = np.diff(time_s)
    long_steps = steps > GAP_PERIODS / fs
    longest = float(steps.max()) if len(steps) else 0.0
    data = recording.samples.select_dtypes(include="number").to_numpy(dtype=float)
    nan_rows = int(np.count_nonzero(~np.all(np.isfinite(data), axis=1))) if data.size else 0
    events = recording.events
    gap_events = int(np.count_nonzero(events["trial_type"].astype(str).isin(_GAP_EVENTS))) if len(events) else 0
    values = {
        "time_gaps": int(long_steps.sum()),
        "longest_step_s": round(longest, 6),
        "nan_samples": nan_rows,
        "gap_events": gap_events,
        "samples": int(recording.n_samples),
    }
    bad = values["time_gaps"] or nan_rows or gap_events
    text = (
        f"{values['time_gaps']} time gap(s) > {GAP_PERIODS} periods (longest step {longest:.3f} s), "
        f"{nan_rows} sample(s) with NaN, {gap_events} samples_missed/device_disconnected event(s)"
    )
    return Flag("gaps", "warning" if bad else "ok", text, values)


def _adc_limits() -> set[int]:
    limits = set()
    for bits in (10, 12, 14, 16):
        limits.update({-(2 ** (bits - 1)), 2 ** (bits - 1) - 1, 2**bits - 1})
    return limits


_ADC_LIMITS = _adc_limits()


def saturation(recording, raw_recording=None, device: str | None = None) -> Flag:
    """Samples at a converter limit (raw counts) or near the sensor's known full scale (SI)."""
    at_limit = {}
    source = raw_recording if raw_recording is not None else recording
    for name in source.samples.columns:
        column = source.samples[name]
        kind = name.split("_")[1] if name.count("_") >= 2 else ""
        if kind not in ("acc", "gyr", "mag"):
            continue
        if np.issubdtype(column.dtype, np.integer) and len(column):
            values = column.to_numpy()
            extremes = {int(values.min()), int(values.max())} & _ADC_LIMITS
            count = int(np.isin(values, list(extremes)).sum()) if extremes else 0
            if count:
                at_limit[name] = count
    scale = FULL_SCALE.get(device or "")
    if scale is not None:
        for name in recording.samples.columns:
            kind = name.split("_")[1] if name.count("_") >= 2 else ""
            limit = {"acc": scale[0], "gyr": scale[1]}.get(kind)
            if limit is None or recording.units_of(name) not in ("m/s^2", "rad/s"):
                continue
            values = recording.samples[name].to_numpy(dtype=float)
            count = int(np.count_nonzero(np.abs(values) >= 0.98 * limit))
            if count:
                at_limit[name] = at_limit.get(name, 0) + count
    checked = "raw counts at 10-16-bit converter limits" + (
        f", values within 2 % of the {device} full scale" if scale is not None else ""
    )
    if at_limit:
        listed = ", ".join(f"{k} {v}" for k, v in sorted(at_limit.items()))
        return Flag(
            "saturation",
            "warning",
            f"{sum(at_limit.values())} sample(s) saturated ({listed}); checked: {checked}",
            {"saturated_samples": at_limit},
        )
    if raw_recording is None and scale is None:
        return Flag(
            "saturation", "n/a", "no raw counts and no known full scale for this device", {"saturated_samples": {}}
        )
    return Flag("saturation", "ok", f"no saturated sample ({checked})", {"saturated_samples": {}})


STATIC_ACC_TOL = 0.02
"""Quasi-static samples for the dip angle: |acc| within this fraction of g ..."""
STATIC_GYR_RADPS = 0.1
"""... and the angular rate below this (rad/s), so that the accelerometer gives the vertical."""


def magnetic_disturbance(
    acc, mag, *, mag_norm_tol: float, mag_dip_tol_rad: float, gyr=None, g_mps2: float = 9.80665
) -> Flag:
    """Deviation of the field norm and of the dip angle (on quasi-static samples) from their medians."""
    if mag is None:
        return Flag("magnetic disturbance", "n/a", "no calibrated magnetometer", {})
    acc = np.asarray(acc, dtype=float)
    mag = np.asarray(mag, dtype=float)
    norm = np.linalg.norm(mag, axis=1)
    finite = np.isfinite(norm) & (norm > 0)
    if not finite.any():
        return Flag("magnetic disturbance", "n/a", "no finite magnetometer sample", {})
    relative = np.abs(norm[finite] / np.median(norm[finite]) - 1.0)
    norm_bad = float(np.mean(relative > mag_norm_tol))
    acc_norm = np.linalg.norm(acc, axis=1)
    static = finite & np.isfinite(acc_norm) & (np.abs(acc_norm - g_mps2) < STATIC_ACC_TOL * g_mps2)
    if gyr is not None:
        static &= np.linalg.norm(np.asarray(gyr, dtype=float), axis=1) < STATIC_GYR_RADPS
    dip_bad, dip_spread = float("nan"), float("nan")
    if static.sum() > 10:
        cosine = np.einsum("ij,ij->i", acc[static], mag[static]) / (acc_norm[static] * norm[static])
        dip = np.arcsin(np.clip(cosine, -1.0, 1.0))  # elevation of the field above the horizontal (minus the dip)
        deviation = np.abs(dip - np.median(dip))
        dip_bad = float(np.mean(deviation > mag_dip_tol_rad))
        dip_spread = float(np.degrees(np.percentile(deviation, 95)))
    values = {
        "norm_outside_fraction": round(norm_bad, 6),
        "norm_tolerance": mag_norm_tol,
        "dip_outside_fraction": None if np.isnan(dip_bad) else round(dip_bad, 6),
        "dip_deviation_p95_deg": None if np.isnan(dip_spread) else round(dip_spread, 3),
        "dip_tolerance_deg": round(float(np.degrees(mag_dip_tol_rad)), 3),
    }
    bad = norm_bad > 0.01 or (not np.isnan(dip_bad) and dip_bad > 0.01)
    text = (
        f"field norm off its median by > {100 * mag_norm_tol:.0f} % in {100 * norm_bad:.1f} % of samples; dip off "
        f"its median by > {np.degrees(mag_dip_tol_rad):.0f} deg in "
        + ("(too few quasi-static samples)" if np.isnan(dip_bad) else f"{100 * dip_bad:.1f} %")
        + " of quasi-static samples"
    )
    return Flag("magnetic disturbance", "warning" if bad else "ok", text, values)


def _date(text: str | None) -> _dt.date | None:
    if not text or text == "n/a":
        return None
    try:
        return _dt.date.fromisoformat(str(text)[:10])
    except ValueError:
        return None


def calibration_age(calibration_date: str | None, acquisition: str | None, *, source: str) -> Flag:
    """Days between the calibration and the acquisition (``source`` says where the calibration came from)."""
    calibrated, acquired = _date(calibration_date), _date(acquisition)
    values = {"calibration_date": calibration_date, "acquisition_date": acquisition, "source": source}
    if calibrated is None or acquired is None:
        missing = "calibration date" if calibrated is None else "acquisition date (scans.tsv acq_time)"
        return Flag("calibration age", "n/a", f"{source}; {missing} unknown", values)
    days = (acquired - calibrated).days
    values["age_days"] = days
    if days < 0:
        return Flag("calibration age", "warning", f"{source}, dated {-days} day(s) after the acquisition", values)
    status = "warning" if days > MAX_CALIBRATION_AGE_DAYS else "ok"
    return Flag(
        "calibration age",
        status,
        f"{source}, {days} day(s) before the acquisition (flagged beyond {MAX_CALIBRATION_AGE_DAYS})",
        values,
    )
