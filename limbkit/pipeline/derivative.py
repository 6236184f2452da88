"""A processed session as BIDS-motion recordings: joint angles (JNTANG) per arm, orientations (ORNT) per sensor.

Per arm (a :class:`~limbkit.pipeline.session.Chain`), ``tracksys-<kind>joints`` (``tracksys-joints`` when sensors
of several kinds form the arm):

* JNTANG channels ``shoulder_jntang_elevation``, ``shoulder_jntang_plane``, ``shoulder_jntang_rotation``,
  ``elbow_jntang_flexion``, ``elbow_jntang_carrying``, ``elbow_jntang_pronation`` in **degrees** (ISB, see
  :mod:`limbkit.kinematics`), ``n/a`` where a sensor had a gap;
* ORNT channels ``<segment>_ori_w..z``: ``R_T,segment``, each segment's orientation in the trunk frame T;
* events: the reference pose and one ``repetition`` row per repetition of the main angle, with its peak, arc
  and SPARC; in a peg or bag task with segment lengths, one ``transfer`` row per transfer of the wrist path, with
  its movement time, path length, peak speed, SPARC and log dimensionless jerk;
* ``motion.json``: ``SamplingFrequency`` of the common time base, and under ``limbkit`` the estimator, each
  sensor's placement and calibration id, the alignment (mode, window, ``R_S,segment``, ``R_GT``), the
  repetitions summary and the source files.

Per sensor, ``tracksys-<label>`` with ``<point>_ori_w..z``: the sensor orientation ``R_GS`` in the global frame on
the sensor's own samples.
"""

from __future__ import annotations

import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from limbkit._version import __version__
from limbkit.pipeline.session import ANGLES, REFERENCE_MARGIN_S, REST_S, Chain, SessionResult
from limbkit.recording import Recording, write_recording

TRUNK_FRAME = {
    "SpatialAxes": "FLU",
    "RotationRule": "right-hand",
    "RotationOrder": "n/a",
    "Description": "Trunk frame T of limbkit (limbkit.kinematics): origin at the shoulder, x anterior, y to the "
    "subject's left, z up, upright and facing the mean heading of the segments in the reference "
    "pose. Orientation channels hold the unit quaternion (scalar first) of R_T,segment, which takes "
    "segment-frame vectors into T; segment frames are parallel to T with the arm hanging, elbow "
    "extended, thumb forward, z along the segment towards the proximal joint.",
}

EVENT_COLUMNS = {
    "repetition": {"Description": "Repetition number within the recording (n/a for the reference pose)."},
    "angle": {"Description": "The joint angle the repetition is segmented on (a JNTANG channel name)."},
    "peak_deg": {"Description": "Largest value of that angle within the repetition.", "Units": "deg"},
    "arc_deg": {"Description": "Range of motion: largest minus smallest value within the repetition.", "Units": "deg"},
    "sparc": {
        "Description": "Spectral arc length (SPARC, Balasubramanian et al. 2015) of the angular speed of that "
        "angle within the repetition; more negative is less smooth.",
        "Units": "n/a",
    },
    "trial_type": {
        "Description": "reference_pose: the static pose (arm hanging) the sensor-to-segment alignment "
        "was measured in; repetition: one movement cycle of the main angle.",
        "Levels": {
            "reference_pose": "static reference pose used for the alignment",
            "repetition": "one repetition of the main angle",
        },
    },
}

TRANSFER_COLUMNS = {
    "transfer": {"Description": "Transfer number within the recording (n/a for other events)."},
    "movement_time_s": {"Description": "Movement time of the transfer (its duration).", "Units": "s"},
    "path_length_m": {"Description": "Length of the wrist path within the transfer (two-segment model).", "Units": "m"},
    "peak_speed_m_s": {"Description": "Largest wrist speed within the transfer.", "Units": "m/s"},
    "ldlj": {
        "Description": "Log dimensionless jerk of the wrist velocity within the transfer (limbkit.smoothness); "
        "more negative is less smooth.",
        "Units": "n/a",
    },
}
"""Event columns added when a chain has transfers (peg and bag tasks with segment lengths)."""


