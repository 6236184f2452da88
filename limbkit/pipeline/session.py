"""One recording session (same subject, session, task and run across tracking systems) to joint angles.

The steps, each one a call into the module that owns the algorithm:

1. **Orientation** of every sensor (:data:`limbkit.orientation.ESTIMATORS`, default ``"limbkit"``; the 6D form,
   ``mag=None``, when the magnetometer is missing or not calibrated). The rest at the start of the recording
   (:func:`limbkit.sync.motion_bounds`, at least 1 s still) gives the gyro offset of this power-up (paper eq. 20),
   removed before the filter; ``"onboard"`` uses a device's own orientation channels (the MTx's) instead.
2. **Placement** of each sensor (:func:`limbkit.placement.placement_of`, overridden by the caller's placements).
   Sensors without a placement are kept out of the joint angles, with the reason.
3. **Chains**: the placed sensors of one device kind (one clock: the twin's MTx share one Xbus Master, its Moves
   one host program) form one arm; when no kind has both an upper-arm and a forearm sensor, the placed sensors of
   all kinds form one arm on the recording's time base (``limbkit record`` stamps every device with one clock).
4. **Common time base** of a chain: the overlap of its sensors' times on a grid at the highest sensor rate;
   orientations are slerped onto it (:func:`limbkit.sync.resample_quaternions`); grid samples inside a sensor's
   time gap are left NaN (``n/a`` in the files).
5. **Alignment** from the static pose at the start (arm hanging, elbow extended, thumb forward):
   :func:`limbkit.kinematics.reference_pose_alignment` in mode ``"pose"`` with each placement's nominal mounting,
   over the rest from the start of the grid to :data:`REFERENCE_MARGIN_S` before the earliest motion onset
   (``alignment="pose"``, the default). ``alignment="functional"``: the segment long axes from gravity in that
   pose and the elbow's flexion axis from the session's flexion-extension movements
   (:func:`limbkit.kinematics.flexion_axis_in_sensors`, :func:`~limbkit.kinematics.functional_hinge_alignment`),
   so the sensors' strap rotation about their segments is measured, not taken from the placement; it needs an
   upper-arm and a forearm sensor and a movement that excites the axis, and refuses the arm otherwise.
   ``"auto"``: functional where the movement excites the axis, else the pose.
6. **ISB joint angles** (:func:`limbkit.kinematics.shoulder_angles`, :func:`~limbkit.kinematics.elbow_angles`).
7. **Repetitions** of the main angle (:func:`limbkit.tasks.segment_repetitions`), range of motion per repetition
   (:func:`limbkit.kinematics.range_of_motion`) and SPARC of the angular speed of each repetition
   (:func:`limbkit.smoothness.sparc`).
8. **Task measures** of the nine-hole peg and bean-bag tasks (task label containing ``peg`` or ``bag``), given the
   segment lengths: the wrist path by the two-segment model (:func:`limbkit.kinematics.two_segment_positions`),
   its transfers (:func:`limbkit.tasks.segment_transfers`) with movement time, SPARC and log dimensionless jerk.

Nothing here reads a truth recording (tracksys ``truth``): it is dropped before anything else.
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from limbkit import frames, kinematics, smoothness, sync, tasks
from limbkit.calibration import unit_factor
from limbkit.orientation import ESTIMATORS
from limbkit.pipeline import quality
from limbkit.placement import Placement, PlacementError, placement_of

TRUTH = "truth"
ONBOARD = "onboard"
"""Estimator name for a device's own orientation channels (``<point>_ori_w..z``, e.g. the MTx's on-board filter)."""

REST_S = 1.0
"""The still period that must open a recording for the gyro offset and the reference pose."""
REFERENCE_MARGIN_S = 0.25
"""The reference pose ends this long before the earliest motion onset of a chain's sensors."""
MIN_REFERENCE_S = 0.75
"""A reference pose shorter than this (after the margin) is refused."""

PLANE_MIN_ELEVATION_DEG = 20.0
"""Plane of elevation and axial rotation enter the range of motion only above this elevation (gimbal lock at 0)."""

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

