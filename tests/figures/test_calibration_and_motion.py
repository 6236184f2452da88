"""The figures and tables of the dataset tour, static-calibration and range-of-motion notebooks, on small
synthetic data.
"""

from __future__ import annotations

import json
from types import SimpleNamespace

import matplotlib
import numpy as np
import pandas as pd
import pytest

from limbkit import datasets
from limbkit.experiments import calibration_and_motion_tables as tables
from limbkit.recording import Recording

matplotlib.use("Agg")

from limbkit.figures import calibration_and_motion as figures  # noqa: E402  (after choosing Agg)

POSES = [f"pose_{axis}_{sign}" for axis in "xyz" for sign in ("up", "down")]


def _recording(name: str, *, counts: bool = False, with_mag: bool = True, synthetic: bool = True) -> Recording:
    """Six one-second poses at 10 Hz; the accelerometer reads +-100 (counts) or +-9.8 (m/s^2) along the pose axis."""
    fs = 10.0
    time = np.arange(60) / fs
    gravity = 100.0 if counts else 9.8
    columns, rows = {}, []
    kinds = [("acc", "counts" if counts else "m/s^2"), ("gyr", "rad/s")] + ([("mag", "uT")] if with_mag else [])
    for kind, unit in kinds:
        for i, axis in enumerate("xyz"):
            values = np.zeros(len(time))
            if kind == "acc":
                for k, pose in enumerate(POSES):
                    if pose[5] == axis:
                        values[k * 10 : (k + 1) * 10] = gravity if pose.endswith("up") else -gravity
            elif kind == "gyr":
                values = 0.01 * (i + 1) * np.sin(time)
            columns[f"{name}_{kind}_{axis}"] = values
            rows.append(
                {
                    "name": f"{name}_{kind}_{axis}",
                    "component": axis,
                    "type": kind.upper(),
                    "tracked_point": name,
                    "units": "n/a" if (counts and kind == "acc") else unit,
                    "reference_frame": "local",
                    "raw_units": unit,
                }
            )
    samples = pd.DataFrame(columns, index=pd.Index(time, name="time"))
    events = pd.DataFrame({"onset": np.arange(6) * 1.0, "duration": 1.0, "trial_type": POSES})
    meta = {"SamplingFrequency": fs, "limbkit": {"synthetic": synthetic}}
    return Recording(samples=samples, channels=pd.DataFrame(rows), meta=meta, events=events, tracksys=name)


# ---------------------------------------------------------------------------------------------------------------
# Figures.
# ---------------------------------------------------------------------------------------------------------------


def test_raw_sensor_figure_has_a_panel_per_kind_and_device_with_units():
    fig = figures.raw_sensor_figure(
        [("mtx1", _recording("mtx1")), ("wii", _recording("wii", counts=True, with_mag=False))]
    )
    axes = np.array(fig.axes).reshape(3, 2)
    assert axes[0, 0].get_ylabel() == "accelerometer (m/s^2)"
    assert axes[0, 1].get_ylabel() == "accelerometer (counts)"
    assert axes[1, 0].get_ylabel() == "gyroscope (rad/s)"
    assert axes[2, 0].get_ylabel() == "magnetometer (uT)"
    assert axes[2, 1].texts[0].get_text() == "no magnetometer"
    assert all(ax.get_xlabel() == "time (s)" for ax in axes[2])
    assert axes[0, 0].get_title() == "mtx1 (10 Hz) — simulated"


def test_raw_sensor_figure_titles_say_simulated_only_for_synthetic_data():
    fig = figures.raw_sensor_figure([("unit", _recording("unit", synthetic=False))])
    assert fig.axes[0].get_title() == "unit (10 Hz)"