def _event_sidecar(chain: Chain) -> dict:
    if not chain.transfers:
        return EVENT_COLUMNS
    sidecar = {k: dict(v) for k, v in EVENT_COLUMNS.items()}
    sidecar["sparc"] = {
        "Description": "Spectral arc length (SPARC, Balasubramanian et al. 2015) of the angular speed "
        "of the angle within a repetition, or of the wrist speed within a transfer; "
        "more negative is less smooth.",
        "Units": "n/a",
    }
    sidecar["trial_type"] = {
        "Description": sidecar["trial_type"]["Description"] + " transfer: one movement of the wrist between pauses "
        "(limbkit.tasks.segment_transfers).",
        "Levels": dict(sidecar["trial_type"]["Levels"], transfer="one transfer of the wrist between pauses"),
    }
    sidecar.update(TRANSFER_COLUMNS)
    return sidecar


def alignment_meta(chain: Chain) -> dict:
    """The ``alignment`` block of a joint-angle recording's ``motion.json``."""
    a = chain.alignment
    block = {
        "method": (
            "static reference pose (limbkit.kinematics.reference_pose_alignment, mode 'pose')"
            if chain.alignment_method == "pose"
            else "functional: segment long axes from gravity in the static pose, rotation about them from the "
            "elbow flexion axis fitted over the session's movements (limbkit.kinematics."
            "flexion_axis_in_sensors, functional_hinge_alignment)"
        ),
        "reference_pose": "arm hanging, elbow extended, thumb forward"
        if chain.alignment_method == "pose"
        else "arm hanging, elbow extended (forearm rotation in the pose is the zero of pronation)",
        "window_s": [round(v, 6) for v in chain.reference_s],
        "window_rule": f"the rest of at least {REST_S} s at the start, up to {REFERENCE_MARGIN_S} s before the "
        f"earliest motion onset (limbkit.sync.motion_bounds)",
        "q_global_trunk_wxyz": [round(float(v), 12) for v in a.q_gt],
        "heading_reference": (
            "shared: every sensor's heading refers to magnetic north"
            if a.q_gt_segment is None
            else "per sensor: a 6D estimate's heading is arbitrary, so each segment's trunk frame "
            "faces that segment's own heading in the reference pose"
        ),
        "q_sensor_segment_wxyz": {seg: [round(float(v), 12) for v in q] for seg, q in a.q_sensor_segment.items()},
        "tilt_correction_deg": {seg: round(float(np.degrees(v)), 6) for seg, v in a.tilt_correction_rad.items()},
        "heading_spread_deg": (
            None if not np.isfinite(a.heading_spread_rad) else round(float(np.degrees(a.heading_spread_rad)), 6)
        ),
        **(
            {}
            if a.q_gt_segment is None
            else {
                "q_global_trunk_per_segment_wxyz": {
                    seg: [round(float(v), 12) for v in q] for seg, q in a.q_gt_segment.items()
                }
            }
        ),
    }
    if chain.alignment_requested == "pose":
        block["functional_alignment"] = "not requested (alignment 'pose'; limbkit process --alignment functional|auto)"
        return block
    block["requested"] = chain.alignment_requested
    fit = chain.hinge_fit
    info = {"used": chain.alignment_method == "functional", "note": chain.alignment_note}
    if fit is not None:
        info.update(
            {
                "axis_upperarm_sensor": [round(float(v), 9) for v in fit.axis_upper],
                "axis_forearm_sensor_reference": [round(float(v), 9) for v in fit.axis_fore_reference],
                "hinge_fraction": round(fit.hinge_fraction, 6),
                "flexion_share": round(fit.flexion_share, 6),
                "flexion_range_deg": round(float(np.degrees(fit.flexion_range_rad)), 4),
                "samples": fit.samples,
                "excited": fit.excited,
            }
        )
    block["functional_alignment"] = info
    return block


def _meta_base(result: SessionResult, tracksys_name: str, fs_hz: float, description: str) -> dict:
    synthetic = bool(result.synthetic)
    own = {
        "synthetic": synthetic,
        **result.synthetic,
        "derived_by": f"limbkit process (limbkit {__version__})",
        "estimator": result.estimator,
    }
    return {
        "TaskName": result.task,
        "TaskDescription": description,
        "TrackingSystemName": tracksys_name,
        "SamplingFrequency": float(fs_hz),
        "limbkit": own,
    }


