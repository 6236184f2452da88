"""The arm-task sessions of the twin (range of motion, test-retest): reading or simulating a session, and each
device's segment orientation in the trunk frame, aligned from the reference pose at the start of the session, and
the shoulder elevation of the upper-arm devices over the movement of each run.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from limbkit import frames, kinematics, orientation, sync
from limbkit.calibration import Calibration
from limbkit.calibration.dataset import apply_calibration, calibration_file_name, device_id_of
from limbkit.recording import Session, read_session
from limbkit.sim import arm


def arm_session(
    raw: Path | str, subject: str, task: str, run: int | None = None, *, seed: int = 0
) -> tuple[Session, str]:
    """The twin's arm-task session and a label of where it came from: read from ``raw``, else simulated in memory
    with ``seed`` (the same recordings ``limbkit simulate`` writes).
    """
    try:
        return read_session(Path(raw), subject, task, run=run), f"limbkit twin (data/raw, seed {seed})"
    except FileNotFoundError:
        protocol = next(p for p in arm.arm_protocols() if p.task == task and p.run == run)
        return arm.simulate_arm_session(protocol, seed=seed), f"limbkit twin (simulated in memory, seed {seed})"


def sensor_orientation(recording, tracksys: str, calibrated: Path | str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(time_s, R_GS quaternions, gyro rad/s)`` of one device: the MTx's on-board orientation, or for a low-cost
    unit the complementary filter on its sensors calibrated with its file in ``<calibrated>/calibration``.
    """
    if recording.meta["limbkit"]["device"] == "mtx":
        return recording.time, recording.vectors(tracksys, "ori"), recording.vectors(tracksys, "gyr")
    device_id = device_id_of(recording.meta, tracksys)
    calibration = Calibration.load(Path(calibrated) / "calibration" / calibration_file_name(device_id))
    si = apply_calibration(calibration, recording)
    gyr = si.vectors(tracksys, "gyr")
    q = orientation.complementary_quaternion_fast(
        gyr, si.vectors(tracksys, "acc"), si.vectors(tracksys, "mag"), fs_hz=recording.fs_hz
    )
    return si.time, q, gyr


def segment_orientation(
    session: Session, tracksys: str, calibrated: Path | str, rest_s: tuple[float, float]
) -> tuple[np.ndarray, str, np.ndarray, np.ndarray]:
    """``(time_s, segment name, R_T,segment, gyro rad/s)`` of one device, aligned to its segment from the reference
    pose held over the device-clock window ``rest_s`` and the nominal mounting in the truth's sidecar.
    """
    mount = session.recordings["truth"].meta["limbkit"]["mounts"][tracksys]
    t, q_gs, gyr = sensor_orientation(session.recordings[tracksys], tracksys, calibrated)
    pose = (t >= rest_s[0]) & (t <= rest_s[1])
    alignment = kinematics.reference_pose_alignment(
        {mount["segment"]: q_gs[pose]}, {mount["segment"]: np.array(mount["q_segment_sensor_nominal_wxyz"])}
    )
    q_t = kinematics.segment_orientations(q_gs, alignment.q_sensor_segment[mount["segment"]], alignment.q_gt)
    return t, mount["segment"], q_t, gyr


def true_segment_orientations(session: Session) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(time_s, R_T,upperarm, R_T,forearm)`` of the truth (true clock), from its R_G,segment and the sidecar's
    R_GT.
    """
    truth = session.recordings["truth"]
    q_tg = frames.quat_conjugate(np.array(truth.meta["limbkit"]["arm"]["q_global_trunk_wxyz"]))
    return (
        truth.time,
        frames.quat_multiply(q_tg, truth.vectors("upperarm", "ori")),
        frames.quat_multiply(q_tg, truth.vectors("forearm", "ori")),
    )


def devices_on(session: Session, segment: str) -> list[str]:
    """The tracking systems of ``session`` mounted on ``segment`` (by the truth's sidecar), in recording order."""
    mounts = session.recordings["truth"].meta["limbkit"]["mounts"]
    return [name for name in session.recordings if name in mounts and mounts[name]["segment"] == segment]


def shoulder_elevation_deg(q_t_upperarm) -> np.ndarray:
    """Shoulder elevation (deg) from R_T,upperarm (ISB, :func:`limbkit.kinematics.shoulder_angles`)."""
    return np.degrees(kinematics.shoulder_angles(q_t_upperarm).elevation_rad)


def upper_arm_elevation_trials(
    raw: Path | str,
    subject: str,
    task: str,
    runs,
    calibrated: Path | str,
    rest_s: tuple[float, float],
    *,
    seed: int = 0,
) -> tuple[dict[tuple[str, int], tuple[np.ndarray, np.ndarray]], str]:
    """``({(device type, run): (time from motion onset s, shoulder elevation deg)}, source)`` of every upper-arm
    device in each run of ``task``, cut to its movement: from the motion onset to the offset of its gyro
    (:func:`limbkit.sync.motion_bounds`). ``source`` is the :func:`arm_session` label of the last run.
    """
    trials, source = {}, ""
    for run in runs:
        session, source = arm_session(raw, subject, task, run, seed=seed)
        for tracksys in devices_on(session, "upperarm"):
            t, _, q_t, gyr = segment_orientation(session, tracksys, calibrated, rest_s)
            device = session.recordings[tracksys].meta["limbkit"]["device"]
            bounds = sync.motion_bounds(gyr, session.recordings[tracksys].fs_hz, time_s=t)
            moving = slice(bounds.onset_index, (bounds.offset_index or len(t) - 1) + 1)
            trials[(device, run)] = (t[moving] - t[moving][0], shoulder_elevation_deg(q_t)[moving])
    return trials, source
