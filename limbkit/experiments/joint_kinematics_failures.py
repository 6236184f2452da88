"""Where the 6D hinge path fails, measured on simulated chains (SIMULATED data).

Four cases, each run through :func:`limbkit.pipeline.joints.hinge_joint_from_imus` or its steps and scored against
the simulation's truth:

1. a hinge whose axis stays vertical (:func:`vertical_hinge_chain`): the hinge constraint then says nothing about
   the relative heading, which is the hinge angle itself, so only the gyroscopes' integration carries it;
2. soft tissue: each sensor wobbles on its segment (:func:`soft_tissue_study`);
3. too little motion for the axis fit (:func:`excitation_cases`);
4. the sign of an estimated axis without a reference direction (:func:`axis_sign_study`).
"""

from __future__ import annotations

import warnings
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.spatial.transform import Rotation

from limbkit import frames
from limbkit.experiments.joint_kinematics import angle_rms_rad, axis_error_rad, chain_zero_pose, hinge_study_row
from limbkit.kinematics import JointAxisWarning, estimate_hinge_axis
from limbkit.pipeline.joints import ZeroPose, hinge_joint_from_imus
from limbkit.sim import error_model, sensors
from limbkit.sim.joint_chain import JointChainRecording, simulate_hinge_chain

VERTICAL_START_ANGLE_RAD = 0.5
"""Hinge angle of the vertical chain's static start (rad): not straight, as in the twin's chains."""


@dataclass(frozen=True)
class VerticalHingeChain:
    """Two sensors on a hinge whose axis is the global vertical throughout (SIMULATED).

    Attributes
    ----------
    time_s : numpy.ndarray
        (N,) sample times, s.
    fs_hz : float
        Sample rate, Hz.
    gyr_rad_s, acc_mps2 : tuple of numpy.ndarray
        (N, 3) angular rate (rad/s) and specific force (m/s^2) of the proximal and the distal sensor, each in its
        own frame, with the device's residual turn-on bias and white noise.
    angle_true_rad : numpy.ndarray
        (N,) true hinge angle, rad.
    axes_sensor : tuple of numpy.ndarray
        (3,) the true hinge axis in each sensor's frame (global up seen from the sensor).
    static_samples : int
        Samples of the static start (its angle is :data:`VERTICAL_START_ANGLE_RAD`).
    """

    time_s: np.ndarray
    fs_hz: float
    gyr_rad_s: tuple[np.ndarray, np.ndarray]
    acc_mps2: tuple[np.ndarray, np.ndarray]
    angle_true_rad: np.ndarray
    axes_sensor: tuple[np.ndarray, np.ndarray]
    static_samples: int


