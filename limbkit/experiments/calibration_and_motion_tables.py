"""The tables and checks of the dataset tour (00), the static-calibration (01) and the range-of-motion (05)
notebooks: the twin's protocols, error model and recordings and the physical checks on its files; each unit's
calibration scored against the parameters the twin drew, and the real imucal session; range of motion in the
twin's arm sessions, and the WISE recordings against their authors' peak tables.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from limbkit import calibration as cal
from limbkit import datasets, frames, kinematics, reliability, sync, tasks
from limbkit.calibration import dataset as ds
from limbkit.calibration.dataset import SIXPOS_TASKS
from limbkit.experiments.arm_sessions import (
    devices_on,
    segment_orientation,
    shoulder_elevation_deg,
    true_segment_orientations,
)
from limbkit.experiments.display import readable_value
from limbkit.experiments.recordings import read_motion
from limbkit.experiments.twin_truth import goniometer_tilt_errors, true_sensor
from limbkit.recording import Recording, RecordingInfo, Session, parse_bids_filename, read_recording
from limbkit.sim import arm, experiments, sensors
from limbkit.sim.site import DEFAULT_SITE, site_field
from limbkit.sim.truth import device_truth

# ---------------------------------------------------------------------------------------------------------------
# The dataset: protocols, recordings, error model.
# ---------------------------------------------------------------------------------------------------------------


def protocol_table() -> pd.DataFrame:
    """One row per protocol of the twin: task, run, experiment, devices with their rates, truth rate, description."""
    rows = []
    for protocol in experiments.protocols():
        rates = protocol.device_rates_hz()
        rows.append(
            {
                "task": protocol.task,
                "run": protocol.run or "",
                "experiment": protocol.experiment,
                "devices (rate, Hz)": ", ".join(f"{k} ({v:g})" for k, v in rates.items()),
                "truth rate (Hz)": protocol.truth_rate_hz(),
                "what": protocol.description.removeprefix("simulated "),
            }
        )
    return pd.DataFrame(rows)


def dataset_recordings(root: Path | str) -> list[tuple[Path, dict, dict]]:
    """``(path, entities, sidecar)`` of every ``*_motion.tsv`` of a BIDS-motion dataset, with or without sessions."""
    root = Path(root)
    paths = sorted(list(root.glob("sub-*/motion/*_motion.tsv")) + list(root.glob("sub-*/ses-*/motion/*_motion.tsv")))
    return [
        (path, parse_bids_filename(path.name), json.loads(path.with_name(path.name[:-4] + ".json").read_text()))
        for path in paths
    ]


def recordings_table(recordings: list[tuple[Path, dict, dict]]) -> pd.DataFrame:
    """One row per recording of :func:`dataset_recordings`: entities, rate, duration, whether simulated, file."""
    rows = [
        {
            "subject": e.get("sub", ""),
            "task": e.get("task", ""),
            "run": e.get("run", ""),
            "tracksys": e.get("tracksys", ""),
            "rate (Hz)": meta.get("SamplingFrequency"),
            "duration (s)": meta.get("RecordingDuration"),
            "synthetic": RecordingInfo(meta).synthetic or False,
            "file": path.name,
        }
        for path, e, meta in recordings
    ]
    return pd.DataFrame(rows)


def sidecar_table(motion_dir: Path | str) -> pd.DataFrame:
    """One row per ``*_motion.json`` of a motion folder (sorted): file, task, duration (s), ``synthetic`` label."""
    rows = []
    for path in sorted(Path(motion_dir).glob("*_motion.json")):
        meta = json.loads(path.read_text())
        rows.append(
            {
                "file": path.name,
                "task": path.name.split("_task-")[1].split("_")[0],
                "duration_s": meta["RecordingDuration"],
                "synthetic": RecordingInfo(meta).synthetic,
            }
        )
    return pd.DataFrame(rows, columns=["file", "task", "duration_s", "synthetic"])


def sixpos_recordings(recordings: list[tuple[Path, dict, dict]]) -> list[tuple[str, Recording]]:
    """``(tracksys, recording)`` of the six-position sessions among :func:`dataset_recordings`."""
    return [
        (e["tracksys"], read_recording(path)) for path, e, _ in recordings if e.get("task", "").lower() in SIXPOS_TASKS
    ]


def error_model_table() -> pd.DataFrame:
    """The twin's error model as shown: device, sensor, parameter, readable value, unit, source."""
    table = sensors.error_model_table()
    return table.assign(value=table["value"].map(readable_value))[
        ["device", "sensor", "parameter", "value", "unit", "source"]
    ]


