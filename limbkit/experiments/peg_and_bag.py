"""The nine-hole peg and bean bag sessions (notebooks 06 and 07): two sensor systems, each an upper-arm and a
forearm unit, calibrated, put on one clock, filtered to orientations and turned into the wrist's path by a
two-segment arm model aligned from the hanging arm at the start; with the twin's truth sampled at each system's
own sample times to score them, and the report lines the notebooks print at each step.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from limbkit import frames, kinematics, sync
from limbkit.analysis import orientation_error
from limbkit.calibration import Calibration
from limbkit.calibration.dataset import apply_calibration, calibration_file_name, device_id_of
from limbkit.placement import Placement
from limbkit.recording import Recording
from limbkit.sim.arm import device_truth

SYSTEM_LABELS = {"truth": "truth", "mtx": "MTx", "psmove": "PS Move"}
"""How the reports name each system."""

REFERENCE_SYSTEM = "mtx"
"""The system whose upper-arm unit's clock the others are put on."""


def calibrated(recording: Recording, calibration_dir: Path | str) -> Recording:
    """SI units: a PS Move through its unit's calibration file in ``calibration_dir``; the MTx is factory-calibrated.

    Raises
    ------
    FileNotFoundError
        When the Move's unit has no calibration file there.
    """
    if recording.meta["limbkit"]["device"] != "psmove":
        return recording
    path = Path(calibration_dir) / calibration_file_name(device_id_of(recording.meta, recording.tracksys))
    if not path.is_file():
        raise FileNotFoundError(
            f"{path}: no calibration file for {recording.tracksys}; build the calibrations with "
            "`limbkit calibrate data/raw --out data/calibrated` (notebook 01)"
        )
    return apply_calibration(Calibration.load(path), recording)


def calibrated_devices(
    recordings: Mapping[str, Recording], systems: Mapping[str, tuple[str, str]], calibration_dir: Path | str
) -> dict[str, Recording]:
    """Each unit of ``systems`` (system -> (upper-arm unit, forearm unit)) in SI units (:func:`calibrated`).

    Raises
    ------
    ValueError
        When the two units of one system are not on one clock (the MTx share an Xbus Master, the Moves a host
        program).
    """
    devices = {t: calibrated(recordings[t], calibration_dir) for pair in systems.values() for t in pair}
    for system, (upper, fore) in systems.items():
        a, b = devices[upper], devices[fore]
        if not (a.fs_hz == b.fs_hz and np.array_equal(a.time[:10], b.time[:10])):
            raise ValueError(f"{system}: units not on one clock")
    return devices


def gyro(devices: Mapping[str, Recording], tracksys: str) -> np.ndarray:
    """The calibrated rates (rad/s) of one unit."""
    return devices[tracksys].vectors(tracksys, "gyr")


# ---------------------------------------------------------------------------------------------------------------
# One clock.
# ---------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SystemClocks:
    """The motion bounds of every unit (paper eq. 26) and the offset putting each system on the reference clock."""

    reference: str
    """The reference unit (the upper-arm unit of :data:`REFERENCE_SYSTEM`)."""
    bounds: dict[str, sync.MotionBounds]
    offset_s: dict[str, float]
    """Add to a system's clock to put it on the reference system's clock."""
    results: dict[str, sync.SyncResult]
    """Each other system's synchronisation against the reference unit."""


def synchronise_systems(devices: Mapping[str, Recording], systems: Mapping[str, tuple[str, str]]) -> SystemClocks:
    """Motion onsets refined by cross-correlating the upper-arm gyro norms (:func:`limbkit.sync.synchronise`)."""
    reference = systems[REFERENCE_SYSTEM][0]
    offset_s = {REFERENCE_SYSTEM: 0.0}
    bounds = {t: sync.motion_bounds(gyro(devices, t), devices[t].fs_hz, time_s=devices[t].time) for t in devices}
    results = {}
    for system, (upper, _fore) in systems.items():
        if system == REFERENCE_SYSTEM:
            continue
        results[system] = sync.synchronise(
            devices[reference].time,
            gyro(devices, reference),
            devices[upper].time,
            gyro(devices, upper),
            fs_a_hz=devices[reference].fs_hz,
            fs_b_hz=devices[upper].fs_hz,
        )
        offset_s[system] = results[system].offset_s
    return SystemClocks(reference, bounds, offset_s, results)