def vertical_hinge_chain(
    seed: int, *, duration_s: float = 60.0, fs_hz: float = 100.0, device: str = "psmove", static_start_s: float = 3.0
) -> VerticalHingeChain:
    """Simulate a hinge turning about the global vertical (a forearm sliding on a table about a vertical elbow axis).

    The proximal segment turns only about the vertical (yaw up to about 35 deg), the distal segment about the same
    axis relative to it (the hinge angle sweeps about +-70 deg around the start). Each sensor is mounted in a random
    orientation drawn from the seed. The accelerometers read gravity only (the segments' own accelerations are left
    out: they would not change what is observable), the gyroscopes the segment's rate; both carry the device's
    residual turn-on bias (drawn per seed) and white noise (:mod:`limbkit.sim.error_model`).

    Parameters
    ----------
    seed : int
        Seed of the mounts, motion phases and sensor errors.
    duration_s, fs_hz : float
        Length (s) and sample rate (Hz).
    device : str
        Whose residual errors the sensors carry (``"psmove"`` or ``"mtx"``).
    static_start_s : float
        Duration of the static start, s.

    Returns
    -------
    VerticalHingeChain
    """
    if not (duration_s > static_start_s + 5.0 and fs_hz > 0 and static_start_s > 0):
        raise ValueError(
            f"duration_s must exceed static_start_s + 5 s and fs_hz, static_start_s be positive, got "
            f"duration_s={duration_s!r}, fs_hz={fs_hz!r}, static_start_s={static_start_s!r}"
        )
    rng = sensors.random_stream(seed, "joint_kinematics_failures", "vertical_hinge")
    n = round(duration_s * fs_hz)
    time_s = np.arange(n) / fs_hz
    moving = np.clip(time_s - static_start_s, 0.0, None)
    ramp = 1.0 - np.exp(-moving / 1.0)  # starts from rest without a step in rate
    phase_yaw, phase_hinge = rng.uniform(0.0, 2.0 * np.pi, 2)
    yaw = np.radians(35.0) * ramp * np.sin(2.0 * np.pi * 0.07 * moving + phase_yaw) * (moving > 0)
    yaw -= yaw[0]
    hinge_swing = np.radians(70.0) * ramp * np.sin(2.0 * np.pi * 0.25 * moving + phase_hinge)
    angle = VERTICAL_START_ANGLE_RAD + hinge_swing - hinge_swing[0]
    yaw_rate = np.gradient(yaw, 1.0 / fs_hz)
    angle_rate = np.gradient(angle, 1.0 / fs_hz)
    up = np.array([0.0, 0.0, 1.0])
    mounts = Rotation.random(2, random_state=rng)
    turn_on = error_model.parameter(device, "gyr", "turn_on_bias").value
    gyr, acc, axes = [], [], []
    for index, heading in enumerate((yaw, yaw + angle)):
        rate = (yaw_rate, yaw_rate + angle_rate)[index]
        segment = Rotation.from_rotvec(heading[:, None] * up[None, :])
        q_gs = segment * mounts[index]
        gyr_true = mounts[index].inv().apply(rate[:, None] * up[None, :])
        acc_true = q_gs.inv().apply(np.tile(up * frames.GRAVITY_MPS2, (n, 1)))
        bias = rng.standard_normal(3) * np.asarray(turn_on, dtype=float)
        gyr_noise = rng.standard_normal((n, 3)) * sensors.noise_sigma_per_sample(device, "gyr", fs_hz)
        acc_noise = rng.standard_normal((n, 3)) * sensors.noise_sigma_per_sample(device, "acc", fs_hz)
        gyr.append(gyr_true + bias + gyr_noise)
        acc.append(acc_true + acc_noise)
        axes.append(mounts[index].inv().apply(up))
    return VerticalHingeChain(
        time_s=time_s,
        fs_hz=float(fs_hz),
        gyr_rad_s=(gyr[0], gyr[1]),
        acc_mps2=(acc[0], acc[1]),
        angle_true_rad=angle,
        axes_sensor=(axes[0], axes[1]),
        static_samples=round(static_start_s * fs_hz),
    )


def vertical_axis_study(
    seeds: Iterable[int], *, durations_s: Iterable[float] = (60.0,), device: str = "psmove"
) -> pd.DataFrame:
    """The 6D hinge path on vertical-axis chains, with the true axes given (so only the heading is at stake).

    Parameters
    ----------
    seeds : iterable of int
        Seeds of :func:`vertical_hinge_chain`.
    durations_s : iterable of float
        Lengths of the runs, s: the relative heading is carried by the gyroscopes alone, so its error grows with
        time.
    device : str
        Error model of the sensors.

    Returns
    -------
    pandas.DataFrame
        One row per seed x duration: ``seed``, ``duration_s``, ``unobservable_fraction`` (share of samples where
        the constraint observes no heading),
        ``heading_std_final_deg`` and ``heading_std_max_deg`` (the heading offset's reported 1-sigma, deg),
        ``hinge_rms_deg`` and ``hinge_final_error_deg`` (against the truth, deg). SIMULATED.
    """
    rows = []
    for duration in durations_s:
        for seed in seeds:
            rows.append(_vertical_row(vertical_hinge_chain(seed, duration_s=float(duration), device=device), seed))
    return pd.DataFrame(rows)


