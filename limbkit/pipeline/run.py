"""``limbkit process DIR --out OUT``: every session of a BIDS-motion dataset to joint angles and reports.

Layout of ``OUT`` (a BIDS derivative):

* ``sub-<s>/[ses-<x>/]motion/``: per session, the joint angles of each arm (``tracksys-<kind>joints``) and the
  orientation of each sensor (``tracksys-<label>``), see :mod:`limbkit.pipeline.derivative`; ``*_scans.tsv``;
* ``reports/<session>.html`` and ``reports/index.html`` (listed in ``.bidsignore``);
* ``derivatives/calibrated/``: the calibrated dataset (``limbkit calibrate``), written only when the input has
  recordings in raw device units; the BIDS validator does not descend into ``derivatives/``;
* ``.limbkit-process.json``: SHA-256 of every input and output of every session, so a rerun computes only the
  sessions whose inputs, options or outputs changed.

Sessions run in parallel over a local process pool (all cores by default), or on a Dask distributed cluster
when a scheduler address or a ``distributed.Client`` is given. Workers only compute: each returns the text of
the files of its session and this process writes them, so the results are the same file by file whichever way
the sessions ran (workers need the input dataset at the same path, e.g. a shared file system).
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

from tqdm import tqdm

from limbkit._io import outputs_intact, read_state, write_text_digest
from limbkit._version import __version__
from limbkit.calibration import Calibration, CalibrationError
from limbkit.calibration.unit import FACTORY_CALIBRATED
from limbkit.manifest import sha256_file
from limbkit.orientation import ESTIMATORS
from limbkit.orientation.limbkit_filter import LIMBKIT_DEFAULTS
from limbkit.pipeline import quality, repetitions
from limbkit.pipeline.calibrate import calibrate_dataset
from limbkit.pipeline.derivative import chain_recording, recording_texts, sensor_recording
from limbkit.pipeline.report import index_html, session_html
from limbkit.pipeline.session import (
    ALIGNMENTS,
    CALIBRATION_TASKS,
    ONBOARD,
    SessionError,
    device_kind,
    is_calibration_session,
    process_session,
    session_stem,
)
from limbkit.placement import Placement, PlacementError, parse_placement
from limbkit.recording import (
    RecordingFormatError,
    RecordingInfo,
    bids_stem,
    list_sessions,
    read_recording,
    read_session,
    write_dataset_description,
)

STATE_FILE = ".limbkit-process.json"
STATE_VERSION = 1
CALIBRATED_FOLDER = "derivatives/calibrated"
REPORTS_FOLDER = "reports"
DERIVATIVE_NAME = "limbkit processed recordings"


class PipelineError(ValueError):
    """The dataset, an option or a session cannot be processed; the message names the file or field."""


@dataclass
class ProcessReport:
    """What :func:`process` did.

    Attributes
    ----------
    out : Path
    calibrated : Path or None
        Where the raw recordings were calibrated to (None when the input was calibrated already).
    processed, unchanged : list of str
        Sessions (``sub-.._task-..[_run-..]``) computed now / unchanged since the previous run.
    skipped : dict
        Session -> why it was not processed (a calibration protocol, only a truth recording).
    failed : dict
        Session -> the error (naming the file and what is wrong).
    left_out : dict
        Session -> list of ``"what: why"`` left out of its joint angles (sensors without placement ...).
    executor : str
        How the sessions ran.
    """

    out: Path
    calibrated: Path | None = None
    processed: list = field(default_factory=list)
    unchanged: list = field(default_factory=list)
    skipped: dict = field(default_factory=dict)
    failed: dict = field(default_factory=dict)
    left_out: dict = field(default_factory=dict)
    executor: str = ""

    @property
    def ok(self) -> bool:
        """True when no session failed."""
        return not self.failed

    def format(self) -> str:
        """The report as text, one line per session skipped, left out or failed."""
        lines = [
            f"{self.out}: {len(self.processed)} session(s) processed, {len(self.unchanged)} unchanged, "
            f"{len(self.skipped)} skipped, {len(self.failed)} failed ({self.executor})"
        ]
        if self.calibrated is not None:
            lines.append(f"  raw recordings calibrated into {self.calibrated}")
        for stem, reason in self.skipped.items():
            lines.append(f"  skipped {stem}: {reason}")
        for stem, items in self.left_out.items():
            for item in items:
                lines.append(f"  {stem}: left out {item}")
        for stem, error in self.failed.items():
            lines.append(f"  FAILED {stem}: {error}")
        return "\n".join(lines)


# ----------------------------------------------------------------------------------------------------------------
# Inputs
# ----------------------------------------------------------------------------------------------------------------


def check_estimator(name: str) -> str:
    """``name`` when it is a key of :data:`limbkit.orientation.ESTIMATORS` or ``"onboard"``."""
    if name != ONBOARD and name not in ESTIMATORS:
        raise PipelineError(f"unknown estimator {name!r}; known: {', '.join(list(ESTIMATORS) + [ONBOARD])}")
    return name


def check_placements(placements: Mapping | None) -> dict[str, str]:
    """``tracksys -> placement text``, each checked (:func:`limbkit.placement.parse_placement`)."""
    out = {}
    for tracksys, value in (placements or {}).items():
        if tracksys == "truth":
            raise PipelineError("placement for 'truth': the truth recording is never used for joint angles")
        if isinstance(value, Placement):
            out[str(tracksys)] = value.text()
            continue
        try:
            parse_placement(str(value))
        except PlacementError as error:
            raise PipelineError(f"placement for {tracksys}: {error}") from None
        out[str(tracksys)] = str(value)
    return out


def _channels_table(path: Path) -> list[dict]:
    lines = path.read_text(encoding="utf-8").splitlines()
    if not lines:
        raise PipelineError(f"{path}: empty channels table")
    header = lines[0].split("\t")
    return [dict(zip(header, line.split("\t"), strict=False)) for line in lines[1:] if line]


def needs_calibration(channels_path: Path) -> bool:
    """True when an accelerometer or gyroscope channel has no physical unit (raw device counts)."""
    for row in _channels_table(channels_path):
        if "type" not in row or "units" not in row:
            raise PipelineError(f"{channels_path}: channels table lacks the BIDS 'type' or 'units' column")
        if row["type"] in ("ACCEL", "GYRO") and row["units"] == "n/a":
            return True
    return False


def _motion_files(root: Path) -> list[Path]:
    return sorted(list(root.glob("sub-*/motion/*_motion.tsv")) + list(root.glob("sub-*/ses-*/motion/*_motion.tsv")))


def _session_files(root: Path, key) -> list[Path]:
    subject, ses, task, run = key
    folder = root / f"sub-{subject}" / (f"ses-{ses}" if ses else "") / "motion"
    prefix = bids_stem(subject, task, "X", ses, run).split("_tracksys-")[0] + "_tracksys-"
    suffix = f"_run-{run}" if run is not None else ""
    files = []
    for path in sorted(folder.glob(prefix + "*")):
        tracksys_part = path.name[len(prefix) :]
        label, _, rest = tracksys_part.partition("_")
        if f"_{rest}".startswith(suffix + "_") if suffix else not rest.startswith("run-"):
            files.append(path)
    return files


def _calibration_files(source: Path, files: list[Path]) -> list[Path]:
    found = []
    for path in files:
        if path.name.endswith("_motion.json"):
            own = RecordingInfo(json.loads(path.read_text(encoding="utf-8")))
            if own.get("calibration_file") and (source / own["calibration_file"]).is_file():
                found.append(source / own["calibration_file"])
    return found


# ----------------------------------------------------------------------------------------------------------------
# One session (runs in a worker)
# ----------------------------------------------------------------------------------------------------------------


def _calibration_info(source: Path, recording) -> dict:
    own = recording.info
    info = {"calibration_id": own.get("calibration_id"), "calibration_file": own.get("calibration_file")}
    if own.get("calibration_file"):
        path = source / own["calibration_file"]
        try:  # loaded, not just parsed: an edited or damaged calibration file is refused here too
            calibration = Calibration.load(path)
        except (OSError, CalibrationError) as error:
            raise PipelineError(
                f"{path}: calibration file named by {recording.tracksys}'s motion.json "
                f"(limbkit.calibration_file) cannot be used: {error}"
            ) from None
        info.update(
            calibration_date=calibration.date,
            calibration_method=calibration.method,
            calibration_source=f"calibration {own.get('calibration_id') or calibration.calibration_id} "
            f"({calibration.method})",
        )
    elif own.get("device") in FACTORY_CALIBRATED or recording.meta.get("Manufacturer") == "Xsens":
        info["calibration_source"] = "factory calibration of the device (date not recorded)"
    else:
        info["calibration_source"] = "no calibration stated (recording in SI units as given)"
    return info


def _summary(result, flags: dict, stem: str, report: str) -> dict:
    warnings = sum(1 for items in flags.values() for f in items if f["status"] == "warning")
    reps = []
    for chain in result.chains:
        if chain.repetitions:
            peaks = [r[f"{chain.main_angle}_peak_deg"] for r in chain.repetitions]
            reps.append(f"{chain.label} {chain.main_angle}: {len(peaks)}, mean peak {sum(peaks) / len(peaks):.1f} deg")
        else:
            reps.append(f"{chain.label}: none")
    return {
        "stem": stem,
        "task": result.task,
        "status": "processed",
        "report": f"{stem}.html",
        "arms": "; ".join(f"{c.label} ({', '.join(c.sensors.values())})" for c in result.chains) or "none",
        "repetitions": "; ".join(reps),
        "warnings": warnings,
        "synthetic": bool(result.synthetic),
        "left_out": [f"{w}: {r}" for w, r in result.skipped],
        "note": "; ".join(f"{w}: {r}" for w, r in result.skipped),
    }


def participant_lengths(source: Path, subject: str) -> dict | None:
    """``{"upperarm": m, "forearm": m}`` from the columns ``upper_arm_m`` and ``forearm_m`` of the dataset's
    ``participants.tsv`` for ``sub-<subject>``; None when the file or the columns are absent or the values ``n/a``.
    """
    path = source / "participants.tsv"
    if not path.is_file():
        return None
    lines = [line.split("\t") for line in path.read_text(encoding="utf-8").splitlines() if line.strip()]
    if not lines or "upper_arm_m" not in lines[0] or "forearm_m" not in lines[0] or "participant_id" not in lines[0]:
        return None
    header = lines[0]
    for row in lines[1:]:
        values = dict(zip(header, row, strict=False))
        if values.get("participant_id") == f"sub-{subject}":
            if values.get("upper_arm_m", "n/a") == "n/a" or values.get("forearm_m", "n/a") == "n/a":
                return None
            try:
                return {"upperarm": float(values["upper_arm_m"]), "forearm": float(values["forearm_m"])}
            except ValueError:
                raise PipelineError(
                    f"{path}: sub-{subject}: upper_arm_m {values['upper_arm_m']!r} / forearm_m "
                    f"{values['forearm_m']!r} are not lengths in metres"
                ) from None
    return None


def check_segment_lengths(segment_lengths) -> dict | None:
    """The segment lengths checked (:func:`limbkit.pipeline.repetitions.check_segment_lengths`), or None."""
    try:
        return repetitions.check_segment_lengths(None if segment_lengths is None else dict(segment_lengths))
    except (SessionError, TypeError, ValueError) as error:
        raise PipelineError(str(error)) from None


def session_job(
    source_root: str,
    raw_root: str | None,
    key: tuple,
    estimator: str,
    placement_texts: Mapping[str, str],
    alignment: str = "pose",
    segment_lengths: Mapping | None = None,
) -> dict:
    """Worker: process one session; returns ``{"status", "files": {relative path: text}, "summary"}`` or
    ``{"status": "failed", "error"}`` / ``{"status": "skipped", "reason"}``.
    """
    subject, ses, task, run = key
    stem = session_stem(subject, task, ses, run)
    source = Path(source_root)
    try:
        session = read_session(source, subject, task, ses, run)
        if is_calibration_session(session):
            return {
                "status": "skipped",
                "stem": stem,
                "reason": "calibration protocol (six-position, magnetometer or turntable), used by calibrate",
            }
        devices = [t for t in session.recordings if t != "truth"]
        if not devices:
            return {"status": "skipped", "stem": stem, "reason": "only a truth recording"}
        folder_rel = f"sub-{subject}" + (f"/ses-{ses}" if ses else "") + "/motion"
        paths = {t: str(source / folder_rel / f"{bids_stem(subject, task, t, ses, run)}_motion.tsv") for t in devices}
        placements = {}
        for tracksys, text in placement_texts.items():
            if tracksys in session.recordings:
                try:
                    placements[tracksys] = parse_placement(text, device_kind(session.recordings[tracksys]))
                except PlacementError as error:
                    raise SessionError(f"placement for {tracksys}: {error}") from None
        lengths, lengths_source = (
            (dict(segment_lengths), "given")
            if segment_lengths
            else (participant_lengths(source, subject), "participants.tsv (upper_arm_m, forearm_m)")
        )
        result = process_session(
            session,
            estimator=estimator,
            placements=placements,
            paths=paths,
            alignment=alignment,
            segment_lengths=lengths,
            segment_lengths_source=lengths_source,
        )
        calibrations, flags = {}, {}
        for tracksys in devices:
            recording = session.recordings[tracksys]
            calibrations[tracksys] = _calibration_info(source, recording)
            raw = None
            if raw_root is not None:
                raw_path = Path(raw_root) / folder_rel / Path(paths[tracksys]).name
                if raw_path.is_file():
                    raw = read_recording(raw_path)
            sensor = result.sensors.get(tracksys)
            items = [quality.gaps(recording), quality.saturation(recording, raw, sensor.device if sensor else None)]
            if sensor is not None:
                items.append(
                    quality.magnetic_disturbance(
                        sensor.acc,
                        sensor.mag,
                        gyr=sensor.gyr,
                        mag_norm_tol=LIMBKIT_DEFAULTS["mag_norm_tol"],
                        mag_dip_tol_rad=LIMBKIT_DEFAULTS["mag_dip_tol_rad"],
                    )
                )
            items.append(
                quality.calibration_age(
                    calibrations[tracksys].get("calibration_date"),
                    session.acq_time,
                    source=calibrations[tracksys]["calibration_source"],
                )
            )
            flags[tracksys] = [f.as_dict() for f in items]
        sources = [f"{folder_rel}/{Path(paths[t]).name}" for t in devices]
        recordings = {}
        for chain in result.chains:
            used = [f"{folder_rel}/{Path(paths[t]).name}" for t in chain.sensors.values()]
            recording = chain_recording(result, chain, calibrations, used)
            recording.meta["limbkit"]["quality"] = {t: flags[t] for t in chain.sensors.values()}
            recordings[bids_stem(subject, task, chain.label, ses, run)] = recording
        for tracksys in devices:
            if tracksys in result.sensors:
                recordings[bids_stem(subject, task, tracksys, ses, run)] = sensor_recording(
                    result, tracksys, calibrations, f"{folder_rel}/{Path(paths[tracksys]).name}"
                )
        files = recording_texts(recordings, folder_rel)
        report_rel = f"{REPORTS_FOLDER}/{stem}.html"
        files[report_rel] = session_html(result, flags, sorted(files))
        summary = _summary(result, flags, stem, report_rel)
        summary["sources"] = sources
        return {"status": "processed", "stem": stem, "files": files, "summary": summary, "acq_time": session.acq_time}
    except (
        SessionError,
        PipelineError,
        RecordingFormatError,
        PlacementError,
        FileNotFoundError,
        KeyError,
        ValueError,
    ) as error:
        return {"status": "failed", "stem": stem, "error": str(error).strip("'\"")}


# ----------------------------------------------------------------------------------------------------------------
# Executors
# ----------------------------------------------------------------------------------------------------------------


def _run_jobs(arguments: list[tuple], *, jobs: int, scheduler, progress: bool):
    """Run :func:`session_job` over ``arguments``; yields ``(index, result)`` as they finish."""
    bar = tqdm(total=len(arguments), desc="processing", unit="session", disable=not progress)
    try:
        if scheduler is not None:
            from distributed import Client  # dask's distributed: an optional dependency, imported when asked for
            from distributed import as_completed as completed_on_cluster

            client = scheduler if isinstance(scheduler, Client) else Client(scheduler)
            try:
                futures = {client.submit(session_job, *a, pure=False): i for i, a in enumerate(arguments)}
                for future in completed_on_cluster(futures):
                    yield futures[future], future.result()
                    bar.update()
            finally:
                if client is not scheduler:
                    client.close()
        elif jobs <= 1 or len(arguments) <= 1:
            for i, a in enumerate(arguments):
                yield i, session_job(*a)
                bar.update()
        else:
            with ProcessPoolExecutor(max_workers=min(jobs, len(arguments))) as pool:
                futures = {pool.submit(session_job, *a): i for i, a in enumerate(arguments)}
                for future in as_completed(futures):
                    yield futures[future], future.result()
                    bar.update()
    finally:
        bar.close()


def _describe_executor(jobs: int, scheduler, n: int) -> str:
    if scheduler is not None:
        address = scheduler if isinstance(scheduler, str) else getattr(scheduler, "scheduler", None)
        address = getattr(address, "address", address)
        return f"Dask cluster {address}"
    if jobs <= 1 or n <= 1:
        return "one process"
    return f"local process pool of {min(jobs, n)} worker(s)"


# ----------------------------------------------------------------------------------------------------------------
# The dataset
# ----------------------------------------------------------------------------------------------------------------

_README = """# {name}

