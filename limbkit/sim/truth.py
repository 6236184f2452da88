"""The truth model: what a device's sensor frame experiences, given the body it is fixed to and its mounting.

Both kinds of session record the body's exact motion in their ``truth`` Recording (the rig of a bench protocol,
the segments of the arm) and, in its sidecar, every device's fixed mounting. One rigid-body model turns the two
into one device's truth (:func:`sensor_frame_truth`, the formulas of
:meth:`limbkit.sim.motion.Trajectory.at_point` applied to the recorded channels), and :func:`device_truth` reads
it for a device of either kind of session.
"""

from __future__ import annotations

import numpy as np

from limbkit import frames


def sensor_frame_truth(
    q_g_body,
    omega_body,
    q_body_sensor,
    *,
    alpha_body=None,
    specific_force_body=None,
    field_body=None,
    lever_arm_body_m=None,
) -> dict[str, np.ndarray]:
    """A sensor frame S fixed to a body B: ``q_GS = q_GB q_BS``, ``omega_S = R_BS^T omega_B``,
    ``f_S = R_BS^T (f_B + alpha_B x r + omega_B x (omega_B x r))``, ``m_S = R_BS^T m_B``.

    Parameters
    ----------
    q_g_body : (N, 4)
        ``R_GB``, scalar-first.
    omega_body : (N, 3) rad/s
        The body's rate relative to G, body axes.
    q_body_sensor : (4,)
        The fixed mounting ``R_BS``.
    alpha_body, specific_force_body, field_body : (N, 3), optional
        Angular acceleration, specific force at the body's origin and the field, body axes; with
        ``lever_arm_body_m`` (the sensor's origin in body axes, m) they give the sensor's ``acc_mps2`` and
        ``mag_ut``.

    Returns
    -------
    dict
        ``q_gs`` and ``gyr_rad_s``, and ``acc_mps2``, ``mag_ut`` when the body's force and field are given.
    """
    out = {
        "q_gs": frames.quat_multiply(q_g_body, q_body_sensor),
        "gyr_rad_s": frames.rotate_to_sensor(q_body_sensor, omega_body),
    }
    if specific_force_body is not None:
        r = np.asarray(lever_arm_body_m, float)
        w = omega_body
        f_point = specific_force_body + np.cross(alpha_body, r) + np.cross(w, np.cross(w, r))
        out["acc_mps2"] = frames.rotate_to_sensor(q_body_sensor, f_point)
        out["mag_ut"] = frames.rotate_to_sensor(q_body_sensor, field_body)
    return out


def device_truth(truth, tracksys: str, fs_hz: float | None = None) -> dict[str, np.ndarray]:
    """The exact truth of one device from a session's ``truth`` Recording.

    Parameters
    ----------
    truth : Recording
        The session's ``truth`` recording (a bench rig's or an arm's).
    tracksys : str
        Device label, a key of ``truth.meta["limbkit"]["mounts"]``.
    fs_hz : float, optional
        Bench sessions: keep only the samples at this rate (it must divide the truth rate); the device's own rate
        by default. Arm sessions take the device's own samples.

    Returns
    -------
    dict
        Bench: ``time_s`` (N,), ``q_gs`` (N, 4), ``gyr_rad_s`` (N, 3, relative to G, without the Earth's
        rotation), ``acc_mps2`` (N, 3, specific force), ``mag_ut`` (N, 3), all in the device's sensor frame.
        Arm: ``time_s`` (N,) on the device's clock, ``time_true_s`` (N,) on the true clock, ``q_gs`` and
        ``gyr_rad_s`` at the device's samples (soft-tissue wobble included).
    """
    mounts = truth.info["mounts"]
    if tracksys not in mounts:
        raise KeyError(f"truth has no mount '{tracksys}'; it has {sorted(mounts)}")
    mount = mounts[tracksys]
    if "segment" in mount:
        return _arm_device_truth(truth, tracksys, mount)
    rate = float(mount["sample_rate_hz"] if fs_hz is None else fs_hz)
    step = truth.fs_hz / rate
    if abs(step - round(step)) > 1e-9:
        raise ValueError(f"{rate} Hz does not divide the truth rate {truth.fs_hz} Hz")
    keep = slice(None, None, int(round(step)))
    sensor = sensor_frame_truth(
        truth.vectors("rig", "ori")[keep],
        truth.vectors("rig", "gyr")[keep],
        np.asarray(mount["q_rig_sensor_wxyz"], float),
        alpha_body=truth.vectors("rig", "angacc")[keep],
        specific_force_body=truth.vectors("rig", "acc")[keep],
        field_body=truth.vectors("rig", "mag")[keep],
        lever_arm_body_m=mount["lever_arm_rig_m"],
    )
    return {"time_s": truth.time[keep], **sensor}


def _arm_device_truth(truth, tracksys: str, mount: dict) -> dict[str, np.ndarray]:
    """A device on an arm segment at its own samples (its clock starts ``clock_start_offset_s`` late)."""
    step = truth.fs_hz / float(mount["sample_rate_hz"])
    first = mount["clock_start_offset_s"] * truth.fs_hz
    if abs(step - round(step)) > 1e-9 or abs(first - round(first)) > 1e-6:
        raise ValueError(f"{tracksys}: its samples are not on the truth grid of {truth.fs_hz} Hz")
    index = np.arange(int(round(first)), truth.n_samples, int(round(step)))
    if f"{tracksys}_ori_w" in truth.samples.columns:  # a wobbling device: its own frame is in the truth
        sensor = {"q_gs": truth.vectors(tracksys, "ori")[index], "gyr_rad_s": truth.vectors(tracksys, "gyr")[index]}
    else:
        sensor = sensor_frame_truth(
            truth.vectors(mount["segment"], "ori")[index],
            truth.vectors(mount["segment"], "gyr")[index],
            np.asarray(mount["q_segment_sensor_wxyz"], dtype=float),
        )
    return {
        "time_s": np.arange(len(index)) / float(mount["sample_rate_hz"]),
        "time_true_s": truth.time[index],
        **sensor,
    }