def source_tag_counts(table: pd.DataFrame) -> pd.DataFrame:
    """How many error-model rows of each device carry each source tag (untagged rows count as ``sourced``)."""
    tags = table["source"].str.extract(r"\[(unverified|stand-in|assumed|derived)\]")[0].fillna("sourced")
    return pd.crosstab(table["device"], tags.rename("source tag"))


# ---------------------------------------------------------------------------------------------------------------
# Physical checks on the files.
# ---------------------------------------------------------------------------------------------------------------


def phase_mask(recording: Recording, trial_type: str) -> np.ndarray:
    """Samples inside the first event of ``trial_type`` (onset included, end excluded)."""
    event = recording.events[recording.events.trial_type == trial_type].iloc[0]
    return (recording.time >= event.onset) & (recording.time < event.onset + event.duration)


def truth_checks(motion_dir: Path | str, subject: str = "bench") -> dict[str, float]:
    """Checks of the true motion: the specific force at rest of the six-position session (largest deviation of its
    norm from g, largest horizontal component in the global frame, m/s^2) and the 45 rpm turntable run 1 (angle
    integrated over the phase / the nominal angle, and the mean rate at speed in rad/s).
    """
    truth = read_motion(motion_dir, subject, "sixpos", "truth")
    f_true = truth.vectors("rig", "acc")
    static = np.zeros(len(truth.time), bool)
    for _, ev in truth.events[truth.events.trial_type.str.startswith("pose_")].iterrows():
        static |= (truth.time >= ev.onset) & (truth.time < ev.onset + ev.duration)
    up_global = frames.rotate_to_global(truth.vectors("rig", "ori")[static], f_true[static])

    tt = read_motion(motion_dir, subject, "turntable45", "truth", run=1)
    w = np.linalg.norm(tt.vectors("rig", "gyr"), axis=1)
    angle = np.concatenate([[0.0], np.cumsum(0.5 * (w[1:] + w[:-1]) * np.diff(tt.time))])
    phase = tt.events[tt.events.trial_type == "turntable_45rpm"].iloc[0]
    inside = (tt.time >= phase.onset) & (tt.time <= phase.onset + phase.duration)
    expected = 45 / 60 * 2 * np.pi * (tt.time[inside][-1] - tt.time[inside][0])
    return {
        "rest_norm_error_mps2": np.abs(np.linalg.norm(f_true[static], axis=1) - frames.GRAVITY_MPS2).max(),
        "rest_horizontal_mps2": np.abs(up_global[:, :2]).max(),
        "turntable_angle_ratio": (angle[inside][-1] - angle[inside][0]) / expected,
        "turntable_rate_rad_s": w[inside].mean(),
    }


def static_pose_table(recording: Recording, unit: str, poses, gyro_noise_density_dps: float = 0.1) -> pd.DataFrame:
    """Per static pose of ``unit``: the norm of the mean specific force (m/s^2), its dominant axis, and the gyro
    noise (mean std over axes) over the white noise expected from the noise density (deg/s/sqrt(Hz)) at the
    Nyquist bandwidth.
    """
    rows = []
    for pose in poses:
        inside = phase_mask(recording, pose)
        acc_mean = recording.vectors(unit, "acc")[inside].mean(axis=0)
        gyr = recording.vectors(unit, "gyr")[inside]
        expected_std = gyro_noise_density_dps * np.pi / 180 * np.sqrt(recording.fs_hz / 2)
        rows.append(
            {
                "pose": pose,
                "mean_acc_norm_mps2": np.linalg.norm(acc_mean),
                "dominant_axis": "xyz"[np.argmax(np.abs(acc_mean))],
                "gyro_noise_ratio": gyr.std(axis=0).mean() / expected_std,
            }
        )
    return pd.DataFrame(rows)