TRANSFER_TASKS = re.compile(r"peg|bag", re.IGNORECASE)
"""Tasks whose wrist path is split into transfers (nine-hole peg, bean bag)."""
TRANSFER_MIN_RATE_HZ = 100.0
"""The wrist path is segmented on a time base of at least this rate (segment orientations slerped onto an integer
multiple of the chain's rate): at 30 Hz a sample is 33 ms, and the segmentation's boundary rules move each end of a
transfer by a sample."""

CALIBRATION_TASKS = re.compile(r"^(sixpos|sixposition|magcal|calibration|turntable\w*)$", re.IGNORECASE)
_CALIBRATION_EVENTS = re.compile(r"^(pose_[xyz]_(up|down)|mag_[xyz]_(north|south)|turntable_.*)$")


class SessionError(ValueError):
    """A session cannot be processed; the message names the file or field."""


@dataclass
class Sensor:
    """One sensor of a session after orientation."""

    tracksys: str
    point: str
    device: str
    fs_hz: float
    time_s: np.ndarray
    q_gs: np.ndarray
    gyr: np.ndarray
    acc: np.ndarray
    mag: np.ndarray | None
    magnetometer: str
    placement: Placement | None = None
    placement_source: str | None = None
    onset_s: float | None = None
    rest_note: str = ""
    time_note: str = "as recorded"
    gyro_offset_radps: list | None = None
    calibration: dict = field(default_factory=dict)
    flags: list = field(default_factory=list)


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


@dataclass
class SessionResult:
    """What :func:`process_session` found for one session."""

    subject: str
    session: str | None
    task: str
    run: int | None
    acq_time: str | None
    estimator: str
    sensors: dict
    chains: list
    skipped: list
    synthetic: dict


def session_stem(subject: str, task: str, session: str | None = None, run: int | None = None) -> str:
    """``sub-<s>[_ses-<x>]_task-<t>[_run-<n>]``: the name of a session's report."""
    parts = [f"sub-{subject}"] + ([f"ses-{session}"] if session else []) + [f"task-{task}"]
    return "_".join(parts + ([f"run-{run}"] if run is not None else []))


def is_calibration_session(session) -> bool:
    """A calibration protocol (six-position, magnetometer, turntable): by task name or by its events."""
    if CALIBRATION_TASKS.match(session.task):
        return True
    for name, recording in session.recordings.items():
        if name == TRUTH or not len(recording.events):
            continue
        if any(_CALIBRATION_EVENTS.match(str(t)) for t in recording.events["trial_type"]):
            return True
    return False


def device_kind(recording) -> str:
    """The device kind: ``meta["limbkit"]["device"]``, else the tracksys label without its trailing digits."""
    own = recording.meta.get("limbkit") or {}
    kind = str(own.get("device") or re.sub(r"\d+$", "", recording.tracksys) or recording.tracksys)
    return re.sub(r"[^0-9A-Za-z]", "", kind) or "sensor"


def _imu_points(recording) -> list[str]:
    kinds = {}
    for name in recording.samples.columns:
        parts = name.split("_")
        if len(parts) == 3:
            kinds.setdefault(parts[0], set()).add(parts[1])
    return [p for p in recording.tracked_points() if {"acc", "gyr"} <= kinds.get(p, set())]


def _vectors_si(recording, point: str, kind: str, path: str) -> np.ndarray:
    name = f"{point}_{kind}_x"
    units = recording.units_of(name)
    factor = unit_factor(kind, units)
    if factor is not None:
        return recording.vectors(point, kind).astype(np.float64) * factor
    raise SessionError(
        f"{path}: channel {name} has units {units!r}, not SI ({'m/s^2' if kind == 'acc' else 'rad/s'}):"
        f" the recording needs calibration (limbkit calibrate)"
    )


def _magnetometer(recording, point: str) -> tuple[np.ndarray | None, str]:
    name = f"{point}_mag_x"
    if name not in recording.samples.columns:
        return None, "absent: 6D (heading integrated from the gyro)"
    row = recording.channel(name)
    units = str(row["units"])
    raw = str(row.get("raw_units", "n/a")) if "raw_units" in recording.channels.columns else "n/a"
    if units in ("uT", "nT", "mT", "T", "a.u.") or (units == "n/a" and raw == "a.u."):
        return recording.vectors(point, "mag").astype(np.float64), f"calibrated ({units if units != 'n/a' else raw})"
    return None, f"not calibrated (units {units}, raw units {raw}): 6D (heading integrated from the gyro)"


