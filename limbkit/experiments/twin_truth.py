"""What the twin's sidecars and truth recordings say about a low-cost unit: its true sensor parameters in raw units,
and how far a calibration's specific force is from the true one at the goniometer's static poses.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from limbkit import frames
from limbkit.calibration.dataset import prepare_recording
from limbkit.experiments.recordings import has_motion, read_motion
from limbkit.sim.truth import device_truth


def true_sensor(recording, kind: str):
    """``(sensitivity per axis, raw bias, raw units per SI unit, parameters)`` of one sensor (``"acc"``, ``"gyr"``)
    from the recording's sidecar (``limbkit.true_parameters``); the MotionPlus gyro is decoded to deg/s first.
    """
    p = recording.meta["limbkit"]["true_parameters"][kind]
    if kind == "gyr" and "counts_per_rad_s_slow" in p:
        per_si, zero = 180.0 / math.pi, 0.0
    else:
        per_si = p.get("counts_per_mps2" if kind == "acc" else "counts_per_rad_s", 1.0)
        zero = p.get("zero_counts", 0.0)
    sensitivity = np.linalg.norm(per_si * np.array(p["gain_matrix"]), axis=1)
    return sensitivity, zero + per_si * np.array(p["offset_total"]), per_si, p


def true_z_gyro_sensitivity(recording) -> float:
    """The true sensitivity (raw units per rad/s) of the gyro's z axis, the turntable's axis, from the sidecar."""
    p = recording.meta["limbkit"]["true_parameters"]["gyr"]
    per_si = 180.0 / math.pi if "counts_per_rad_s_slow" in p else p.get("counts_per_rad_s", 1.0)
    return float(np.linalg.norm(per_si * np.array(p["gain_matrix"])[2]))


GONIOMETER_TASKS = ("goniometerRoll", "goniometerPitch", "goniometerYaw")


def goniometer_tilt_errors(motion_dir: Path | str, subject: str, unit: str, sensor) -> np.ndarray:
    """Angle (deg) between the specific force calibrated by ``sensor`` and the true one in the housing frame, per
    static pose of the goniometer sessions of ``unit`` that are in ``motion_dir`` (1 s cut from each end of a pose).
    """
    errors = []
    for task in GONIOMETER_TASKS:
        if not has_motion(motion_dir, subject, task, unit):
            continue
        recording, truth = read_motion(motion_dir, subject, task, unit), read_motion(motion_dir, subject, task, "truth")
        mount = truth.meta["limbkit"]["mounts"][unit]
        # The housing frame is the nominal mounting; the sensor frame is turned from it by the unit's misalignment.
        q_housing_sensor = frames.quat_multiply(
            frames.quat_conjugate(np.array(mount["q_rig_sensor_nominal_wxyz"])), np.array(mount["q_rig_sensor_wxyz"])
        )
        true_acc = frames.rotate_to_global(q_housing_sensor, device_truth(truth, unit)["acc_mps2"])
        raw = prepare_recording(recording).vectors(unit, "acc").astype(float)
        for onset, duration, kind in recording.events[["onset", "duration", "trial_type"]].itertuples(index=False):
            if not kind.startswith("goniometer_"):
                continue
            keep = (recording.time >= onset + 1.0) & (recording.time < onset + duration - 1.0)
            measured = sensor.apply(raw[keep].mean(axis=0))
            true = true_acc[keep].mean(axis=0)
            cosine = measured @ true / np.linalg.norm(measured) / np.linalg.norm(true)
            errors.append(math.degrees(math.acos(min(1.0, cosine))))
    return np.array(errors)
