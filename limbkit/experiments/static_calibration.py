"""Calibrating the low-cost units of a dataset as the static-calibration and turntable notebooks do: the twin's units
from their known sessions, or every unit of a dataset of one's own found as ``limbkit calibrate`` finds it, and the
gyro scale measured on the turntable runs and 360 deg turns that are there.

Each function returns what it found with the lines a notebook prints about it, in the order they happened.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from limbkit import calibration as cal
from limbkit.calibration import CalibrationError
from limbkit.calibration import dataset as ds
from limbkit.experiments.recordings import has_motion, read_motion
from limbkit.pipeline import calibrate as driver
from limbkit.recording import read_recording

TURNTABLE_TASKS = ("turntable33", "turntable45")


def calibrate_twin_units(motion_dir: Path | str, subject: str, units, *, method: str, date: str = "2015-07-01"):
    """``(calibrations, sixpos, lines)``: each of the twin's ``units`` calibrated from its six-position recording,
    its turntable runs 1-5 at both speeds and its magnetometer session where they are in ``motion_dir``.
    """
    calibrations, sixpos, lines = {}, {}, []
    for unit in units:
        turntable = [
            (f"{task} run {run}", read_motion(motion_dir, subject, task, unit, run))
            for task in TURNTABLE_TASKS
            for run in range(1, 6)
            if has_motion(motion_dir, subject, task, unit, run)
        ]
        has_magcal = has_motion(motion_dir, subject, "magcal", unit)
        magcal = read_motion(motion_dir, subject, "magcal", unit) if has_magcal else None
        sixpos[unit] = read_motion(motion_dir, subject, "sixpos", unit)
        calibrations[unit] = ds.calibrate_unit(
            sixpos[unit], turntable=turntable, magcal=magcal, method=method, date=date
        )
        lines.append(f"{unit} {calibrations[unit].calibration_id} {sorted(calibrations[unit].sensors)}")
    return calibrations, sixpos, lines


def calibrate_dataset_units(raw: Path | str, *, method: str):
    """``(calibrations, sixpos, lines)``: every unit of the raw dataset that ``limbkit calibrate`` would calibrate,
    from the recordings it would use; a factory-calibrated unit is passed through, a unit without a six-position
    recording or whose calibration fails is left out, each saying so.
    """
    calibrations, sixpos, lines = {}, {}, []
    for unit in driver.scan_dataset(raw).values():
        if unit.action == "pass-through":
            lines.append(
                f"{unit.tracksys}: factory-calibrated ({unit.device}), passed through as `limbkit calibrate` does"
            )
            continue
        if unit.action != "calibrate":
            continue
        try:
            found = driver.find_six_position(unit)
            if found is None:
                lines.append(
                    f"{unit.tracksys}: no six-position recording (task sixpos, or events naming the six faces): "
                    "not calibrated here"
                )
                continue
            entry, recording = found
            calibration = ds.calibrate_unit(
                recording,
                method=method,
                date=driver.acquisition_date(Path(raw), entry),
                source_recording=entry.path.name,
                turntable=[(e.relative, read_recording(e.path)) for e in unit.turntable],
                turn360=[(e.relative, read_recording(e.path)) for e in unit.turn360],
                magcal=read_recording(unit.magcal.path) if unit.magcal else None,
            )
        except (CalibrationError, ValueError) as exc:
            lines.append(f"{unit.tracksys}: not calibrated: {exc}")
            continue
        calibrations[unit.tracksys], sixpos[unit.tracksys] = calibration, recording
        lines.append(f"{unit.tracksys} {entry.relative} {calibration.calibration_id} {sorted(calibration.sensors)}")
        lines.extend(f"   {warning}" for warning in calibration.warnings)
    return calibrations, sixpos, lines


def measure_gyro_scale_runs(raw: Path | str):
    """``(measured, lines)``: the gyro scale (paper eq. 25) of every turntable run and 360 deg turn of each unit of the
    raw dataset, as :func:`limbkit.calibration.dataset.measure_turntable_run` and ``measure_turn360`` find them.
    """
    measured, lines = [], []
    for unit in driver.scan_dataset(raw).values():
        for kind, entries in (("turntable", unit.turntable), ("turn360", unit.turn360)):
            for entry in entries:
                try:
                    recording = read_recording(entry.path)
                    found = (
                        [ds.measure_turntable_run(recording, label=entry.relative)]
                        if kind == "turntable"
                        else ds.measure_turn360(recording, label=entry.relative)
                    )
                except (CalibrationError, ValueError) as exc:
                    lines.append(f"{entry.relative}: not measured: {exc}")
                    continue
                for m in found:
                    measured.append(m)
                    lines.append(
                        f"{unit.tracksys} {m.label}: {m.kind}, axis {'xyz'[m.axis]}, {m.rate_radps:.3f} rad/s; "
                        f"sensitivity (eq. 25, own rests removed) {m.sensitivity:.4f} input units per rad/s"
                    )
    return measured, lines


def turntable_rate_check(recordings, tracksys: str, rpm: float) -> dict:
    """The reference's turntable rate over its runs at one speed (paper E1), as recorded and with each run's rest
    output removed: ``{"as recorded", "rest removed"}`` (:func:`limbkit.calibration.check_turntable_rate`),
    ``"rpm"`` and ``"values"`` (the two arrays of per-run mean rates, rad/s).
    """
    as_recorded, rest_removed = [], []
    for recording in recordings:
        label, _ = ds.turntable_speed_of(recording)
        gyr = recording.vectors(tracksys, "gyr")
        spin = ds.event_mask(recording, lambda t, label=label: t == label)
        rest = ds.event_mask(recording, lambda t: t == "rest")
        as_recorded.append(cal.mean_rate_radps(gyr[spin]))
        rest_removed.append(cal.mean_rate_radps(gyr[spin] - gyr[rest].mean(axis=0)))
    return {
        "as recorded": cal.check_turntable_rate(as_recorded, rpm),
        "rest removed": cal.check_turntable_rate(rest_removed, rpm),
        "rpm": rpm,
        "values": (np.array(as_recorded), np.array(rest_removed)),
    }
