"""One arm: the placed sensors of a chain on a common time base, aligned to their segments, to ISB joint angles.

The alignment is the static reference pose at the start (``"pose"``), the elbow's flexion axis fitted from the
movement (``"functional"``), or the latter where the movement excites the axis (``"auto"``); see
:mod:`limbkit.pipeline.session`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from limbkit import frames, kinematics, sync
from limbkit.pipeline import quality
from limbkit.pipeline.errors import SessionError
from limbkit.pipeline.orientations import REST_S, Sensor

REFERENCE_MARGIN_S = 0.25
"""The reference pose ends this long before the earliest motion onset of a chain's sensors."""
MIN_REFERENCE_S = 0.75
"""A reference pose shorter than this (after the margin) is refused."""

ANGLES = {
    # name -> (tracked point, label, description)
    "shoulder_elevation": (
        "shoulder",
        "elevation",
        "shoulder elevation (ISB Y-X-Y second angle, humerus relative to thorax; 0 arm hanging, positive up)",
    ),
    "shoulder_plane": (
        "shoulder",
        "plane",
        "shoulder plane of elevation (ISB Y-X-Y first angle; 0 abduction in the "
        "frontal plane, 90 deg forward flexion; 0 where the elevation is 0)",
    ),
    "shoulder_rotation": (
        "shoulder",
        "rotation",
        "shoulder axial rotation (ISB Y-X-Y third angle; positive internal rotation)",
    ),
    "elbow_flexion": (
        "elbow",
        "flexion",
        "elbow flexion (ISB Z-X-Y first angle, forearm relative to humerus; 0 extended, positive in flexion)",
    ),
    "elbow_carrying": ("elbow", "carrying", "elbow carrying angle (ISB Z-X-Y second angle, about the floating axis)"),
    "elbow_pronation": ("elbow", "pronation", "forearm rotation (ISB Z-X-Y third angle; positive pronation)"),
}
"""The joint angles written, in file order."""

ALIGNMENTS = ("pose", "functional", "auto")
"""The sensor-to-segment alignment methods (see the module docstring)."""


@dataclass
class Chain:
    """The joint angles of one arm (one or two segment sensors on one time base)."""

    label: str
    device: str
    sensors: dict
    side: str
    time_s: np.ndarray
    fs_hz: float
    q_t: dict
    angles_rad: dict
    alignment: kinematics.SegmentAlignment
    reference_s: tuple
    main_angle: str | None = None
    repetitions: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    alignment_method: str = "pose"
    alignment_requested: str = "pose"
    hinge_fit: kinematics.HingeAxisFit | None = None
    alignment_note: str = ""
    transfers: list = field(default_factory=list)
    task_measures: dict = field(default_factory=dict)


def _grid(sensors: list[Sensor]) -> tuple[np.ndarray, float]:
    fs = max(s.fs_hz for s in sensors)
    start = max(float(s.time_s[0]) for s in sensors)
    stop = min(float(s.time_s[-1]) for s in sensors)
    if stop <= start:
        raise SessionError(
            "the sensors' recordings do not overlap in time: "
            + ", ".join(f"{s.tracksys} {s.time_s[0]:.2f}-{s.time_s[-1]:.2f} s" for s in sensors)
        )
    first = int(np.ceil(start * fs - 1e-9))
    last = int(np.floor(stop * fs + 1e-9))
    return np.arange(first, last + 1) / fs, fs


def _on_grid(sensor: Sensor, grid: np.ndarray) -> np.ndarray:
    q = sync.resample_quaternions(sensor.time_s, sensor.q_gs, grid)
    steps = np.diff(sensor.time_s)
    for k in np.flatnonzero(steps > quality.GAP_PERIODS / sensor.fs_hz):
        inside = (grid > sensor.time_s[k]) & (grid < sensor.time_s[k + 1])
        q[inside] = np.nan
    return q


def _finite_apply(function, n: int, *arrays):
    """``function(*rows)`` on the rows where every array is finite; NaN elsewhere."""
    ok = np.ones(n, dtype=bool)
    for a in arrays:
        ok &= np.all(np.isfinite(a), axis=1)
    result = function(*(a[ok] for a in arrays))
    out = {}
    for name, values in vars(result).items() if not isinstance(result, np.ndarray) else [("q", result)]:
        values = np.asarray(values, dtype=float)
        full = np.full((n,) + values.shape[1:], np.nan)
        full[ok] = values
        out[name] = full
    return out


def _rates_on_grid(sensor: Sensor, grid: np.ndarray, q_grid: np.ndarray) -> np.ndarray:
    """The sensor's angular rates (offset of this power-up removed) interpolated onto the grid; NaN where the
    orientation on the grid is (a time gap).
    """
    rates = sensor.gyr - (np.asarray(sensor.gyro_offset_radps) if sensor.gyro_offset_radps is not None else 0.0)
    out = np.column_stack([np.interp(grid, sensor.time_s, rates[:, j]) for j in range(3)])
    out[~np.all(np.isfinite(q_grid), axis=1)] = np.nan
    return out


