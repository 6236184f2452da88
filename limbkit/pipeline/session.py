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
   over the rest from the start of the grid to :data:`REFERENCE_MARGIN_S` before the earliest motion onset.
   Functional-movement alignment is not implemented.
6. **ISB joint angles** (:func:`limbkit.kinematics.shoulder_angles`, :func:`~limbkit.kinematics.elbow_angles`).
7. **Repetitions** of the main angle (:func:`limbkit.tasks.segment_repetitions`), range of motion per repetition
   (:func:`limbkit.kinematics.range_of_motion`) and SPARC of the angular speed of each repetition
   (:func:`limbkit.smoothness.sparc`).

Nothing here reads a truth recording (tracksys ``truth``): it is dropped before anything else.
"""

from __future__ import annotations

import re
import warnings
from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np

from limbkit import frames, kinematics, smoothness, sync, tasks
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
    "shoulder_elevation": ("shoulder", "elevation", "shoulder elevation (ISB Y-X-Y second angle, humerus relative "
                                                    "to thorax; 0 arm hanging, positive up)"),
    "shoulder_plane": ("shoulder", "plane", "shoulder plane of elevation (ISB Y-X-Y first angle; 0 abduction in the "
                                            "frontal plane, 90 deg forward flexion; 0 where the elevation is 0)"),
    "shoulder_rotation": ("shoulder", "rotation", "shoulder axial rotation (ISB Y-X-Y third angle; positive internal "
                                                  "rotation)"),
    "elbow_flexion": ("elbow", "flexion", "elbow flexion (ISB Z-X-Y first angle, forearm relative to humerus; 0 "
                                          "extended, positive in flexion)"),
    "elbow_carrying": ("elbow", "carrying", "elbow carrying angle (ISB Z-X-Y second angle, about the floating "
                                            "axis)"),
    "elbow_pronation": ("elbow", "pronation", "forearm rotation (ISB Z-X-Y third angle; positive pronation)"),
}
"""The joint angles written, in file order."""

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
    values = recording.vectors(point, kind).astype(np.float64)
    if kind == "acc":
        if units in ("m/s^2", "m/s2", "m s-2"):
            return values
        if units == "g":
            return values * frames.GRAVITY_MPS2
    if kind == "gyr":
        if units == "rad/s":
            return values
        if units in ("deg/s", "°/s"):
            return np.radians(values)
    raise SessionError(f"{path}: channel {name} has units {units!r}, not SI ({'m/s^2' if kind == 'acc' else 'rad/s'}):"
                       f" the recording needs calibration (limbkit calibrate)")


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
    except sync.NoRestPhaseError as error:
        if not str(error).startswith("no motion after the rest phase"):
            return None, f"no rest of {REST_S} s at the start ({error})"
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
    fitted = sync.regular_time_base(time_s, breaks_s=breaks)
    jitter_ms = 1e3 * float(np.max(np.abs(fitted - time_s)))
    return fitted, (f"host receive times regularised to the device's steady clock (least-squares line over the "
                    f"sample index, {len(breaks)} gap event(s); largest correction {jitter_ms:.1f} ms)")


def orient_sensor(recording, path: str, estimator: str) -> list[Sensor]:
    """Every IMU of one recording, with its orientation ``R_GS`` by ``estimator``."""
    from limbkit.orientation import ESTIMATORS

    points = _imu_points(recording)
    if not points:
        raise SessionError(f"{path}: no tracked point with accelerometer and gyroscope channels "
                           f"(<point>_acc_x.. and <point>_gyr_x..)")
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
                raise SessionError(f"{path}: estimator 'onboard' needs the device's orientation channels "
                                   f"{point}_ori_w..z, which this recording does not have")
            q = frames.quat_normalize(recording.vectors(point, "ori").astype(np.float64))
            mag_note = "not used (the device's own orientation)"
        else:
            function = ESTIMATORS[estimator]
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")  # bridged samples are reported by the gap flag instead
                q = np.asarray(function(rates, acc, mag, fs_hz=fs), dtype=np.float64)
        out.append(Sensor(recording.tracksys, point, device_kind(recording), fs, time_s, q, gyr, acc, mag, mag_note,
                          onset_s=None if bounds is None else float(bounds.onset_s), rest_note=rest_note, time_note=time_note,
                          gyro_offset_radps=None if offset is None else [float(v) for v in offset]))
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
    if estimator != ONBOARD:
        from limbkit.orientation import ESTIMATORS

        if estimator not in ESTIMATORS:
            raise SessionError(f"unknown estimator {estimator!r}; known: {', '.join(sorted(ESTIMATORS))}, {ONBOARD}")
    sensors = orient_sensor(recording, name, estimator)
    if tracked_point is None:
        if len(sensors) > 1:
            raise SessionError(f"{name}: {len(sensors)} tracked points ({', '.join(s.point for s in sensors)}); "
                               f"name one with tracked_point=")
        return sensors[0].q_gs
    for sensor in sensors:
        if sensor.point == tracked_point:
            return sensor.q_gs
    raise SessionError(f"{name}: no tracked point {tracked_point!r} with accelerometer and gyroscope channels; it has "
                       f"{', '.join(s.point for s in sensors)}")


def _grid(sensors: list[Sensor]) -> tuple[np.ndarray, float]:
    fs = max(s.fs_hz for s in sensors)
    start = max(float(s.time_s[0]) for s in sensors)
    stop = min(float(s.time_s[-1]) for s in sensors)
    if stop <= start:
        raise SessionError("the sensors' recordings do not overlap in time: "
                           + ", ".join(f"{s.tracksys} {s.time_s[0]:.2f}-{s.time_s[-1]:.2f} s" for s in sensors))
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
    for name, values in (vars(result).items() if not isinstance(result, np.ndarray) else [("q", result)]):
        values = np.asarray(values, dtype=float)
        full = np.full((n,) + values.shape[1:], np.nan)
        full[ok] = values
        out[name] = full
    return out


def build_chain(label: str, device: str, members: dict, notes: list) -> Chain:
    """Alignment and joint angles of one arm; ``members`` maps segment -> Sensor (with placements)."""
    sensors = list(members.values())
    sides = {s.placement.side for s in sensors}
    if len(sides) > 1:
        raise SessionError(f"sensors {[s.tracksys for s in sensors]} are placed on both sides {sorted(sides)}")
    side = sides.pop()
    no_rest = [s.tracksys for s in sensors if s.onset_s is None]
    if no_rest:
        raise SessionError(f"no reference pose: {', '.join(no_rest)} is not still for the first {REST_S} s "
                           f"(arm hanging, elbow extended, thumb forward, before the movement)")
    grid, fs = _grid(sensors)
    q_grid = {segment: _on_grid(sensor, grid) for segment, sensor in members.items()}
    stop = min(s.onset_s for s in sensors) - REFERENCE_MARGIN_S
    window = (grid <= stop) & np.all([np.all(np.isfinite(q), axis=1) for q in q_grid.values()], axis=0)
    duration = window.sum() / fs
    if duration < MIN_REFERENCE_S:
        raise SessionError(f"reference pose of {duration:.2f} s before the first motion onset ({stop + REFERENCE_MARGIN_S:.2f} s) "
                           f"is shorter than {MIN_REFERENCE_S} s")
    reference = (float(grid[window][0]), float(grid[window][-1]))
    alignment = kinematics.reference_pose_alignment(
        {segment: q[window] for segment, q in q_grid.items()},
        {segment: members[segment].placement.q_segment_sensor for segment in members}, mode="pose")
    n = len(grid)
    q_t = {}
    for segment, q in q_grid.items():
        q_t[segment] = _finite_apply(lambda rows, s=segment: kinematics.segment_orientations(
            rows, alignment.q_sensor_segment[s], alignment.q_gt), n, q)["q"]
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
    return Chain(label, device, {seg: s.tracksys for seg, s in members.items()}, side, grid, fs, q_t, angles,
                 alignment, reference, notes=notes)


def main_angle_of(task: str, angles: dict) -> str | None:
    """The angle a task is about: elbow tasks -> elbow flexion; otherwise shoulder elevation when there is one;
    else the angle with the largest range."""
    if not angles:
        return None
    if "elbow" in task.lower() and "elbow_flexion" in angles:
        return "elbow_flexion"
    if "shoulder_elevation" in angles:
        if "elbow_flexion" in angles and "elbow" not in task.lower() and not re.search(
                r"abduct|flex|elev|shoulder|reach", task, re.IGNORECASE):
            spans = {k: np.nanpercentile(angles[k], 99) - np.nanpercentile(angles[k], 1)
                     for k in ("shoulder_elevation", "elbow_flexion")}
            return max(spans, key=spans.get)
        return "shoulder_elevation"
    return next(iter(angles))


def repetitions_of(chain: Chain, task: str) -> None:
    """Repetitions of the chain's main angle, with the range of motion of every angle and SPARC per repetition.

    Plane of elevation and axial rotation count only where the elevation is at least
    :data:`PLANE_MIN_ELEVATION_DEG`. A repetition is a peak rising above the middle of the angle's range (1st-99th percentile) by a prominence of
    at least 30 % of that range (and 5 deg): a choice that finds one peak per cycle in the twin's tasks.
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
    found = tasks.segment_repetitions(angle_deg[finite], min_peak_deg=float(low + 0.5 * span),
                                      min_prominence_deg=max(0.3 * span, 5.0))
    if not len(found):
        chain.notes.append(f"{name}: no repetition found")
        return
    bounds = [(int(finite[a]), int(finite[b]) + 1) for a, b in zip(found.start_index, found.end_index)]
    series = dict(chain.angles_rad)
    if "shoulder_elevation" in series:
        # Plane of elevation and axial rotation are not separable near zero elevation: their range of motion
        # counts only the samples where the arm is raised.
        low_arm = series["shoulder_elevation"] < np.radians(PLANE_MIN_ELEVATION_DEG)
        for key in ("shoulder_plane", "shoulder_rotation"):
            series[key] = np.where(low_arm, np.nan, series[key])
    rom = {key: kinematics.range_of_motion(values, bounds) for key, values in series.items()
           if all(np.isfinite(values[a:b]).any() for a, b in bounds)}
    dt = 1.0 / chain.fs_hz
    for k, (a, b) in enumerate(bounds):
        part = chain.angles_rad[name][a:b]
        speed = np.abs(np.gradient(np.degrees(part), dt)) if b - a > 2 else np.array([])
        good = np.isfinite(speed)
        value = float(smoothness.sparc(speed[good], chain.fs_hz)) if good.sum() >= 8 and speed[good].max() > 0 else None
        row = {"repetition": k + 1, "start_s": float(chain.time_s[a]), "end_s": float(chain.time_s[b - 1]),
               "peak_s": float(chain.time_s[rom[name].peak_index[k]]), "angle": name, "sparc": value}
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
            skipped.append((s.tracksys, f"placed on the {s.placement.segment}: only upper-arm and forearm sensors "
                                        f"enter the joint angles so far"))
    kinds: dict[str, list[Sensor]] = {}
    for s in usable:
        kinds.setdefault(s.device, []).append(s)
    complete = [k for k, members in kinds.items() if {m.placement.segment for m in members} >= {"upperarm", "forearm"}]
    groups = ([(f"{k}joints", k, kinds[k], []) for k in sorted(complete)] if complete else
              [("joints", "+".join(sorted(kinds)), usable,
                ["sensors of different device kinds combined on the recording's common time base"]
                if len(kinds) > 1 else [])] if usable else [])
    if complete:
        for k in sorted(set(kinds) - set(complete)):
            for s in kinds[k]:
                skipped.append((s.tracksys, f"no {'forearm' if s.placement.segment == 'upperarm' else 'upper-arm'} "
                                            f"sensor of kind {k} to pair with (other kinds run on other clocks)"))
    out = []
    for label, kind, members, notes in groups:
        by_segment: dict[str, list[Sensor]] = {}
        for s in members:
            by_segment.setdefault(s.placement.segment, []).append(s)
        doubles = {seg: [m.tracksys for m in ms] for seg, ms in by_segment.items() if len(ms) > 1}
        if doubles:
            for seg, names in doubles.items():
                skipped.append((label, f"several sensors on the {seg} ({', '.join(names)}); give one placement per "
                                       f"segment with --placement"))
            continue
        if "upperarm" not in by_segment:
            skipped.append((label, "no upper-arm sensor: the shoulder and elbow angles need one"))
            continue
        out.append((label, kind, {seg: ms[0] for seg, ms in by_segment.items()}, notes))
    return out


def process_session(session, *, estimator: str = "limbkit", placements: dict | None = None,
                    paths: dict | None = None) -> SessionResult:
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

    Returns
    -------
    SessionResult
    """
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
            skipped.append((tracksys, "no placement (BIDS 'placement' column or limbkit.placement in motion.json); "
                                      "give one with --placement TRACKSYS=SEGMENT[,x=..][,z=..]"))
        sensors[tracksys] = sensor
    chains = []
    for label, kind, members, notes in _chains(list(sensors.values()), skipped):
        try:
            chain = build_chain(label, kind, members, notes)
        except SessionError as error:
            skipped.append((label, str(error)))
            continue
        repetitions_of(chain, session.task)
        chains.append(chain)
    return SessionResult(session.subject, session.session, session.task, session.run, session.acq_time, estimator,
                         sensors, chains, skipped, synthetic)