def _vertical_row(chain: VerticalHingeChain, seed: int) -> dict:
    result = hinge_joint_from_imus(
        chain.gyr_rad_s[0],
        chain.acc_mps2[0],
        chain.gyr_rad_s[1],
        chain.acc_mps2[1],
        fs_hz=chain.fs_hz,
        zero_pose=ZeroPose(0, chain.static_samples, VERTICAL_START_ANGLE_RAD),
        axes=chain.axes_sensor,
        axis_sign_reference=chain.axes_sensor[0],
    )
    error = frames.wrap_angle(result.angle_rad - chain.angle_true_rad)
    std = np.asarray(result.heading.delta_std_rad, dtype=float)
    return {
        "seed": seed,
        "duration_s": float(chain.time_s[-1] + 1.0 / chain.fs_hz),
        "unobservable_fraction": float(result.heading.unobservable_fraction),
        "heading_std_final_deg": float(np.degrees(std[-1])),
        "heading_std_max_deg": float(np.degrees(np.nanmax(std))),
        "hinge_rms_deg": float(np.degrees(angle_rms_rad(result.angle_rad, chain.angle_true_rad))),
        "hinge_final_error_deg": float(np.degrees(error[-1])),
    }


def soft_tissue_study(
    seeds: Iterable[int],
    *,
    soft_tissue_deg: Iterable[float] = (0.0, 1.0, 2.0),
    hinge_axes: Iterable[str] = ("x", "y", "z"),
    device: str = "psmove",
    lost_sample_fraction: float = 0.01,
    axis_lowpass_hz: float | None = None,
) -> pd.DataFrame:
    """The 6D hinge path on twin chains whose sensors wobble on soft tissue (RMS angle per sensor, deg).

    ``axis_lowpass_hz`` is the path's gyro low-pass for the axis estimate (None: unfiltered; 4 Hz is
    :data:`limbkit.kinematics.SOFT_TISSUE_LOWPASS_HZ`).

    Returns
    -------
    pandas.DataFrame
        One row per seed x hinge axis x wobble: ``seed, hinge_axis, soft_tissue_deg, axis_lowpass_hz`` and the
        columns of :func:`limbkit.experiments.joint_kinematics.hinge_study_row` without baselines (deg). SIMULATED.
    """
    rows = []
    for wobble in soft_tissue_deg:
        for axis in hinge_axes:
            for seed in seeds:
                recording = simulate_hinge_chain(
                    seed,
                    hinge_axis=axis,
                    device=device,
                    soft_tissue_deg=float(wobble),
                    lost_sample_fraction=lost_sample_fraction,
                )
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", JointAxisWarning)  # excitation is reported in the row
                    row = hinge_study_row(recording, baselines=False, axis_lowpass_hz=axis_lowpass_hz)
                rows.append(
                    {
                        "seed": seed,
                        "hinge_axis": axis,
                        "soft_tissue_deg": float(wobble),
                        "axis_lowpass_hz": np.nan if axis_lowpass_hz is None else float(axis_lowpass_hz),
                        **row,
                    }
                )
    return pd.DataFrame(rows)


def _axis_fit_row(recording: JointChainRecording, stop: int | None = None) -> dict:
    gyr = [g[:stop] for g in recording.gyr_rad_s]
    acc = [a[:stop] for a in recording.acc_mps2]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", JointAxisWarning)
        estimate = estimate_hinge_axis(
            gyr[0], gyr[1], acc[0], acc[1], fs_hz=recording.fs_hz, sign_reference=recording.joint_axes_sensor[0]
        )
    messages = [str(w.message) for w in caught if issubclass(w.category, JointAxisWarning)]
    finite = bool(np.isfinite(estimate.axis_1).all())
    return {
        "samples": len(gyr[0]),
        "samples_used": estimate.samples_used,
        "excited": bool(estimate.excited),
        "warned": bool(messages),
        "axis_error_proximal_deg": np.degrees(axis_error_rad(estimate.axis_1, recording.joint_axes_sensor[0]))
        if finite
        else np.nan,
        "axis_std_proximal_deg": float(np.degrees(estimate.std_rad_1)),
        "reason": estimate.reason,
    }