def test_turntable_and_goniometer_figure():
    turntable = {"mtx1": _recording("mtx1"), "wii": _recording("wii", counts=True)}
    time = np.arange(20) / 10.0
    roll = np.radians(np.linspace(0.0, 80.0, 20))
    quaternions = np.column_stack([np.cos(roll / 2), np.sin(roll / 2), np.zeros(20), np.zeros(20)])

    def orientation(point):
        names = [f"{point}_ori_{c}" for c in "wxyz"]
        channels = pd.DataFrame(
            {"name": names, "component": list("wxyz"), "type": "ORNT", "tracked_point": point, "units": "n/a"}
        )
        samples = pd.DataFrame(dict(zip(names, quaternions.T, strict=True)), index=pd.Index(time, name="time"))
        return Recording(samples=samples, channels=channels, meta={}, events=pd.DataFrame(), tracksys=point)

    fig = figures.turntable_and_goniometer_figure(turntable, orientation("mtx1"), orientation("rig"))
    left, right = fig.axes
    assert left.get_xlabel() == right.get_xlabel() == "time (s)"
    assert right.get_ylabel() == "roll (deg)"
    assert [t.get_text() for t in left.get_legend().get_texts()] == ["mtx1 (rad/s, scaled)", "wii (rad/s, scaled)"]
    np.testing.assert_allclose(right.lines[0].get_ydata()[[0, -1]], [0.0, 80.0], atol=1e-9)


# ---------------------------------------------------------------------------------------------------------------
# Tables.
# ---------------------------------------------------------------------------------------------------------------


def test_counts_per_g_and_static_poses():
    recording = _recording("unit", counts=True)
    np.testing.assert_allclose(tables.counts_per_g(recording, "unit"), [100.0, 100.0, 100.0])
    poses = tables.static_pose_table(_recording("mtx1"), "mtx1", ["pose_z_up", "pose_x_down"])
    assert poses["pose"].tolist() == ["pose_z_up", "pose_x_down"]
    np.testing.assert_allclose(poses["mean_acc_norm_mps2"], [9.8, 9.8])
    assert poses["dominant_axis"].tolist() == ["z", "x"]
    assert tables.phase_mask(recording, "pose_y_up").sum() == 10


def test_source_tag_counts():
    table = pd.DataFrame({"device": ["a", "a", "b"], "source": ["datasheet [assumed]", "datasheet", "fit [stand-in]"]})
    counts = tables.source_tag_counts(table)
    assert counts.loc["a", "assumed"] == 1 and counts.loc["a", "sourced"] == 1 and counts.loc["b", "stand-in"] == 1


def test_dataset_recordings_and_tables(tmp_path):
    motion = tmp_path / "sub-x" / "motion"
    motion.mkdir(parents=True)
    for task, synthetic in (("sixpos", True), ("walk", None)):
        stem = f"sub-x_task-{task}_tracksys-imu1_motion"
        (motion / f"{stem}.tsv").write_text("")
        meta = {"SamplingFrequency": 100, "RecordingDuration": 12.5}
        if synthetic is not None:
            meta["limbkit"] = {"synthetic": synthetic}
        (motion / f"{stem}.json").write_text(json.dumps(meta))
    found = tables.dataset_recordings(tmp_path)
    assert [e["task"] for _, e, _ in found] == ["sixpos", "walk"]
    table = tables.recordings_table(found)
    assert table["synthetic"].tolist() == [True, False]
    assert table["duration (s)"].tolist() == [12.5, 12.5]
    sidecars = tables.sidecar_table(motion)
    assert sidecars["task"].tolist() == ["sixpos", "walk"]
    assert sidecars["synthetic"].tolist()[0] is True and sidecars["synthetic"].tolist()[1] is None


def test_twin_tables_have_their_columns():
    assert {"task", "devices (rate, Hz)", "truth rate (Hz)"} <= set(tables.protocol_table().columns)
    assert tables.error_model_table().columns.tolist() == ["device", "sensor", "parameter", "value", "unit", "source"]


# ---------------------------------------------------------------------------------------------------------------
# Static calibration and range of motion.
# ---------------------------------------------------------------------------------------------------------------


class _Scale:
    """An accelerometer calibration that divides by a gain."""

    def __init__(self, gain: float) -> None:
        self.gain = gain

    def apply(self, values):
        return np.asarray(values) / self.gain