def _rest(gyr, fs_hz, time_s):
    try:
        bounds = sync.motion_bounds(gyr, fs_hz, time_s=time_s, rest_s=REST_S)
    except sync.NoMotionError:
        # Still throughout (the upper arm while only the elbow works): all of it is the reference pose.
        still = SimpleNamespace(onset_s=float(time_s[-1]), bias=np.mean(np.asarray(gyr, dtype=float), axis=0))
        return still, "still throughout the recording (no motion onset): every sample is rest"
    except ValueError as error:
        return None, f"no rest of {REST_S} s at the start ({error})"
    return bounds, f"rest from the start to the motion onset at {bounds.onset_s:.2f} s"


GAP_EVENTS = ("samples_missed", "device_disconnected", "recording_interrupted")
"""Event types after which a recording's sample index restarts (:func:`limbkit.sync.regular_time_base`)."""


def sample_times(recording) -> tuple[np.ndarray, str]:
    """The times to analyse a recording on, and how they were made.

    Host receive times (``limbkit record``: ``limbkit.acquisition`` in the sidecar), or any time column that is
    not strictly increasing, become the device's steady clock (:func:`limbkit.sync.regular_time_base`, restarting
    after each gap event); other times are used as they are.
    """
    time_s = recording.time
    received = "acquisition" in (recording.meta.get("limbkit") or {})
    if not received and (len(time_s) < 2 or np.all(np.diff(time_s) > 0)):
        return time_s, "as recorded"
    events = recording.events
    breaks = []
    if events is not None and len(events) and "trial_type" in events.columns:
        breaks = [float(v) for v in events.loc[events["trial_type"].isin(GAP_EVENTS), "onset"]]
    # limbkit record counts the device's sequence numbers: every lost sample is an event, so a long step in the
    # receive times is a latency spike, not a gap. Times from elsewhere: a step of 10 periods is taken as a gap.
    fitted = sync.regular_time_base(time_s, breaks_s=breaks, max_step_periods=None if received else 10.0)
    jitter_ms = 1e3 * float(np.max(np.abs(fitted - time_s)))
    return fitted, (
        f"host receive times regularised to the device's steady clock (least-squares line over the "
        f"sample index, {len(breaks)} gap event(s); largest correction {jitter_ms:.1f} ms)"
    )


def orient_sensor(recording, path: str, estimator: str) -> list[Sensor]:
    """Every IMU of one recording, with its orientation ``R_GS`` by ``estimator``."""
    points = _imu_points(recording)
    if not points:
        raise SessionError(
            f"{path}: no tracked point with accelerometer and gyroscope channels (<point>_acc_x.. and <point>_gyr_x..)"
        )
    out = []
    time_s, time_note = sample_times(recording)
    fs = recording.fs_hz
    for point in points:
        gyr = _vectors_si(recording, point, "gyr", path)
        acc = _vectors_si(recording, point, "acc", path)
        mag, mag_note = _magnetometer(recording, point)
        bounds, rest_note = _rest(gyr, fs, time_s)
        offset = None
        rates = gyr
        if bounds is not None:
            offset = bounds.bias
            rates = gyr - offset
        if estimator == ONBOARD:
            if f"{point}_ori_w" not in recording.samples.columns:
                raise SessionError(
                    f"{path}: estimator 'onboard' needs the device's orientation channels "
                    f"{point}_ori_w..z, which this recording does not have"
                )
            q = frames.quat_normalize(recording.vectors(point, "ori").astype(np.float64))
            mag_note = "not used (the device's own orientation)"
        else:
            function = ESTIMATORS[estimator]
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # bridged samples are reported by the gap flag instead
                q = np.asarray(function(rates, acc, mag, fs_hz=fs), dtype=np.float64)
        out.append(
            Sensor(
                recording.tracksys,
                point,
                device_kind(recording),
                fs,
                time_s,
                q,
                gyr,
                acc,
                mag,
                mag_note,
                onset_s=None if bounds is None else float(bounds.onset_s),
                rest_note=rest_note,
                time_note=time_note,
                gyro_offset_radps=None if offset is None else [float(v) for v in offset],
            )
        )
    return out