def excitation_cases(seed: int = 0, *, hinge_axis: str = "x", device: str = "psmove") -> pd.DataFrame:
    """The axis fit with ordinary motion, with the hinge nearly still (2.3 deg of range), and with the chain still.

    Returns
    -------
    pandas.DataFrame
        One row per case (index ``case``): samples, samples used by the fit, ``excited``, whether a
        :class:`~limbkit.kinematics.JointAxisWarning` was issued, the proximal axis error and its reported 1-sigma
        (deg), and the fit's own reason. SIMULATED.
    """
    ordinary = simulate_hinge_chain(seed, hinge_axis=hinge_axis, device=device)
    small = simulate_hinge_chain(
        seed, hinge_axis=hinge_axis, device=device, angle_range_rad=(0.48, 0.52), start_angle_rad=0.5
    )
    still_stop = int(ordinary.phases["static_start"][1])
    rows = {
        "ordinary motion (180 deg of hinge range)": _axis_fit_row(ordinary),
        "hinge nearly still (2.3 deg of range), proximal segment moving": _axis_fit_row(small),
        "chain still (the 3 s static start only)": _axis_fit_row(ordinary, stop=still_stop),
    }
    return pd.DataFrame.from_dict(rows, orient="index").rename_axis("case")


def axis_sign_study(seeds: Iterable[int], *, hinge_axes: Iterable[str] = ("x", "y", "z"), device: str = "psmove"):
    """The estimated axis with and without a sign reference, and what its sign does to the hinge angle.

    Without a reference the fit puts a positive component on the axis's largest coordinate: the axis, hence the
    angle's sign, then depends on how the sensor happens to be strapped on.

    Returns
    -------
    pandas.DataFrame
        One row per seed x hinge axis: ``axis_error_without_reference_deg`` (0 or about 180 deg),
        ``axis_error_with_reference_deg``, ``angle_flipped`` (True when the angle without reference runs against
        the truth: correlation below 0). SIMULATED.
    """
    rows = []
    for axis in hinge_axes:
        for seed in seeds:
            recording = simulate_hinge_chain(seed, hinge_axis=axis, device=device)
            gyr, acc = recording.gyr_rad_s, recording.acc_mps2
            truth = recording.joint_axes_sensor[0]
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", JointAxisWarning)
                free = estimate_hinge_axis(gyr[0], gyr[1], acc[0], acc[1], fs_hz=recording.fs_hz)
                referred = estimate_hinge_axis(
                    gyr[0], gyr[1], acc[0], acc[1], fs_hz=recording.fs_hz, sign_reference=truth
                )
            result = hinge_joint_from_imus(
                gyr[0],
                acc[0],
                gyr[1],
                acc[1],
                fs_hz=recording.fs_hz,
                zero_pose=chain_zero_pose(recording),
                axes=(free.axis_1, free.axis_2),
            )
            angle, true_angle = result.angle_rad, recording.joint_angles_true_rad[:, 0]
            both = np.isfinite(angle) & np.isfinite(true_angle)
            correlation = float(np.corrcoef(angle[both], true_angle[both])[0, 1])
            rows.append(
                {
                    "seed": seed,
                    "hinge_axis": axis,
                    "axis_error_without_reference_deg": np.degrees(axis_error_rad(free.axis_1, truth)),
                    "axis_error_with_reference_deg": np.degrees(axis_error_rad(referred.axis_1, truth)),
                    "angle_flipped": correlation < 0.0,
                }
            )
    return pd.DataFrame(rows)