def synchronisation_report(
    clocks: SystemClocks, devices: Mapping[str, Recording], systems: Mapping[str, tuple[str, str]], truth=None
) -> str:
    """The offsets found, and with the twin's ``truth`` how far they and each unit's motion bounds are off."""
    lines = []
    for system, result in clocks.results.items():
        upper = systems[system][0]
        line = (
            f"{SYSTEM_LABELS[system]} -> {SYSTEM_LABELS[REFERENCE_SYSTEM]} clock: onsets alone "
            f"{1e3 * result.onset_offset_s:8.1f} ms, cross-correlation refinement {1e3 * result.refinement_s:+7.1f} "
            f"ms, final {1e3 * result.offset_s:8.1f} ms, residual {1e3 * result.residual_s:+.2f} ms "
            f"(r = {result.peak_correlation:.4f})"
        )
        if truth is not None:
            mounts = truth.meta["limbkit"]["mounts"]
            true_offset = mounts[upper]["clock_start_offset_s"] - mounts[clocks.reference]["clock_start_offset_s"]
            line += (
                f"\n   twin's true offset {1e3 * true_offset:8.1f} ms: onsets off by "
                f"{1e3 * (result.onset_offset_s - true_offset):+.1f} ms, final off by "
                f"{1e3 * (result.offset_s - true_offset):+.2f} ms"
            )
        lines.append(line)
    if truth is not None:
        moving = truth.events[truth.events.trial_type != "rest"]
        start_true, stop_true = moving.onset.min(), (moving.onset + moving.duration).max()
        lines.append(
            "\nOnset and offset by eq. 26 (window 0.1 s, threshold rest mean + 5 SD) against the twin's motion, "
            "in samples of each device"
        )
        for t, b in clocks.bounds.items():
            o = truth.meta["limbkit"]["mounts"][t]["clock_start_offset_s"]
            fs = devices[t].fs_hz
            lines.append(
                f"  {t:8s} onset {b.onset_index - (start_true - o) * fs:+6.1f}   offset "
                f"{b.offset_index - (stop_true - o) * fs:+6.1f}"
            )
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------------------------
# Orientations.
# ---------------------------------------------------------------------------------------------------------------


def device_orientations(
    devices: Mapping[str, Recording], clocks: SystemClocks, move_filter: Callable[..., np.ndarray]
) -> dict[str, np.ndarray]:
    """R_GS of every unit: the MTx's on-board filter; the Move's calibrated rates, the gyro offset of this
    power-up (from the rest before the task, eq. 20) removed, through ``move_filter(gyr, acc, mag, fs_hz=)``.
    """
    q_gs = {}
    for t, recording in devices.items():
        if recording.meta["limbkit"]["device"] == "mtx":
            q_gs[t] = recording.vectors(t, "ori")
            continue
        rates = gyro(devices, t) - clocks.bounds[t].bias
        q_gs[t] = move_filter(rates, recording.vectors(t, "acc"), recording.vectors(t, "mag"), fs_hz=recording.fs_hz)
    return q_gs


def orientation_error_report(q_gs: Mapping[str, np.ndarray], truth) -> str:
    """Each unit's orientation error against the twin's exact device orientation (deg)."""
    lines = ["Orientation error against the twin's exact device orientation (deg): mean / max"]
    for t in q_gs:
        error = orientation_error(q_gs[t], device_truth(truth, t)["q_gs"])
        total, incl, head = (np.degrees(e) for e in (error.total_rad, error.inclination_rad, error.heading_rad))
        lines.append(
            f"  {t:8s} total {total.mean():5.2f} / {total.max():5.2f}   inclination {incl.mean():5.2f}   "
            f"heading {head.mean():5.2f}"
        )
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------------------------
# The arm's joints in the trunk frame.
# ---------------------------------------------------------------------------------------------------------------


def nominal_mounting(x_towards: str, z_towards: str) -> np.ndarray:
    """R_segment,S of a sensor strapped on a right arm with its x axis and its z axis pointing the given ways."""
    return Placement("upperarm", x_towards, z_towards).q_segment_sensor


@dataclass(frozen=True)
class ArmPaths:
    """Each system's two-segment model and the joints it places, on the reference clock; ``"truth"`` too (the
    twin's joints at the reference system's samples) when the session has a truth.
    """

    models: dict[str, kinematics.TwoSegmentArm]
    wrist: dict[str, np.ndarray]
    """Wrist position (m) in the trunk frame, per system."""
    elbow: dict[str, np.ndarray]
    clock: dict[str, np.ndarray]
    """Sample times (s) on the reference clock, per system."""
    fs_hz: dict[str, float]
    rest_s: dict[str, float]
    """Duration of the hanging arm each system's alignment is taken from."""
    true_wrist: dict[str, np.ndarray]
    """The twin's wrist at each system's own true sample times (empty without a truth)."""
    report: str
    """The alignment of each system, and with a truth its errors."""