def estimate_orientation(recording, estimator: str = "limbkit", *, tracked_point: str | None = None) -> np.ndarray:
    """The orientation ``R_GS`` (N, 4) of a calibrated recording's sensor, as ``limbkit process`` estimates it.

    The gyro offset of this power-up is taken from the rest before the first movement (at least 1 s, when there
    is one) and removed; the magnetometer is used only when it is calibrated (otherwise the 6D form: heading
    integrated from the gyro). ``estimator`` is a key of :data:`limbkit.orientation.ESTIMATORS` or ``"onboard"``
    (the device's own orientation channels, e.g. the MTx's). ``tracked_point`` picks one sensor of a recording
    that holds several.
    """
    name = recording.tracksys or "recording"
    if estimator != ONBOARD and estimator not in ESTIMATORS:
        raise SessionError(f"unknown estimator {estimator!r}; known: {', '.join(sorted(ESTIMATORS))}, {ONBOARD}")
    sensors = orient_sensor(recording, name, estimator)
    if tracked_point is None:
        if len(sensors) > 1:
            raise SessionError(
                f"{name}: {len(sensors)} tracked points ({', '.join(s.point for s in sensors)}); "
                f"name one with tracked_point="
            )
        return sensors[0].q_gs
    for sensor in sensors:
        if sensor.point == tracked_point:
            return sensor.q_gs
    raise SessionError(
        f"{name}: no tracked point {tracked_point!r} with accelerometer and gyroscope channels; it has "
        f"{', '.join(s.point for s in sensors)}"
    )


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


def check_segment_lengths(segment_lengths, where: str = "segment_lengths") -> dict | None:
    """``{"upperarm": m, "forearm": m}`` checked (positive, finite, both given), or None."""
    if segment_lengths is None:
        return None
    if not isinstance(segment_lengths, dict):
        raise SessionError(f"{where} must be a mapping {{'upperarm': m, 'forearm': m}}, got {segment_lengths!r}")
    unknown = sorted(set(segment_lengths) - {"upperarm", "forearm"})
    if unknown:
        raise SessionError(f"{where}: unknown segment(s) {unknown}; give 'upperarm' and 'forearm' in metres")
    out = {}
    for segment in ("upperarm", "forearm"):
        if segment not in segment_lengths:
            raise SessionError(f"{where}: no length for the {segment} (the wrist path needs both, in metres)")
        try:
            value = float(segment_lengths[segment])
        except (TypeError, ValueError):
            raise SessionError(
                f"{where}[{segment!r}]: {segment_lengths[segment]!r} is not a length in metres"
            ) from None
        if not (np.isfinite(value) and 0.05 <= value <= 1.0):
            raise SessionError(f"{where}[{segment!r}]: {value!r} m is not a plausible segment length (0.05-1 m)")
        out[segment] = value
    return out


