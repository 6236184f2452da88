"""limbkit.estimate_orientation: one calibrated recording to R_GS, as limbkit process estimates it."""

import numpy as np
import pandas as pd
import pytest

import limbkit
from limbkit import frames
from limbkit.pipeline import SessionError
from limbkit.recording import Recording


def _static_recording(q_gs, seconds=3.0, fs=100.0):
    n = int(seconds * fs)
    r_gs = frames.quat_to_matrix(np.asarray(q_gs, dtype=float))
    acc = r_gs.T @ np.array([0.0, 0.0, frames.GRAVITY_MPS2])  # specific force of a device at rest, sensor axes
    mag = r_gs.T @ np.array([0.5, 0.0, -0.85])  # the field in NWU (north, dipping down)
    data = {}
    for kind, vector in (("acc", acc), ("gyr", np.zeros(3)), ("mag", mag)):
        for j, axis in enumerate("xyz"):
            data[f"s_{kind}_{axis}"] = np.full(n, vector[j])
    samples = pd.DataFrame(data, index=pd.Index(np.arange(n) / fs, name="time"))
    units = {"acc": "m/s^2", "gyr": "rad/s", "mag": "a.u."}
    types = {"acc": "ACCEL", "gyr": "GYRO", "mag": "MAGN"}
    channels = pd.DataFrame(
        [
            {
                "name": name,
                "component": name[-1],
                "type": types[name.split("_")[1]],
                "tracked_point": "s",
                "units": units[name.split("_")[1]],
                "reference_frame": "local",
            }
            for name in data
        ]
    )
    return Recording(samples, channels, {"SamplingFrequency": fs, "limbkit": {}}, None, "imu1")


def test_estimate_orientation_recovers_a_known_static_orientation():
    q_true = frames.quat_from_axis_angle([1.0, 0.5, 0.2], 0.7)
    q = limbkit.estimate_orientation(_static_recording(q_true))
    assert q.shape == (300, 4)
    assert np.degrees(frames.angle_between_quats(q[-1], q_true)) < 0.5


def test_estimate_orientation_names_what_is_wrong():
    recording = _static_recording([1.0, 0.0, 0.0, 0.0])
    with pytest.raises(SessionError, match="unknown estimator 'kalmann'"):
        limbkit.estimate_orientation(recording, "kalmann")
    with pytest.raises(SessionError, match="no tracked point 'wrist'"):
        limbkit.estimate_orientation(recording, tracked_point="wrist")
    raw = _static_recording([1.0, 0.0, 0.0, 0.0])
    raw.channels.loc[raw.channels["name"] == "s_gyr_x", "units"] = "n/a"
    with pytest.raises(SessionError, match="needs calibration"):
        limbkit.estimate_orientation(raw)