def true_position_at(truth, devices: Mapping[str, Recording], upper: str, n_samples: int, name: str) -> np.ndarray:
    """The twin's exact ``<name>_pos`` at the first ``n_samples`` samples of unit ``upper`` (its true sample
    times).
    """
    mount = truth.meta["limbkit"]["mounts"][upper]
    index = np.round((devices[upper].time[:n_samples] + mount["clock_start_offset_s"]) * truth.fs_hz)
    return truth.vectors(name, "pos")[index.astype(int)]


def arm_paths(
    devices: Mapping[str, Recording],
    q_gs: Mapping[str, np.ndarray],
    clocks: SystemClocks,
    systems: Mapping[str, tuple[str, str]],
    nominal_axes: Mapping[str, tuple[str, str]],
    *,
    upper_arm_m: float | None,
    forearm_m: float | None,
    reference_pose_margin_s: float,
    truth=None,
) -> ArmPaths:
    """Each system's two-segment arm (paper eq. 15-16), aligned from the hanging arm before the motion onset
    (ending ``reference_pose_margin_s`` earlier); segment lengths None: the twin's, from the truth's sidecar.

    Raises
    ------
    ValueError
        When the mounting in ``nominal_axes`` is not the one the twin was told to use.
    """
    if truth is not None:
        for t, axes in nominal_axes.items():
            planned = truth.meta["limbkit"]["mounts"][t]["q_segment_sensor_nominal_wxyz"]
            if not frames.angle_between_quats(nominal_mounting(*axes), planned) < 1e-6:
                raise ValueError(f"{t}: the nominal mounting {axes} is not the twin's")
    arm_geometry = truth.meta["limbkit"]["arm"] if truth is not None else {}
    upper_arm_m = upper_arm_m if upper_arm_m is not None else arm_geometry["upper_arm_m"]
    forearm_m = forearm_m if forearm_m is not None else arm_geometry["forearm_m"]

    models, wrist, elbow, clock, rest_s, lines = {}, {}, {}, {}, {}, []
    for system, (upper, fore) in systems.items():
        n = min(devices[upper].n_samples, devices[fore].n_samples)
        rest = devices[upper].time[:n] < clocks.bounds[upper].onset_s - reference_pose_margin_s
        model = kinematics.TwoSegmentArm.from_reference_pose(
            q_gs[upper][:n][rest],
            q_gs[fore][:n][rest],
            upper_arm_m=upper_arm_m,
            forearm_m=forearm_m,
            nominal_upperarm=nominal_mounting(*nominal_axes[upper]),
            nominal_forearm=nominal_mounting(*nominal_axes[fore]),
        )
        positions = model.positions(q_gs[upper][:n], q_gs[fore][:n])
        models[system], wrist[system], elbow[system] = model, positions.wrist_m, positions.elbow_m
        clock[system] = devices[upper].time[:n] + clocks.offset_s[system]
        rest_s[system] = rest.sum() / devices[upper].fs_hz
        a = model.alignment
        lines.append(
            f"{SYSTEM_LABELS[system]:8s} alignment from {rest_s[system]:.1f} s of hanging arm: segment-axis "
            f"correction upper arm {np.degrees(a.tilt_correction_rad['upperarm']):.2f} deg, forearm "
            f"{np.degrees(a.tilt_correction_rad['forearm']):.2f} deg; segments disagree on the trunk heading by "
            f"{np.degrees(a.heading_spread_rad):.2f} deg"
        )
        if truth is not None:
            heading_error = frames.angle_between_quats(a.q_gt, arm_geometry["q_global_trunk_wxyz"])
            lines.append(f"{'':8s} trunk heading off the twin's by {np.degrees(heading_error):.2f} deg")

    true_wrist = {}
    if truth is not None:
        for system, (upper, _fore) in systems.items():
            true_wrist[system] = true_position_at(truth, devices, upper, len(clock[system]), "wrist")
        reference_upper = systems[REFERENCE_SYSTEM][0]
        wrist["truth"] = true_wrist[REFERENCE_SYSTEM]
        elbow["truth"] = true_position_at(truth, devices, reference_upper, len(clock[REFERENCE_SYSTEM]), "elbow")
        clock["truth"] = clock[REFERENCE_SYSTEM]
        for system in systems:
            error = np.linalg.norm(wrist[system] - true_wrist[system], axis=1)
            lines.append(
                f"{SYSTEM_LABELS[system]:8s} wrist position error over the whole task: RMS "
                f"{100 * np.sqrt(np.mean(error**2)):.2f} cm, max {100 * error.max():.2f} cm"
            )
    fs_hz = {system: devices[systems[system][0]].fs_hz for system in systems} | {
        "truth": devices[clocks.reference].fs_hz
    }
    return ArmPaths(models, wrist, elbow, clock, fs_hz, rest_s, true_wrist, "\n".join(lines))