def transfers_of(chain: Chain, task: str, segment_lengths: dict | None, source: str = "given") -> None:
    """Transfers of the wrist path of a nine-hole peg or bean-bag session (:data:`TRANSFER_TASKS`).

    The wrist by the two-segment model (:func:`limbkit.kinematics.two_segment_positions`, the shoulder fixed) on
    the chain's samples where both segments are finite, its transfers by :func:`limbkit.tasks.segment_transfers`
    (defaults: 5 Hz low-pass, threshold 10 % of the 99th-percentile speed), on a time base of at least
    :data:`TRANSFER_MIN_RATE_HZ`. Sets ``chain.transfers`` (one dict
    per transfer) and ``chain.task_measures`` (what was done, or what was left out and why).
    """
    if not TRANSFER_TASKS.search(task):
        return
    if not {"upperarm", "forearm"} <= set(chain.q_t):
        chain.task_measures = {"status": "left out", "reason": "the wrist path needs an upper-arm and a forearm sensor"}
        return
    if segment_lengths is None:
        chain.task_measures = {
            "status": "left out",
            "reason": "no segment lengths given (process(..., "
            "segment_lengths={'upperarm': m, 'forearm': m}), --upper-arm-m/--forearm-m, or "
            "participants.tsv columns upper_arm_m, forearm_m): the wrist path needs them",
        }
        return
    q_up, q_fore = chain.q_t["upperarm"], chain.q_t["forearm"]
    ok = np.all(np.isfinite(q_up), axis=1) & np.all(np.isfinite(q_fore), axis=1)
    if ok.sum() < 5 * chain.fs_hz:
        chain.task_measures = {"status": "left out", "reason": f"only {int(ok.sum())} samples with both segments"}
        return
    factor = int(np.ceil(TRANSFER_MIN_RATE_HZ / chain.fs_hz - 1e-9))
    fs = chain.fs_hz * factor
    known = chain.time_s[ok]
    grid = np.arange(int(np.ceil(known[0] * fs - 1e-9)), int(np.floor(known[-1] * fs + 1e-9)) + 1) / fs
    inside = np.ones(len(grid), dtype=bool)
    for k in np.flatnonzero(np.diff(known) > 1.5 / chain.fs_hz):  # no path across a sensor's gap
        inside &= ~((grid > known[k]) & (grid < known[k + 1]))
    grid = grid[inside]
    q_up, q_fore = (sync.resample_quaternions(known, q[ok], grid) for q in (q_up, q_fore))
    wrist = kinematics.two_segment_positions(
        q_up, q_fore, upper_arm_m=segment_lengths["upperarm"], forearm_m=segment_lengths["forearm"]
    ).wrist_m
    found = tasks.segment_transfers(wrist, fs)
    time_s = grid
    for k in range(len(found)):
        chain.transfers.append(
            {
                "transfer": k + 1,
                "start_s": float(time_s[found.start_index[k]]),
                "end_s": float(time_s[found.end_index[k]]),
                "movement_time_s": float(found.movement_time_s[k]),
                "distance_m": float(found.distance_m[k]),
                "path_length_m": float(found.path_length_m[k]),
                "peak_speed_m_s": float(found.peak_speed_m_s[k]),
                "sparc": float(found.sparc[k]),
                "log_dimensionless_jerk": float(found.log_dimensionless_jerk[k]),
            }
        )
    chain.task_measures = {
        "status": "computed",
        "transfers": len(found),
        "segment_lengths_m": dict(segment_lengths),
        "segment_lengths_source": source,
        "method": "wrist path by the two-segment model (limbkit.kinematics.two_segment_positions, shoulder fixed), "
        "transfers by limbkit.tasks.segment_transfers (5 Hz low-pass, threshold 10 % of the 99th-percentile "
        f"speed, {found.threshold_m_s:.4f} m/s) on a {fs:g} Hz time base"
        + (f" (segment orientations slerped from {chain.fs_hz:g} Hz)" if factor > 1 else ""),
        "samples_left_out": int((~ok).sum()),
    }


def main_angle_of(task: str, angles: dict) -> str | None:
    """The angle a task is about: elbow tasks -> elbow flexion; otherwise shoulder elevation when there is one;
    else the angle with the largest range.
    """
    if not angles:
        return None
    if "elbow" in task.lower() and "elbow_flexion" in angles:
        return "elbow_flexion"
    if "shoulder_elevation" in angles:
        if (
            "elbow_flexion" in angles
            and "elbow" not in task.lower()
            and not re.search(r"abduct|flex|elev|shoulder|reach", task, re.IGNORECASE)
        ):
            spans = {
                k: np.nanpercentile(angles[k], 99) - np.nanpercentile(angles[k], 1)
                for k in ("shoulder_elevation", "elbow_flexion")
            }
            return max(spans, key=spans.get)
        return "shoulder_elevation"
    return next(iter(angles))