def counts_per_g(recording: Recording, unit: str) -> np.ndarray:
    """Accelerometer counts per g of ``unit`` on x, y, z: half the difference of the mean output between the up
    and down six-position poses of each axis.
    """
    result = []
    for axis in "xyz":
        means = {
            sign: recording.samples[f"{unit}_acc_{axis}"][phase_mask(recording, f"pose_{axis}_{sign}")].mean()
            for sign in ("up", "down")
        }
        result.append((means["up"] - means["down"]) / 2)
    return np.array(result)


# ---------------------------------------------------------------------------------------------------------------
# Static calibration of the twin's units against the parameters it drew.
# ---------------------------------------------------------------------------------------------------------------


def accelerometer_recovery_table(calibrations: Mapping, sixpos: Mapping[str, Recording], units) -> pd.DataFrame:
    """Per unit: accelerometer scale error (recovered / true sensitivity - 1, %, per axis) and offset error
    (m/s^2, per axis, through the recovered gain).
    """
    rows = []
    for unit in units:
        acc = calibrations[unit].sensors["acc"]
        sensitivity, bias, _, _ = true_sensor(sixpos[unit], "acc")
        rows.append(
            {
                "unit": unit,
                "scale_error_pct": (acc.sensitivity / sensitivity - 1.0) * 100.0,
                "offset_error_mps2": acc.matrix @ (bias - acc.bias),
            }
        )
    return pd.DataFrame(rows, columns=["unit", "scale_error_pct", "offset_error_mps2"])


def unrounded_accelerometer_table(units, method: str, seed: int = 0) -> pd.DataFrame:
    """Per unit: the accelerometer scale (%) and offset (m/s^2) errors of a six-position calibration of the twin's
    six-position session simulated again without ADC rounding.
    """
    protocol = experiments.protocol("sixpos")
    plan = protocol.plan()
    field = site_field(DEFAULT_SITE)
    rows = []
    for unit in units:
        mount = next(m for m in protocol.mounts if m.tracksys == unit)
        recording = experiments.simulate_device_recording(
            protocol, mount, plan, field, seed, sensors.SimulationOptions(quantize=False)
        )
        found = ds.six_position(recording, method=method)
        sensitivity, bias, _, _ = true_sensor(recording, "acc")
        rows.append(
            {
                "unit": unit,
                "scale_error_pct": (found.acc.sensitivity / sensitivity - 1) * 100,
                "offset_error_mps2": found.acc.matrix @ (bias - found.acc.bias),
            }
        )
    return pd.DataFrame(rows, columns=["unit", "scale_error_pct", "offset_error_mps2"])