def _channels(rows: list[dict]) -> pd.DataFrame:
    columns = ("name", "component", "type", "tracked_point", "units", "reference_frame", "description")
    return pd.DataFrame({c: pd.Series([r[c] for r in rows], dtype="str") for c in columns})


def _sensor_info(result: SessionResult, tracksys: str, calibrations: dict) -> dict:
    sensor = result.sensors[tracksys]
    return {
        "tracksys": tracksys,
        "device": sensor.device,
        "placement": sensor.placement.text() if sensor.placement else None,
        "placement_source": sensor.placement_source,
        "magnetometer": sensor.magnetometer,
        "rest": sensor.rest_note,
        "time_base": sensor.time_note,
        "gyro_offset_removed_radps": sensor.gyro_offset_radps,
        **calibrations.get(tracksys, {}),
    }


def chain_recording(result: SessionResult, chain: Chain, calibrations: dict, sources: list[str]):
    """The joint-angle recording of one arm."""
    rows, columns = [], {}
    for name, values in chain.angles_rad.items():
        point, label, text = ANGLES[name]
        channel = f"{point}_jntang_{label}"
        columns[channel] = np.degrees(values)
        rows.append(
            {
                "name": channel,
                "component": "n/a",
                "type": "JNTANG",
                "tracked_point": point,
                "units": "deg",
                "reference_frame": "n/a",
                "description": f"{text}; {chain.side} arm",
            }
        )
    for segment, q in chain.q_t.items():
        for j, c in enumerate("wxyz"):
            columns[f"{segment}_ori_{c}"] = q[:, j]
            rows.append(
                {
                    "name": f"{segment}_ori_{c}",
                    "component": f"quat_{c}",
                    "type": "ORNT",
                    "tracked_point": segment,
                    "units": "n/a",
                    "reference_frame": "trunk",
                    "description": f"R_T,{segment}: {segment} orientation in the trunk frame, from sensor "
                    f"{chain.sensors[segment]} ({result.estimator} estimator) and the "
                    + ("reference-pose alignment" if chain.alignment_method == "pose" else "functional alignment"),
                }
            )
    samples = pd.DataFrame(columns, index=pd.Index(chain.time_s, name="time", dtype="float64"))
    summary = {}
    if chain.repetitions:
        main = chain.main_angle
        peaks = np.array([r[f"{main}_peak_deg"] for r in chain.repetitions])
        arcs = np.array([r[f"{main}_arc_deg"] for r in chain.repetitions])
        summary = {
            "angle": main,
            "count": len(peaks),
            "mean_peak_deg": round(float(peaks.mean()), 6),
            "sd_peak_deg": round(float(peaks.std(ddof=1)), 6) if len(peaks) > 1 else None,
            "mean_arc_deg": round(float(arcs.mean()), 6),
        }
    description = (
        f"ISB joint angles of the {chain.side} arm from "
        + ", ".join(f"{s} ({seg})" for seg, s in chain.sensors.items())
        + f", computed by limbkit process with the {result.estimator} orientation estimator"
    )
    meta = _meta_base(result, f"limbkit joint angles ({', '.join(chain.sensors.values())})", chain.fs_hz, description)
    meta["limbkit"].update(
        {
            "angles_units": "deg",
            "side": chain.side,
            "sensors": {seg: _sensor_info(result, s, calibrations) for seg, s in chain.sensors.items()},
            "calibration_ids": {s: (calibrations.get(s) or {}).get("calibration_id") for s in chain.sensors.values()},
            "time_base": f"common grid at {chain.fs_hz:g} Hz over the overlap of the sensors' times (orientations "
            f"slerped; n/a inside a sensor's time gap)",
            "alignment": alignment_meta(chain),
            "main_angle": None if chain.main_angle is None else "{}_jntang_{}".format(*ANGLES[chain.main_angle][:2]),
            "repetitions": summary,
            "notes": list(chain.notes),
            "sources": sources,
        }
    )
    if chain.task_measures:
        measures = dict(chain.task_measures)
        if chain.transfers:
            times = np.array([t["movement_time_s"] for t in chain.transfers])
            measures["mean_movement_time_s"] = round(float(times.mean()), 6)
        meta["limbkit"]["task_measures"] = measures
    events = [
        {
            "onset": chain.reference_s[0],
            "duration": chain.reference_s[1] - chain.reference_s[0],
            "trial_type": "reference_pose",
            "repetition": None,
            "angle": "n/a",
            "peak_deg": np.nan,
            "arc_deg": np.nan,
            "sparc": np.nan,
        }
    ]
    for r in chain.repetitions:
        name = "{}_jntang_{}".format(*ANGLES[r["angle"]][:2])
        events.append(
            {
                "onset": r["start_s"],
                "duration": r["end_s"] - r["start_s"],
                "trial_type": "repetition",
                "repetition": int(r["repetition"]),
                "angle": name,
                "peak_deg": r[f"{r['angle']}_peak_deg"],
                "arc_deg": r[f"{r['angle']}_arc_deg"],
                "sparc": np.nan if r["sparc"] is None else r["sparc"],
            }
        )
    for t in chain.transfers:
        events.append(
            {
                "onset": t["start_s"],
                "duration": t["end_s"] - t["start_s"],
                "trial_type": "transfer",
                "repetition": None,
                "angle": "n/a",
                "peak_deg": np.nan,
                "arc_deg": np.nan,
                "sparc": t["sparc"],
                "transfer": int(t["transfer"]),
                "movement_time_s": t["movement_time_s"],
                "path_length_m": t["path_length_m"],
                "peak_speed_m_s": t["peak_speed_m_s"],
                "ldlj": t["log_dimensionless_jerk"],
            }
        )
    events = pd.DataFrame(events)
    events["repetition"] = pd.Series(
        [None] + [int(r["repetition"]) for r in chain.repetitions] + [None] * len(chain.transfers), dtype=object
    )
    if chain.transfers:
        events["transfer"] = pd.Series(
            [None] * (1 + len(chain.repetitions)) + [int(t["transfer"]) for t in chain.transfers], dtype=object
        )
        events = events.sort_values("onset", kind="stable").reset_index(drop=True)
    return Recording(
        samples,
        _channels(rows),
        meta,
        events,
        chain.label,
        channels_sidecar={"reference_frame": {"Levels": {"trunk": TRUNK_FRAME}}},
        events_sidecar=_event_sidecar(chain),
    )


