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

Step 1 is :mod:`limbkit.pipeline.orientations`, steps 4-6 :mod:`limbkit.pipeline.chains`, steps 7-8
:mod:`limbkit.pipeline.repetitions`; this module groups the sensors into arms and runs the steps, and re-exports
the names of those modules.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from limbkit.pipeline.chains import (
    ALIGNMENTS,
    ANGLES,
    MIN_REFERENCE_S,
    REFERENCE_MARGIN_S,
    Chain,
    build_chain,
    shares_heading,
)
from limbkit.pipeline.errors import SessionError
from limbkit.pipeline.orientations import (
    GAP_EVENTS,
    ONBOARD,
    REST_S,
    Sensor,
    device_kind,
    estimate_orientation,
    orient_sensor,
    sample_times,
)
from limbkit.pipeline.repetitions import (
    PLANE_MIN_ELEVATION_DEG,
    TRANSFER_MIN_RATE_HZ,
    TRANSFER_TASKS,
    check_segment_lengths,
    main_angle_of,
    repetitions_of,
    transfers_of,
)
from limbkit.placement import PlacementError, placement_of

__all__ = [
    "ALIGNMENTS",
    "ANGLES",
    "CALIBRATION_TASKS",
    "GAP_EVENTS",
    "MIN_REFERENCE_S",
    "ONBOARD",
    "PLANE_MIN_ELEVATION_DEG",
    "REFERENCE_MARGIN_S",
    "REST_S",
    "TRANSFER_MIN_RATE_HZ",
    "TRANSFER_TASKS",
    "TRUTH",
    "Chain",
    "Sensor",
    "SessionError",
    "SessionResult",
    "build_chain",
    "check_segment_lengths",
    "device_kind",
    "estimate_orientation",
    "is_calibration_session",
    "main_angle_of",
    "orient_sensor",
    "process_session",
    "repetitions_of",
    "sample_times",
    "session_stem",
    "shares_heading",
    "transfers_of",
]

TRUTH = "truth"

CALIBRATION_TASKS = re.compile(r"^(sixpos|sixposition|magcal|calibration|turntable\w*)$", re.IGNORECASE)
_CALIBRATION_EVENTS = re.compile(r"^(pose_[xyz]_(up|down)|mag_[xyz]_(north|south)|turntable_.*)$")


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
        own = recording.info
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