def _six_faces(gravity: float = 9.8) -> tuple[np.ndarray, dict]:
    """Six faces of 10 samples, the specific force of norm ``gravity`` along +-x, +-y, +-z."""
    acc, ranges = [], {}
    for k, face in enumerate(("x_up", "x_down", "y_up", "y_down", "z_up", "z_down")):
        vector = np.zeros(3)
        vector["xyz".index(face[0])] = gravity if face.endswith("up") else -gravity
        acc.append(np.tile(vector, (10, 1)))
        ranges[face] = (10 * k, 10 * (k + 1))
    return np.vstack(acc), ranges


def test_face_norm_figure_and_table():
    raw, ranges = _six_faces(9.80665 * 2)
    names = [f"unit_acc_{a}" for a in "xyz"]
    channels = pd.DataFrame({"name": names, "component": list("xyz"), "type": "ACCEL", "tracked_point": "unit"})
    recording = Recording(
        samples=pd.DataFrame(dict(zip(names, raw.T, strict=True)), index=pd.Index(np.arange(60) / 10, name="time")),
        channels=channels.assign(units="m/s^2"),
        meta={"limbkit": {"true_parameters": {"acc": {"counts_per_mps2": 2.0}}}},
        events=pd.DataFrame(),
        tracksys="unit",
    )
    calibration = type("Calibration", (), {"segments": ranges, "sensors": {"acc": _Scale(2.0)}})()
    fig = figures.face_norm_figure({"unit": calibration}, {"unit": recording}, ["unit"], "paper")
    top, bottom = fig.axes
    assert top.get_ylabel() == "nominal scale:\n|acc| - g (m/s²)"
    assert bottom.get_ylabel() == "calibrated (paper):\n|acc| - g (mm/s²)"
    np.testing.assert_allclose([bar.get_height() for bar in top.patches], 0.0, atol=1e-12)

    norms = tables.face_norm_table(raw, ranges, {"halved": type("C", (), {"sensors": {"acc": _Scale(2.0)}})()})
    assert norms.columns.tolist() == ["raw", "halved"]
    np.testing.assert_allclose(norms["raw"], 2 * 9.80665)
    np.testing.assert_allclose(norms["halved"], 9.80665)


def test_field_norm_figure():
    fig = figures.field_norm_figure({("u", "ellipsoid"): np.array([0.0, 0.01])}, {"u": np.array([0.0, 1.0])})
    (ax,) = fig.axes
    assert ax.get_xlabel() == "time in the tumble (s)" and ax.get_ylabel() == "|m| - 1 (%)"
    np.testing.assert_allclose(ax.lines[0].get_ydata(), [0.0, 1.0])


def test_abduction_and_elbow_figures():
    t = np.linspace(0, 1, 5)
    curves = {kind: {"truth": (t, t, None), "mtx": (t, 2 * t, None)} for kind in ("healthy", "patient")}
    fig = figures.abduction_figure(curves, {"mtx": "C0"})
    assert len(fig.axes) == 2 and fig.axes[0].get_ylabel() == "shoulder elevation (deg)"
    assert fig.axes[1].get_xlabel() == "time on each device's clock (s)"

    phone = np.array([np.nan, 1.0, 2.0, 3.5, np.nan])
    fig = figures.elbow_phone_figure(t, np.arange(5.0), phone, 5.0, {"mtx": "C0", "phone": "C1"})
    top, bottom = fig.axes
    assert top.get_ylabel() == "elbow flexion (deg)" and bottom.get_ylabel() == "phone - MTx (deg)"
    assert bottom.get_xlabel() == "time on the MTx's clock (s)"
    np.testing.assert_allclose(bottom.lines[0].get_ydata(), [0.0, 0.0, 0.5])


def test_joint_angle_figure_and_repetition_rows():
    time = np.arange(10) / 10
    recording = Recording(
        samples=pd.DataFrame(
            {"arm_jntang_elevation": time * 10, "arm_jntang_plane": time}, index=pd.Index(time, name="time")
        ),
        channels=pd.DataFrame(),
        meta={},
        events=pd.DataFrame(
            {
                "onset": [0.1],
                "duration": [0.5],
                "trial_type": ["repetition"],
                "repetition": [1.0],
                "angle": ["elevation"],
                "peak_deg": [6.0],
                "arc_deg": [5.0],
                "sparc": [-1.5],
            }
        ),
        tracksys="joints",
    )
    fig = figures.joint_angle_figure(recording, "title")
    (ax,) = fig.axes
    assert ax.get_xlabel() == "time (s)" and ax.get_ylabel() == "angle (deg)" and len(ax.lines) == 1
    assert tables.repetition_rows(recording, "rec") == [
        {
            "recording": "rec",
            "repetition": 1,
            "angle": "elevation",
            "peak (deg)": 6.0,
            "range (deg)": 5.0,
            "SPARC": -1.5,
        }
    ]