def gyro_offset_table(truth: Recording, calibrations: Mapping, sixpos: Mapping[str, Recording], units) -> pd.DataFrame:
    """Per unit: the error of the gyro offset (eq. 20) against what the gyro truly output at zero rate over the
    faces (its offset, the drift at the faces' mean time and the Earth rate it sensed), the noise floor of that
    comparison (standard error and bias random walk), and the sensed Earth rate, all per axis in rad/s.
    """
    earth_nwu = np.array(truth.info.site["earth_rate_nwu_rad_s"])
    rows = []
    for unit in units:
        calibration = calibrations[unit]
        gyro = calibration.sensors["gyr"]
        _, bias, per_si, p = true_sensor(sixpos[unit], "gyr")
        samples = np.concatenate([np.arange(a, b) for a, b in calibration.segments.values()])
        q_gs = device_truth(truth, unit)["q_gs"][samples]
        earth = frames.rotate_to_sensor(q_gs, np.broadcast_to(earth_nwu, (len(samples), 3))).mean(axis=0)
        time = sixpos[unit].time[samples]
        end = sixpos[unit].time[-1]
        grid = time[:: max(1, len(time) // 400)]
        bridge = np.mean(np.minimum.outer(grid, grid) - np.outer(grid, grid) / end)
        floor = np.hypot(
            np.array(gyro.residuals["offset_standard_error"]) / per_si,
            np.array(p["bias_random_walk"]) * math.sqrt(bridge),
        )
        error = (
            (gyro.bias - bias) / per_si
            - np.array(p["gain_matrix"]) @ earth
            - np.array(p["drift_end"]) * time.mean() / end
        )
        rows.append({"unit": unit, "error_rad_s": error, "floor_rad_s": floor, "earth_rate_rad_s": earth})
    return pd.DataFrame(rows, columns=["unit", "error_rad_s", "floor_rad_s", "earth_rate_rad_s"])


def gyro_scale_table(calibrations: Mapping, sixpos: Mapping[str, Recording], units) -> pd.DataFrame:
    """Per unit: gyro sensitivity recovered / true - 1 (%, per axis) and where the scale of z came from."""
    rows = []
    for unit in units:
        gyro = calibrations[unit].sensors["gyr"]
        sensitivity, _, _, _ = true_sensor(sixpos[unit], "gyr")
        rows.append(
            {
                "unit": unit,
                "scale_error_pct": (gyro.sensitivity / sensitivity - 1.0) * 100.0,
                "source": "turntable (eq. 25)" if "eq. 25" in gyro.method else "the moves",
            }
        )
    return pd.DataFrame(rows, columns=["unit", "scale_error_pct", "source"])


def tilt_errors_by_model(motion_dir: Path | str, subject: str, sixpos: Mapping[str, Recording], units) -> dict:
    """``unit -> (paper errors, misalignment errors)``: tilt error (deg) over the goniometer poses of the
    accelerometer calibrated by the paper's six-position model and by the misalignment (Ferraris) model.
    """
    errors = {}
    for unit in units:
        paper = ds.six_position(sixpos[unit], method="paper").acc
        ferraris = ds.six_position(sixpos[unit], method="misalignment").acc
        errors[unit] = (
            goniometer_tilt_errors(motion_dir, subject, unit, paper),
            goniometer_tilt_errors(motion_dir, subject, unit, ferraris),
        )
    return errors


def magnetometer_norm_errors(motion_dir: Path | str, subject: str, calibrations: Mapping, units):
    """The calibrated field norm over the magcal tumble of each unit with a magnetometer, by the ellipsoid fit
    and by the paper's diagonal model (eq. 21-24).

    Returns
    -------
    table : pandas.DataFrame
        ``unit``, ``model``, ``noise_free_max`` (largest ||m| - 1| on the noise-free field) and ``recorded_rms``
        (RMS of |m| - 1 on the recorded field), as fractions.
    norms : dict
        ``(unit, model) -> |m| - 1`` over the tumble on the noise-free field.
    times : dict
        ``unit ->`` time since the start of the tumble (s).
    """
    truth = read_motion(motion_dir, subject, "magcal", "truth")
    inclination = math.radians(truth.info.site["inclination_deg"])
    rows, norms, times = [], {}, {}
    for unit in [u for u in units if "mag" in calibrations[u].sensors]:
        magcal = read_motion(motion_dir, subject, "magcal", unit)
        sensor = calibrations[unit].sensors["mag"]
        p = magcal.info.true_parameters["mag"]
        field = device_truth(truth, unit)["mag_ut"]
        clean = field @ np.array(p["gain_matrix"]).T + np.array(p["offset_total"])
        if "ut_per_count" in p:
            clean = clean / p["ut_per_count"] * np.array(p["raw_axis_signs"])
        recorded = magcal.vectors(unit, "mag").astype(float)
        tumble = ds.event_mask(magcal, lambda t: t == "tumble")
        times[unit] = magcal.time[tumble] - magcal.time[tumble][0]
        signs = np.array(sensor.residuals["axis_signs"])
        pole_mean = {
            label: recorded[ds.event_mask(magcal, label.__eq__)].mean(axis=0)
            for label in (f"mag_{a}_{pole}" for a in "xyz" for pole in ("north", "south"))
        }
        paper = cal.magnetometer_scale_offset(
            [signs[i] * pole_mean[f"mag_{a}_north"][i] for i, a in enumerate("xyz")],
            [signs[i] * pole_mean[f"mag_{a}_south"][i] for i, a in enumerate("xyz")],
            inclination,
        )
        models = {
            "ellipsoid": sensor.apply,
            "paper eq. 21-24": lambda x, paper=paper, signs=signs: paper.apply(x * signs),
        }
        for model, apply in models.items():
            noise_free = np.linalg.norm(apply(clean[tumble]), axis=1) - 1.0
            noisy = np.linalg.norm(apply(recorded[tumble]), axis=1) - 1.0
            rows.append((unit, model, np.abs(noise_free).max(), np.sqrt(np.mean(noisy**2))))
            norms[(unit, model)] = noise_free
    table = pd.DataFrame(rows, columns=["unit", "model", "noise_free_max", "recorded_rms"])
    return table, norms, times


# ---------------------------------------------------------------------------------------------------------------
# The real imucal session.
# ---------------------------------------------------------------------------------------------------------------


def imucal_reference(folder: Path | str, session: pd.DataFrame, fs_hz: float):
    """The imucal package's own Ferraris calibration of its example session, or None when imucal is not installed."""
    try:
        import imucal  # a peer library, optional: compared with when installed
    except ImportError:
        return None
    sections = pd.DataFrame(json.loads((Path(folder) / "example_ferraris_session_list.json").read_text())).T
    regions = imucal.ferraris_regions_from_section_list(session.set_index("n_samples"), sections)
    return imucal.FerrarisCalibration().compute(regions, fs_hz, "m/s^2", "deg/s")


def face_norm_table(acc: np.ndarray, ranges: Mapping, calibrations: Mapping, reference=None) -> pd.DataFrame:
    """Static |acc| (m/s^2) per face (rows, :data:`limbkit.calibration.POSES`): raw, and calibrated by each of
    ``calibrations`` (column name to calibration with ``sensors["acc"]``) and by imucal's ``reference`` if given.
    """
    columns = {"raw": lambda a: a}
    columns.update({name: calibration.sensors["acc"].apply for name, calibration in calibrations.items()})
    if reference is not None:
        columns["imucal Ferraris"] = lambda a: reference.calibrate(a, np.zeros_like(a), "m/s^2", "deg/s")[0]
    return pd.DataFrame(
        {
            name: [float(np.linalg.norm(apply(acc[slice(*ranges[face])]).mean(axis=0))) for face in cal.POSES]
            for name, apply in columns.items()
        },
        index=pd.Index(cal.POSES, name="face"),
    )


def half_face_norm_errors(
    gyr: np.ndarray, acc: np.ndarray, fs_hz: float, ranges: Mapping, *, device_id: str, date: str, methods
) -> pd.DataFrame:
    """Per accelerometer model (index ``method``): the largest ||acc| - g| (m/s^2) over the faces when the first
    half of each static face calibrates, on those first halves (``in_sample_mps2``) and on the second halves
    (``out_of_sample_mps2``).
    """
    poses = cal.six_position_segments(gyr, acc, fs_hz, ranges=ranges)
    turns = cal.turn_segments(gyr, acc, fs_hz, ranges=ranges)
    halves = {pose: cal.segment_halves(segment, gyr, acc) for pose, segment in poses.items()}
    rows = []
    for method in methods:
        first_half = cal.calibrate_from_segments(
            {p: h[0] for p, h in halves.items()},
            fs_hz,
            device_id=device_id,
            turns=turns,
            method=method,
            acc_units="m/s^2",
            gyr_units="deg/s",
            date=date,
        )
        out_norms = cal.face_norm_residuals(first_half.sensors["acc"], {p: h[1] for p, h in halves.items()})
        in_norms = cal.face_norm_residuals(first_half.sensors["acc"], {p: h[0] for p, h in halves.items()})
        rows.append(
            {
                "method": method,
                "in_sample_mps2": in_norms["face_norm_max_error_mps2"],
                "out_of_sample_mps2": out_norms["face_norm_max_error_mps2"],
            }
        )
    return pd.DataFrame(rows).set_index("method")


# ---------------------------------------------------------------------------------------------------------------
# Range of motion in the twin's arm sessions.
# ---------------------------------------------------------------------------------------------------------------


def abduction_curves(
    session: Session,
    calibrated: Path | str,
    reference_pose_s: tuple[float, float],
    *,
    min_peak_deg: float,
    min_prominence_deg: float,
) -> dict[str, tuple]:
    """``name -> (time_s, shoulder elevation deg, repetitions)`` of the truth and of each device on the upper arm
    (named by its device), each aligned from the reference pose.
    """
    t_true, q_upper_true, _ = true_segment_orientations(session)
    curves = {"truth": (t_true, shoulder_elevation_deg(q_upper_true))}
    for tracksys in devices_on(session, "upperarm"):
        t, _, q_t, _ = segment_orientation(session, tracksys, calibrated, reference_pose_s)
        curves[session.recordings[tracksys].info.device] = (t, shoulder_elevation_deg(q_t))
    return {
        name: (
            t,
            angle,
            tasks.segment_repetitions(angle, min_peak_deg=min_peak_deg, min_prominence_deg=min_prominence_deg),
        )
        for name, (t, angle) in curves.items()
    }


def exact_orientation_peaks(
    session: Session,
    device: str,
    reference_pose_s: tuple[float, float],
    *,
    min_peak_deg: float,
    min_prominence_deg: float,
) -> np.ndarray:
    """Peak shoulder elevations (deg) of the upper-arm ``device`` from its exact (true) sensor orientation, aligned
    from the reference pose as its measured one is.
    """
    move = next(n for n in devices_on(session, "upperarm") if session.recordings[n].info.device == device)
    exact = arm.device_truth(session.recordings["truth"], move)
    t_move = session.recordings[move].time
    pose = (t_move >= reference_pose_s[0]) & (t_move <= reference_pose_s[1])
    mount = session.recordings["truth"].info.mounts[move]
    alignment = kinematics.reference_pose_alignment(
        {"upperarm": exact["q_gs"][pose]}, {"upperarm": np.array(mount["q_segment_sensor_nominal_wxyz"])}
    )
    elevation = shoulder_elevation_deg(
        kinematics.segment_orientations(exact["q_gs"], alignment.q_sensor_segment["upperarm"], alignment.q_gt)
    )
    return tasks.segment_repetitions(
        elevation, min_peak_deg=min_peak_deg, min_prominence_deg=min_prominence_deg
    ).peak_deg


@dataclass(frozen=True)
class ElbowComparison:
    """Elbow flexion of the twin's elbow-extension session: truth and forearm devices, and the phone on the MTx's
    clock.

    Attributes
    ----------
    curves : dict
        ``name -> (time_s, flexion deg, gyro rad/s or None)`` of the truth and each forearm device.
    repetitions : dict
        ``name ->`` its flexion repetitions.
    clock : sync result
        The phone's clock aligned to the MTx's by their gyro norms (``offset_s``, ``residual_s``).
    time_s : numpy.ndarray
        The MTx's sample times (s).
    flexion_mtx : numpy.ndarray
        The MTx's elbow flexion (deg).
    flexion_phone : numpy.ndarray
        The phone's, resampled to the MTx's clock (NaN outside its recording).
    """

    curves: dict
    repetitions: dict
    clock: object
    time_s: np.ndarray
    flexion_mtx: np.ndarray
    flexion_phone: np.ndarray

    @property
    def both(self) -> np.ndarray:
        """The MTx's samples where the phone's flexion is known."""
        return np.isfinite(self.flexion_phone)

    @property
    def difference_deg(self) -> np.ndarray:
        """Phone - MTx elbow flexion (deg) where both are known."""
        return self.flexion_phone[self.both] - self.flexion_mtx[self.both]


def elbow_comparison(
    session: Session, calibrated: Path | str, reference_pose_s: tuple[float, float]
) -> ElbowComparison:
    """The elbow flexion of the truth and each forearm device of the elbow-extension ``session`` (the upper arm
    hangs still: its orientation in T is the identity), with the phone's clock aligned to the MTx's.
    """
    identity = np.array([1.0, 0.0, 0.0, 0.0])
    t_true, q_upper_true, q_fore_true = true_segment_orientations(session)
    curves = {"truth": (t_true, np.degrees(kinematics.elbow_flexion(q_upper_true, q_fore_true)), None)}
    for tracksys in devices_on(session, "forearm"):
        t, _, q_t, gyr = segment_orientation(session, tracksys, calibrated, reference_pose_s)
        curves[session.recordings[tracksys].info.device] = (t, np.degrees(kinematics.elbow_flexion(identity, q_t)), gyr)
    repetitions = {
        name: tasks.segment_repetitions(angle, min_peak_deg=90.0, min_prominence_deg=60.0)
        for name, (_, angle, _) in curves.items()
    }
    t_mtx, flex_mtx, gyr_mtx = curves["mtx"]
    t_phone, flex_phone, gyr_phone = curves["phone"]
    clock = sync.synchronise(t_mtx, gyr_mtx, t_phone, gyr_phone, fs_a_hz=100.0, fs_b_hz=100.0)
    phone_on_mtx_clock = sync.resample(t_phone + clock.offset_s, flex_phone, t_mtx)
    return ElbowComparison(curves, repetitions, clock, t_mtx, flex_mtx, phone_on_mtx_clock)


def repetition_rows(recording: Recording, name: str) -> list[dict]:
    """One row per ``repetition`` event of a joint-angle recording: its number, angle, peak, range and SPARC."""
    reps = recording.events[recording.events["trial_type"] == "repetition"]
    return [
        {
            "recording": name,
            "repetition": int(row.repetition),
            "angle": row.angle,
            "peak (deg)": row.peak_deg,
            "range (deg)": row.arc_deg,
            "SPARC": row.sparc,
        }
        for row in reps.itertuples()
    ]


# ---------------------------------------------------------------------------------------------------------------
# The WISE recordings against the authors' tables.
# ---------------------------------------------------------------------------------------------------------------


def wise_missing_values(load_reports) -> pd.Series:
    """Values 666 (missing) per WISE column (time excluded), summed over the load reports of the trials."""
    return pd.Series({c: sum(r.missing_values[c] for r in load_reports) for c in datasets.WISE_COLUMNS[1:]})


WISE_RIGHT_SHOULDER_HEADER_NAMES = {
    "ref": "RightShoulder_Ext.-Flex.",
    "rbd": "RightShoulder_Abd.-Add.",
    "rie": "RightShoulder_Int.-Ext.",
}
"""The header's names of the right-shoulder exercises' angles."""


def header_mapping_matches(
    peak_tables: Mapping[str, pd.DataFrame], loaded: Mapping, tolerance_deg: float
) -> pd.DataFrame:
    """How many tabulated right-shoulder repetitions the peaks reproduce (Kinect and IMU within ``tolerance_deg``)
    with the files read by the true 17-field mapping and by the header's names (each name taking the field at its
    position in the header). One row per mapping: ``mapping``, ``matched``, ``total``.
    """
    by_header = {name: datasets.WISE_COLUMNS[i] for i, name in enumerate(datasets.WISE_HEADER[:17])}
    rows = []
    for mapping in ("true (17 fields)", "header's names"):
        total = matched = 0
        for subject, table in peak_tables.items():
            for exercise, name in WISE_RIGHT_SHOULDER_HEADER_NAMES.items():
                tab = table[table["exercise"] == exercise]
                stem = datasets.WISE_EXERCISES[exercise][0]
                columns = (
                    (f"kinect_{stem}", f"imu_{stem}")
                    if mapping.startswith("true")
                    else (by_header[f"Kinect_{name}"], by_header[f"IMU_{name}"])
                )
                total += len(tab)
                if tab.empty:  # no rows left for this exercise (e.g. its trial file is absent)
                    continue
                try:
                    result = tasks.wise_trial_peaks(loaded[(subject, exercise)][0], *columns, stem.split("_", 1)[1])
                except ValueError:
                    continue
                for r in tab.itertuples():
                    j = r.repetition - 1
                    matched += int(
                        j < len(result.repetitions)
                        and abs(result.kinect_peak_deg[j] - r.kinect_peak_deg) <= tolerance_deg
                        and abs(result.imu_peak_deg[j] - r.imu_peak_deg) <= tolerance_deg
                    )
        rows.append({"mapping": mapping, "matched": matched, "total": total})
    return pd.DataFrame(rows)


def wise_comparison(peak_tables: Mapping[str, pd.DataFrame], loaded: Mapping, tolerance_deg: float):
    """Limbkit's segmentation of every tabulated WISE trial against the authors' peak tables.

    Returns
    -------
    comparison : pandas.DataFrame
        One row per tabulated repetition: subject, exercise, joint, repetition, the table's and limbkit's Kinect and
        IMU peaks (deg; NaN where limbkit found fewer repetitions), repetitions found, the errors and ``match``
        (both within ``tolerance_deg``).
    results : dict
        ``(subject, exercise) ->`` limbkit's segmentation of the trial.
    problems : list of str
        The trials that could not be segmented, with why.
    """
    rows, results, problems = [], {}, []
    for subject, table in peak_tables.items():
        for exercise, tab in table.groupby("exercise", sort=False):
            stem = datasets.WISE_EXERCISES[exercise][0]
            try:
                result = tasks.wise_trial_peaks(
                    loaded[(subject, exercise)][0], f"kinect_{stem}", f"imu_{stem}", stem.split("_", 1)[1]
                )
            except ValueError as problem:
                problems.append(
                    f"{subject} {exercise}: not segmented ({problem}); "
                    f"its {len(tab)} tabulated repetitions are left out"
                )
                continue
            results[(subject, exercise)] = result
            for r in tab.itertuples():
                j = r.repetition - 1
                found = j < len(result.repetitions)
                rows.append(
                    {
                        "subject": subject,
                        "exercise": exercise,
                        "joint": stem.split("_", 1)[1],
                        "repetition": r.repetition,
                        "table_kinect_deg": r.kinect_peak_deg,
                        "table_imu_deg": r.imu_peak_deg,
                        "limbkit_kinect_deg": result.kinect_peak_deg[j] if found else np.nan,
                        "limbkit_imu_deg": result.imu_peak_deg[j] if found else np.nan,
                        "repetitions_found": len(result.repetitions),
                    }
                )
    comparison = pd.DataFrame(rows)
    comparison["kinect_error_deg"] = comparison["limbkit_kinect_deg"] - comparison["table_kinect_deg"]
    comparison["imu_error_deg"] = comparison["limbkit_imu_deg"] - comparison["table_imu_deg"]
    comparison["match"] = (comparison["kinect_error_deg"].abs() <= tolerance_deg) & (
        comparison["imu_error_deg"].abs() <= tolerance_deg
    )
    return comparison, results, problems


def trough_matches(results: Mapping, peak_tables: Mapping[str, pd.DataFrame], tolerance_deg: float = 0.01):
    """``(found, total)``: how many of the tables' fifth column (``kinect_trough_deg``) are a local minimum of the
    smoothed Kinect angle of limbkit's segmentation, within ``tolerance_deg``.
    """
    total = found = 0
    for (subject, exercise), result in results.items():
        k = result.kinect_deg
        inner = np.arange(1, len(k) - 1)
        minima = k[inner[(k[inner] <= k[inner - 1]) & (k[inner] <= k[inner + 1])]]
        tab = peak_tables[subject][peak_tables[subject]["exercise"] == exercise]
        for trough in tab["kinect_trough_deg"]:
            total += 1
            found += int(np.min(np.abs(minima - trough)) <= tolerance_deg)
    return found, total


def wise_peak_agreement(results: Mapping):
    """Every repetition's Kinect and IMU peaks (``subject``, ``exercise``, ``joint``, ``kinect_deg``, ``imu_deg``)
    and their agreement, ``joint -> (Bland-Altman IMU - Kinect, ICC(2,1), ICC(3,1))`` for all joints (``"all"``)
    then each joint.
    """
    rows = []
    for (subject, exercise), result in results.items():
        joint = datasets.WISE_EXERCISES[exercise][0].split("_", 1)[1]
        for j in range(len(result.repetitions)):
            rows.append(
                {
                    "subject": subject,
                    "exercise": exercise,
                    "joint": joint,
                    "kinect_deg": result.kinect_peak_deg[j],
                    "imu_deg": result.imu_peak_deg[j],
                }
            )
    peaks = pd.DataFrame(rows)
    agreement = {}
    for joint, group in [("all", peaks), *peaks.groupby("joint", sort=False)]:
        pair = group[["imu_deg", "kinect_deg"]].to_numpy()
        agreement[joint] = (
            reliability.bland_altman(group["imu_deg"], group["kinect_deg"]),
            reliability.icc(pair, "ICC(2,1)"),
            reliability.icc(pair, "ICC(3,1)"),
        )
    return peaks, agreement