def repetitions_of(chain: Chain, task: str) -> None:
    """Repetitions of the chain's main angle, with the range of motion of every angle and SPARC per repetition.

    Plane of elevation and axial rotation count only where the elevation is at least
    :data:`PLANE_MIN_ELEVATION_DEG`. A repetition is a peak rising above the middle of the angle's range
    (1st-99th percentile) by a prominence of at least 30 % of that range (and 5 deg): a choice that finds one peak
    per cycle in the twin's tasks.
    """
    name = main_angle_of(task, chain.angles_rad)
    chain.main_angle = name
    if name is None:
        return
    angle_deg = np.degrees(chain.angles_rad[name])
    finite = np.flatnonzero(np.isfinite(angle_deg))
    if len(finite) < 10:
        chain.notes.append(f"{name}: too few finite samples for repetitions")
        return
    low, high = np.percentile(angle_deg[finite], [1, 99])
    span = float(high - low)
    if span < 10.0:
        chain.notes.append(f"{name}: range {span:.1f} deg (1st-99th percentile) is below 10 deg; no repetitions")
        return
    found = tasks.segment_repetitions(
        angle_deg[finite], min_peak_deg=float(low + 0.5 * span), min_prominence_deg=max(0.3 * span, 5.0)
    )
    if not len(found):
        chain.notes.append(f"{name}: no repetition found")
        return
    bounds = [(int(finite[a]), int(finite[b]) + 1) for a, b in zip(found.start_index, found.end_index, strict=True)]
    series = dict(chain.angles_rad)
    if "shoulder_elevation" in series:
        # Plane of elevation and axial rotation are not separable near zero elevation: their range of motion
        # counts only the samples where the arm is raised.
        low_arm = series["shoulder_elevation"] < np.radians(PLANE_MIN_ELEVATION_DEG)
        for key in ("shoulder_plane", "shoulder_rotation"):
            series[key] = np.where(low_arm, np.nan, series[key])
    rom = {
        key: kinematics.range_of_motion(values, bounds)
        for key, values in series.items()
        if all(np.isfinite(values[a:b]).any() for a, b in bounds)
    }
    dt = 1.0 / chain.fs_hz
    for k, (a, b) in enumerate(bounds):
        part = chain.angles_rad[name][a:b]
        speed = np.abs(np.gradient(np.degrees(part), dt)) if b - a > 2 else np.array([])
        good = np.isfinite(speed)
        value = float(smoothness.sparc(speed[good], chain.fs_hz)) if good.sum() >= 8 and speed[good].max() > 0 else None
        row = {
            "repetition": k + 1,
            "start_s": float(chain.time_s[a]),
            "end_s": float(chain.time_s[b - 1]),
            "peak_s": float(chain.time_s[rom[name].peak_index[k]]),
            "angle": name,
            "sparc": value,
        }
        for key, result in rom.items():
            row[f"{key}_peak_deg"] = float(np.degrees(result.peak_rad[k]))
            row[f"{key}_arc_deg"] = float(np.degrees(result.arc_rad[k]))
        chain.repetitions.append(row)


def _chains(sensors: list[Sensor], skipped: list) -> list[tuple[str, str, dict, list]]:
    placed = [s for s in sensors if s.placement is not None]
    usable = []
    for s in placed:
        if s.placement.segment in ("upperarm", "forearm"):
            usable.append(s)
        else:
            skipped.append(
                (
                    s.tracksys,
                    f"placed on the {s.placement.segment}: only upper-arm and forearm sensors "
                    f"enter the joint angles so far",
                )
            )
    kinds: dict[str, list[Sensor]] = {}
    for s in usable:
        kinds.setdefault(s.device, []).append(s)
    complete = [k for k, members in kinds.items() if {m.placement.segment for m in members} >= {"upperarm", "forearm"}]
    groups = (
        [(f"{k}joints", k, kinds[k], []) for k in sorted(complete)]
        if complete
        else [
            (
                "joints",
                "+".join(sorted(kinds)),
                usable,
                ["sensors of different device kinds combined on the recording's common time base"]
                if len(kinds) > 1
                else [],
            )
        ]
        if usable
        else []
    )
    if complete:
        for k in sorted(set(kinds) - set(complete)):
            for s in kinds[k]:
                skipped.append(
                    (
                        s.tracksys,
                        f"no {'forearm' if s.placement.segment == 'upperarm' else 'upper-arm'} "
                        f"sensor of kind {k} to pair with (other kinds run on other clocks)",
                    )
                )
    out = []
    for label, kind, members, notes in groups:
        by_segment: dict[str, list[Sensor]] = {}
        for s in members:
            by_segment.setdefault(s.placement.segment, []).append(s)
        doubles = {seg: [m.tracksys for m in ms] for seg, ms in by_segment.items() if len(ms) > 1}
        if doubles:
            for seg, names in doubles.items():
                skipped.append(
                    (
                        label,
                        f"several sensors on the {seg} ({', '.join(names)}); give one placement per "
                        f"segment with --placement",
                    )
                )
            continue
        if "upperarm" not in by_segment:
            skipped.append((label, "no upper-arm sensor: the shoulder and elbow angles need one"))
            continue
        out.append((label, kind, {seg: ms[0] for seg, ms in by_segment.items()}, notes))
    return out