def _wise_result(peaks_kinect, peaks_imu):
    """A WISE segmentation: one triangle per repetition peaking at ``peaks_kinect`` (and ``peaks_imu``), troughs 1."""
    n = len(peaks_kinect)
    kinect, imu = np.ones(2 * n + 1), np.ones(2 * n + 1)
    kinect[1::2], imu[1::2] = peaks_kinect, peaks_imu
    kinect[[0, -1]] = imu[[0, -1]] = 0.0
    reps = SimpleNamespace(
        start_index=np.arange(n) * 2, end_index=np.arange(n) * 2 + 2, peak_index=np.arange(n) * 2 + 1
    )
    return SimpleNamespace(
        time_s=np.arange(2.0 * n + 1),
        kinect_deg=kinect,
        imu_deg=imu,
        repetitions=_Repetitions(reps),
        kinect_peak_deg=np.array(peaks_kinect, float),
        imu_peak_deg=np.array(peaks_imu, float),
    )


class _Repetitions:
    """Two repetitions with their sample indices."""

    def __init__(self, indices) -> None:
        self.start_index, self.end_index, self.peak_index = indices.start_index, indices.end_index, indices.peak_index

    def __len__(self) -> int:
        return len(self.peak_index)


def test_wise_figures_and_tables():
    results = {
        ("s1", "lbd"): _wise_result([50.0, 60.0, 55.0], [52.0, 57.0, 54.5]),
        ("s1", "lelb"): _wise_result([90.0, 80.0, 85.0], [88.0, 84.0, 85.0]),
    }
    peak_tables = {
        "s1": pd.DataFrame(
            {
                "exercise": ["lbd", "lbd", "lelb"],
                "repetition": [1, 2, 1],
                "kinect_peak_deg": [50.0, 60.0, 90.0],
                "imu_peak_deg": [52.0, 57.0, 88.0],
                "kinect_trough_deg": [1.0, 0.5, 1.0],  # 0.5 is no local minimum
            }
        )
    }
    fig = figures.wise_trials_figure(results, peak_tables, [("s1", "lbd")])
    assert fig.axes[0].get_ylabel() == "angle (deg)" and fig.axes[0].get_xlabel() == "time (s)"
    assert tables.trough_matches(results, peak_tables) == (2, 3)

    peaks, agreement = tables.wise_peak_agreement(results)
    assert list(agreement) == ["all", "shoulder_abduction", "elbow_flexion"]
    assert peaks["joint"].tolist() == ["shoulder_abduction"] * 3 + ["elbow_flexion"] * 3
    assert agreement["shoulder_abduction"][0].bias == pytest.approx(-0.5)
    assert agreement["all"][0].n == 6
    fig = figures.bland_altman_figure(peaks, agreement)
    assert fig.axes[0].get_ylabel() == "IMU - Kinect peak (deg)"
    assert all(ax.get_xlabel() == "mean of the two (deg)" for ax in fig.axes)


def test_wise_missing_values():
    reports = [SimpleNamespace(missing_values=dict.fromkeys(datasets.WISE_COLUMNS[1:], 1)) for _ in range(2)]
    missing = tables.wise_missing_values(reports)
    assert missing.index.tolist() == list(datasets.WISE_COLUMNS[1:]) and (missing == 2).all()


def test_elbow_comparison_difference():
    comparison = tables.ElbowComparison(
        curves={},
        repetitions={},
        clock=None,
        time_s=np.arange(3.0),
        flexion_mtx=np.array([1.0, 2.0, 3.0]),
        flexion_phone=np.array([np.nan, 2.5, 2.0]),
    )
    np.testing.assert_allclose(comparison.difference_deg, [0.5, -1.0])
    assert comparison.both.tolist() == [False, True, True]