def sensor_recording(result: SessionResult, tracksys: str, calibrations: dict, source: str):
    """The orientation ``R_GS`` of one sensor on its own samples."""
    sensor = result.sensors[tracksys]
    rows, columns = [], {}
    for j, c in enumerate("wxyz"):
        name = f"{sensor.point}_ori_{c}"
        columns[name] = sensor.q_gs[:, j]
        rows.append(
            {
                "name": name,
                "component": f"quat_{c}",
                "type": "ORNT",
                "tracked_point": sensor.point,
                "units": "n/a",
                "reference_frame": "global",
                "description": f"R_GS of {tracksys} by the {result.estimator} estimator; magnetometer "
                f"{sensor.magnetometer}",
            }
        )
    samples = pd.DataFrame(columns, index=pd.Index(sensor.time_s, name="time", dtype="float64"))
    meta = _meta_base(
        result,
        f"limbkit orientation of {tracksys}",
        sensor.fs_hz,
        f"orientation of sensor {tracksys} estimated by limbkit process ({result.estimator})",
    )
    meta["limbkit"].update({"sensor": _sensor_info(result, tracksys, calibrations), "sources": [source]})
    events = pd.DataFrame(
        {
            "onset": pd.Series([], dtype="float64"),
            "duration": pd.Series([], dtype="float64"),
            "trial_type": pd.Series([], dtype="str"),
        }
    )
    return Recording(samples, _channels(rows), meta, events, tracksys)


def recording_texts(recordings: dict, folder: str) -> dict[str, str]:
    """``relative path -> text`` of every file :func:`limbkit.recording.write_recording` writes for
    ``{stem: Recording}`` into ``folder`` (relative to the output root).
    """
    texts = {}
    with tempfile.TemporaryDirectory(prefix="limbkit-process-") as tmp:
        for stem, recording in recordings.items():
            for path in write_recording(recording, Path(tmp), stem):
                texts[f"{folder}/{path.name}"] = path.read_text(encoding="utf-8")
    return texts