A BIDS derivative of `{source}` written by `limbkit process` (limbkit {version}, orientation estimator
`{estimator}`). For every recording session (one task run, across tracking systems):

- `tracksys-<kind>joints` (`tracksys-joints` when the arm combines sensor kinds): ISB joint angles in degrees
  (JNTANG: shoulder elevation, plane of elevation, axial rotation; elbow flexion, carrying angle, pronation)
  on a common time base, each segment's orientation in the trunk frame (ORNT), and events for the reference
  pose and each repetition (peak, range of motion, SPARC). `motion.json` says, under `limbkit`, which sensors,
  placements, calibrations and alignment were used.
- `tracksys-<sensor>`: the orientation R_GS of each sensor (ORNT) on its own samples.
- `reports/`: an HTML report per session (angle traces, range of motion per repetition, quality flags) and
  `reports/index.html`.
{calibrated}
Sensor-to-segment alignment: {alignment}. Regenerate with
`limbkit process <source dataset> --out <this folder>`; only sessions whose inputs or options changed are
recomputed (`{state}`).
"""


_ALIGNMENT_TEXT = {
    "pose": "from the static pose at the start of each recording (arm hanging, elbow extended,\nthumb forward)",
    "functional": "functional (`--alignment functional`): segment long axes from gravity in the static\npose at the "
    "start, rotation about them from the elbow flexion axis fitted over each session's movements; an arm "
    "whose\nmovement does not excite the axis is left out, with the reason",
    "auto": "functional where a session's movements excite the elbow flexion axis, else from\nthe static pose at "
    "the start (`--alignment auto`; each recording's motion.json says which)",
}


def _write_dataset_files(
    dataset: Path, out: Path, estimator: str, calibrated: bool, state: dict, alignment: str = "pose"
) -> None:
    try:
        source_name = json.loads((dataset / "dataset_description.json").read_text(encoding="utf-8")).get("Name", "")
    except (OSError, json.JSONDecodeError) as error:
        raise PipelineError(f"{dataset / 'dataset_description.json'}: cannot be read ({error})") from None
    relative = os.path.relpath(dataset, out).replace(os.sep, "/")
    name = f"{DERIVATIVE_NAME}: {source_name}" if source_name else DERIVATIVE_NAME
    write_dataset_description(
        out,
        name,
        dataset_type="derivative",
        source_datasets=[{"URL": relative}],
        generated_by=[
            {"Name": "limbkit", "Version": __version__, "Description": f"limbkit process, estimator '{estimator}'"}
        ],
    )
    calibrated_text = (
        f"- `{CALIBRATED_FOLDER}/`: the source's raw recordings calibrated by `limbkit calibrate` "
        f"(its own README says how).\n"
        if calibrated
        else ""
    )
    (out / "README.md").write_text(
        _README.format(
            name=name,
            source=relative,
            version=__version__,
            estimator=estimator,
            calibrated=calibrated_text,
            state=STATE_FILE,
            alignment=_ALIGNMENT_TEXT[alignment],
        ),
        encoding="utf-8",
    )
    (out / ".bidsignore").write_text(f"{REPORTS_FOLDER}\n", encoding="utf-8")
    for extra in ("participants.tsv", "participants.json"):
        if (dataset / extra).is_file():
            (out / extra).write_bytes((dataset / extra).read_bytes())
    # scans.tsv per subject (and session): every motion file written, with the source session's acq_time.
    scans: dict[Path, dict[str, str]] = {}
    for entry in state["sessions"].values():
        for rel in entry.get("files", {}):
            if rel.endswith("_motion.tsv"):
                parts = rel.split("/")
                folder = out / "/".join(parts[:-2])
                stem_dir = "_".join(parts[:-2])
                scans.setdefault(folder / f"{stem_dir.replace('/', '_')}_scans.tsv", {})["/".join(parts[-2:])] = (
                    entry.get("acq_time") or "n/a"
                )
    for path in sorted(out.glob("sub-*/**/*_scans.tsv")):
        if path not in scans:
            path.unlink()
    for path, rows in scans.items():
        lines = ["filename\tacq_time"] + [f"{name}\t{rows[name]}" for name in sorted(rows)]
        write_text_digest(path, "\n".join(lines) + "\n")
    rows = [entry["summary"] for _, entry in sorted(state["sessions"].items())]
    rows += [
        {"stem": stem, "task": "", "status": f"skipped: {reason}", "warnings": 0}
        for stem, reason in sorted(state.get("skipped", {}).items())
    ]
    write_text_digest(out / REPORTS_FOLDER / "index.html", index_html(rows, title=f"limbkit process: {name}"))


def process(
    dataset,
    out,
    *,
    estimator: str = "limbkit",
    placements: Mapping | None = None,
    jobs: int | None = None,
    scheduler=None,
    progress: bool = True,
    force: bool = False,
    alignment: str = "pose",
    segment_lengths: Mapping | None = None,
) -> ProcessReport:
    """Process every recording session of a BIDS-motion dataset into joint angles, measures and reports.

    Parameters
    ----------
    dataset : path
        A BIDS-motion dataset, raw (device units: calibrated first with :func:`limbkit.pipeline.calibrate.
        calibrate_dataset` into ``OUT/derivatives/calibrated``) or calibrated.
    out : path
        The derivative to write (created if needed; must not be the dataset itself).
    estimator : str
        A key of :data:`limbkit.orientation.ESTIMATORS` (default ``"limbkit"``), or ``"onboard"`` for a
        device's own orientation channels.
    placements : dict, optional
        ``tracksys -> placement`` (text such as ``"forearm,x=proximal,z=lateral"`` or a
        :class:`~limbkit.placement.Placement`), overriding what the recordings say, in every session.
    jobs : int, optional
        Local worker processes (default: every core).
    scheduler : str or distributed.Client, optional
        A Dask scheduler address (``"tcp://host:8786"``) or client: the sessions run on that cluster.
    progress : bool
        tqdm progress bar on stderr.
    force : bool
        Recompute everything, whatever the state file says.
    alignment : {"pose", "functional", "auto"}
        Sensor-to-segment alignment: the static pose (default), the functional flexion-extension fit (an arm whose
        movement does not excite the elbow's flexion axis is left out, with the reason), or functional where
        excited, else the pose (:mod:`limbkit.pipeline.session`).
    segment_lengths : dict, optional
        ``{"upperarm": m, "forearm": m}``: the wrist path and its transfers in peg and bag tasks. Default: the
        ``upper_arm_m``, ``forearm_m`` columns of ``participants.tsv`` when present; else those measures are left
        out, with the reason.

    Returns
    -------
    ProcessReport
        With ``failed`` listing the sessions that could not be processed (the others are written).

    Raises
    ------
    PipelineError
        On a folder that is not a BIDS dataset or holds no recording, an unknown estimator, a bad placement, an
        output folder that is not a dataset, or a calibration that fails.
    """
    dataset = Path(dataset)
    out_path = Path(out)
    if not dataset.is_dir():
        raise PipelineError(f"{dataset}: no such folder")
    if not (dataset / "dataset_description.json").is_file():
        raise PipelineError(f"{dataset}: not a BIDS dataset (no dataset_description.json)")
    estimator = check_estimator(estimator)
    placement_texts = check_placements(placements)
    if alignment not in ALIGNMENTS:
        raise PipelineError(f"unknown alignment {alignment!r}; known: {', '.join(ALIGNMENTS)}")
    lengths = check_segment_lengths(segment_lengths)
    if jobs is not None and int(jobs) < 1:
        raise PipelineError(f"jobs must be at least 1, got {jobs}")
    jobs = int(jobs) if jobs is not None else (os.cpu_count() or 1)
    raw = dataset.resolve()
    out_resolved = out_path.resolve()
    if out_resolved == raw:
        raise PipelineError(f"{out_path}: the output folder must not be the dataset itself")
    if (
        out_resolved.exists()
        and any(out_resolved.iterdir())
        and not (out_resolved / "dataset_description.json").exists()
    ):
        raise PipelineError(f"{out_path} is not empty and is not a dataset; refusing to write into it")
    motion = _motion_files(raw)
    if not motion:
        raise PipelineError(f"{dataset}: no recording (no sub-*/[ses-*/]motion/*_motion.tsv)")
    raw_needed = []
    for path in motion:
        channels = path.with_name(path.name[: -len("_motion.tsv")] + "_channels.tsv")
        if not channels.is_file():
            raise PipelineError(f"{channels}: missing (every *_motion.tsv needs its *_channels.tsv)")
        if needs_calibration(channels):
            raw_needed.append(path)
    report = ProcessReport(out=out_path)
    out_resolved.mkdir(parents=True, exist_ok=True)
    source, raw_root = raw, None
    if raw_needed:
        calibrated = out_resolved / CALIBRATED_FOLDER
        try:
            calibrate_dataset(raw, calibrated, jobs=jobs, progress=progress, force=force)
        except CalibrationError as error:
            raise PipelineError(
                f"calibration of the raw recordings of {dataset} (e.g. {raw_needed[0].name}) failed: {error}"
            ) from None
        source, raw_root = calibrated, raw
        report.calibrated = out_path / CALIBRATED_FOLDER

    keys = list_sessions(source)
    if not keys:
        raise PipelineError(f"{source}: no recording session with BIDS sub/task/tracksys entities")
    previous = {} if force else read_state(out_resolved / STATE_FILE, STATE_VERSION)
    options = {
        "estimator": estimator,
        "limbkit_version": __version__,
        "alignment": alignment,
        "segment_lengths_m": lengths,
    }
    if previous.get("options") != options:
        previous = {}
    state = {"state_version": STATE_VERSION, "options": options, "sessions": {}, "skipped": {}}
    work = []
    for key in keys:
        stem = session_stem(key[0], key[2], key[1], key[3])
        if CALIBRATION_TASKS.match(key[2]):
            reason = "calibration protocol (six-position, magnetometer or turntable), used by calibrate"
            report.skipped[stem] = state["skipped"][stem] = reason
            continue
        files = _session_files(source, key)
        inputs = {p.relative_to(source).as_posix(): sha256_file(p) for p in files + _calibration_files(source, files)}
        if raw_root is not None:
            inputs.update(
                {f"raw:{p.relative_to(raw_root).as_posix()}": sha256_file(p) for p in _session_files(raw_root, key)}
            )
        session_placements = {
            t: text for t, text in sorted(placement_texts.items()) if any(f"_tracksys-{t}_" in p.name for p in files)
        }
        if lengths is None and (source / "participants.tsv").is_file():
            inputs["participants.tsv"] = sha256_file(source / "participants.tsv")
        digest = {"inputs": inputs, "placements": session_placements}
        old = (previous.get("sessions") or {}).get(stem)
        if (
            old
            and all(old.get(k) == v for k, v in digest.items())
            and outputs_intact(out_resolved, old.get("files", {}))
        ):
            state["sessions"][stem] = old
            report.unchanged.append(stem)
            if old["summary"].get("left_out"):
                report.left_out[stem] = old["summary"]["left_out"]
            continue
        work.append(
            (
                stem,
                key,
                digest,
                (
                    str(source),
                    None if raw_root is None else str(raw_root),
                    key,
                    estimator,
                    session_placements,
                    alignment,
                    lengths,
                ),
            )
        )
    report.executor = _describe_executor(jobs, scheduler, len(work))
    results = {}
    for index, result in _run_jobs([w[3] for w in work], jobs=jobs, scheduler=scheduler, progress=progress):
        results[index] = result
    for index, (stem, _key, digest, _) in enumerate(work):
        result = results[index]
        old_files = ((previous.get("sessions") or {}).get(stem) or {}).get("files", {})
        if result["status"] == "skipped":
            report.skipped[stem] = state["skipped"][stem] = result["reason"]
            new_files = {}
        elif result["status"] == "failed":
            report.failed[stem] = result["error"]
            new_files = {}
        else:
            new_files = {
                rel: write_text_digest(out_resolved / rel, text) for rel, text in sorted(result["files"].items())
            }
            state["sessions"][stem] = {
                **digest,
                "files": new_files,
                "summary": result["summary"],
                "acq_time": result.get("acq_time"),
            }
            report.processed.append(stem)
            if result["summary"].get("left_out"):
                report.left_out[stem] = result["summary"]["left_out"]
        for rel in old_files:
            if rel not in new_files and (out_resolved / rel).is_file():
                (out_resolved / rel).unlink()
    for stem, old in (previous.get("sessions") or {}).items():
        if stem not in state["sessions"] and stem not in report.failed and stem not in report.skipped:
            for rel in old.get("files", {}):
                if (out_resolved / rel).is_file():
                    (out_resolved / rel).unlink()
    _write_dataset_files(raw, out_resolved, estimator, bool(raw_needed), state, alignment)
    write_text_digest(out_resolved / STATE_FILE, json.dumps(state, indent=1, sort_keys=True) + "\n")
    return report