def process_session(
    session,
    *,
    estimator: str = "limbkit",
    placements: dict | None = None,
    paths: dict | None = None,
    alignment: str = "pose",
    segment_lengths: dict | None = None,
    segment_lengths_source: str = "given",
) -> SessionResult:
    """Orientation, alignment, joint angles and repetitions of one :class:`~limbkit.recording.Session`.

    Parameters
    ----------
    session : Session
        Calibrated recordings (SI units); a ``truth`` recording is ignored.
    estimator : str
        A key of :data:`limbkit.orientation.ESTIMATORS`, or ``"onboard"``.
    placements : dict, optional
        ``tracksys -> Placement`` overriding what the recordings say.
    paths : dict, optional
        ``tracksys -> file name`` used in messages.
    alignment : {"pose", "functional", "auto"}
        Sensor-to-segment alignment (see the module docstring); ``"functional"`` leaves out (with the reason) an
        arm whose movement does not excite the elbow's flexion axis.
    segment_lengths : dict, optional
        ``{"upperarm": m, "forearm": m}``: with them, the transfers of peg and bag tasks (:func:`transfers_of`).
    segment_lengths_source : str
        Where the lengths came from (written in the derivative).

    Returns
    -------
    SessionResult
    """
    if alignment not in ALIGNMENTS:
        raise SessionError(f"alignment must be one of {', '.join(ALIGNMENTS)}, got {alignment!r}")
    segment_lengths = check_segment_lengths(segment_lengths)
    placements = dict(placements or {})
    paths = dict(paths or {})
    sensors: dict[str, Sensor] = {}
    skipped: list[tuple[str, str]] = []
    synthetic = {}
    for tracksys, recording in sorted(session.recordings.items()):
        if tracksys == TRUTH:
            continue
        path = paths.get(tracksys, tracksys)
        own = recording.meta.get("limbkit") or {}
        if own.get("synthetic"):
            synthetic = {k: own[k] for k in ("generator", "generator_version", "seed") if k in own}
        found = orient_sensor(recording, path, estimator)
        if len(found) > 1:
            for s in found:
                sensors[f"{tracksys}:{s.point}"] = s
            skipped.append((tracksys, f"{len(found)} tracked points in one recording: a placement names one sensor"))
            continue
        sensor = found[0]
        if tracksys in placements:
            sensor.placement, sensor.placement_source = placements[tracksys], "given"
        else:
            try:
                sensor.placement = placement_of(recording)
            except PlacementError as error:
                raise SessionError(f"{path}: {error}") from None
            sensor.placement_source = "recording" if sensor.placement is not None else None
        if sensor.placement is None:
            skipped.append(
                (
                    tracksys,
                    "no placement (BIDS 'placement' column or limbkit.placement in motion.json); "
                    "give one with --placement TRACKSYS=SEGMENT[,x=..][,z=..]",
                )
            )
        sensors[tracksys] = sensor
    chains = []
    for label, kind, members, notes in _chains(list(sensors.values()), skipped):
        try:
            chain = build_chain(
                label,
                kind,
                members,
                notes,
                alignment=alignment,
                name=session_stem(session.subject, session.task, session.session, session.run),
            )
        except SessionError as error:
            skipped.append((label, str(error)))
            continue
        repetitions_of(chain, session.task)
        transfers_of(chain, session.task, segment_lengths, segment_lengths_source)
        chains.append(chain)
    return SessionResult(
        session.subject,
        session.session,
        session.task,
        session.run,
        session.acq_time,
        estimator,
        sensors,
        chains,
        skipped,
        synthetic,
    )