def _functional(members: dict, grid, q_grid, window, name: str, alignment: str, notes: list):
    """The functional alignment of a chain, or ``(None, fit, note)`` when it is not used."""
    if not {"upperarm", "forearm"} <= set(members):
        reason = (
            f"{name}: functional alignment needs an upper-arm and a forearm sensor (the elbow's flexion axis); "
            f"this arm has only {', '.join(f'{s.tracksys} ({seg})' for seg, s in members.items())}"
        )
        if alignment == "functional":
            raise SessionError(reason)
        return None, None, reason + "; static reference pose used"
    up, fore = members["upperarm"], members["forearm"]
    q_ref_fore = kinematics.mean_orientation(q_grid["forearm"][window])
    long_fore = frames.rotate_to_global(frames.quat_conjugate(q_ref_fore), np.array([0.0, 0.0, 1.0]))
    fit = kinematics.flexion_axis_in_sensors(
        _rates_on_grid(up, grid, q_grid["upperarm"]),
        _rates_on_grid(fore, grid, q_grid["forearm"]),
        q_grid["upperarm"],
        q_grid["forearm"],
        forearm_axis_fore=long_fore,
        reference_index=int(np.flatnonzero(window)[-1]),
        require=False,
        name=f"{name} ({up.tracksys} upper arm, {fore.tracksys} forearm)",
    )
    if not fit.excited:
        reason = (
            f"{name} ({up.tracksys} upper arm, {fore.tracksys} forearm): the movement does not excite the elbow "
            f"flexion axis enough for the functional alignment: {fit.reason}"
        )
        if alignment == "functional":
            raise SessionError(reason)
        return None, fit, reason + "; static reference pose used"
    try:
        result = kinematics.functional_hinge_alignment(
            {segment: q_grid[segment][window] for segment in ("upperarm", "forearm")},
            fit,
            {segment: members[segment].placement.q_segment_sensor for segment in ("upperarm", "forearm")},
            shared_heading=shares_heading([up, fore]),
        )
    except kinematics.HingeAxisError as error:
        if alignment == "functional":
            raise SessionError(f"{name}: {error}") from None
        return None, fit, f"{name}: {error}; static reference pose used"
    return result, fit, f"flexion axis fitted: {fit.reason}"


def shares_heading(sensors) -> bool:
    """True when every sensor's heading refers to magnetic north (a calibrated magnetometer, or the device's own
    9D orientation); False when any is a 6D estimate, whose heading starts wherever its filter put it.
    """
    return all(s.magnetometer.startswith(("calibrated", "not used")) for s in sensors)


def build_chain(
    label: str, device: str, members: dict, notes: list, *, alignment: str = "pose", name: str | None = None
) -> Chain:
    """Alignment and joint angles of one arm; ``members`` maps segment -> Sensor (with placements).

    ``alignment`` is one of :data:`ALIGNMENTS`; ``name`` (the session) prefixes the messages.
    """
    if alignment not in ALIGNMENTS:
        raise SessionError(f"alignment must be one of {', '.join(ALIGNMENTS)}, got {alignment!r}")
    name = f"{name} {label}" if name else label
    sensors = list(members.values())
    sides = {s.placement.side for s in sensors}
    if len(sides) > 1:
        raise SessionError(f"sensors {[s.tracksys for s in sensors]} are placed on both sides {sorted(sides)}")
    side = sides.pop()
    no_rest = [s.tracksys for s in sensors if s.onset_s is None]
    if no_rest:
        raise SessionError(
            f"no reference pose: {', '.join(no_rest)} is not still for the first {REST_S} s "
            f"(arm hanging, elbow extended, thumb forward, before the movement)"
        )
    grid, fs = _grid(sensors)
    q_grid = {segment: _on_grid(sensor, grid) for segment, sensor in members.items()}
    stop = min(s.onset_s for s in sensors) - REFERENCE_MARGIN_S
    window = (grid <= stop) & np.all([np.all(np.isfinite(q), axis=1) for q in q_grid.values()], axis=0)
    duration = window.sum() / fs
    if duration < MIN_REFERENCE_S:
        raise SessionError(
            f"reference pose of {duration:.2f} s before the first motion onset ({stop + REFERENCE_MARGIN_S:.2f} s) "
            f"is shorter than {MIN_REFERENCE_S} s"
        )
    reference = (float(grid[window][0]), float(grid[window][-1]))
    requested, method, fit, alignment_note = alignment, "pose", None, ""
    functional = None
    if requested in ("functional", "auto"):
        functional, fit, alignment_note = _functional(members, grid, q_grid, window, name, requested, notes)
    if functional is not None:
        alignment, method = functional, "functional"
    else:
        alignment = kinematics.reference_pose_alignment(
            {segment: q[window] for segment, q in q_grid.items()},
            {segment: members[segment].placement.q_segment_sensor for segment in members},
            mode="pose",
            shared_heading=shares_heading(sensors),
        )
        if alignment_note:
            notes.append(alignment_note)
    n = len(grid)
    q_t = {}
    for segment, q in q_grid.items():
        q_t[segment] = _finite_apply(
            lambda rows, s=segment: kinematics.segment_orientations(
                rows, alignment.q_sensor_segment[s], alignment.trunk_of(s)
            ),
            n,
            q,
        )["q"]
    angles = {}
    if "upperarm" in q_t:
        q_up = q_t["upperarm"]
        shoulder = _finite_apply(lambda rows: kinematics.shoulder_angles(rows, side), n, q_up)
        angles["shoulder_elevation"] = shoulder["elevation_rad"]
        angles["shoulder_plane"] = shoulder["plane_of_elevation_rad"]
        angles["shoulder_rotation"] = shoulder["axial_rotation_rad"]
        if "forearm" in q_t:
            elbow = _finite_apply(lambda a, b: kinematics.elbow_angles(a, b, side), n, q_up, q_t["forearm"])
            angles["elbow_flexion"] = elbow["flexion_rad"]
            angles["elbow_carrying"] = elbow["carrying_angle_rad"]
            angles["elbow_pronation"] = elbow["pronation_rad"]
        else:
            notes.append("no forearm sensor: elbow angles left out")
    return Chain(
        label,
        device,
        {seg: s.tracksys for seg, s in members.items()},
        side,
        grid,
        fs,
        q_t,
        angles,
        alignment,
        reference,
        notes=notes,
        alignment_method=method,
        alignment_requested=requested,
        hinge_fit=fit,
        alignment_note=alignment_note,
    )
