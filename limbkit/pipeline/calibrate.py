"""``limbkit calibrate``: a whole raw BIDS-motion dataset to its calibrated BIDS derivative.

:func:`calibrate_dataset` walks the raw dataset (:func:`scan_dataset`: every recording, grouped by device unit,
its ``device_id``: ``meta["limbkit"]["device_id"]``, else the BIDS ``DeviceSerialNumber``) and per unit:

* **Low-cost devices in raw units** (PS Move, Wii Remote, phone): one
  :class:`~limbkit.calibration.Calibration` from the unit's calibration recordings, found by their events
  (:func:`limbkit.calibration.unit.calibrate_unit`), written to ``OUT/calibration/<device>.json`` and applied to
  every recording of the unit (:func:`limbkit.calibration.unit.apply_calibration`). A unit without a recording
  whose events name the faces takes the first whose task label says six-position
  (:data:`~limbkit.calibration.unit.SIXPOS_TASKS`; a missing face is an error naming it and the file), else the
  first recording that rests on all six faces (:func:`find_six_position`). A unit with none falls back to the
  device's factory calibration kept in its sidecar by ``limbkit record`` (:mod:`limbkit.devices.factory`; method
  ``factory``, said in the channel descriptions, in ``limbkit.calibration_source`` and in the report).
* **Factory-calibrated devices** (Xsens MTx, :data:`~limbkit.calibration.unit.FACTORY_CALIBRATED`): passed
  through, files copied unchanged; only a check is computed, the static gyro offset over the six faces of its
  six-position recording (``OUT/calibration/checks.json``), not applied (the turn-on bias of that power-up).
* **Ground truth** (tracksys ``truth``) and recordings already calibrated: copied unchanged.

Reruns do only what changed: ``OUT/.limbkit-calibrate.json`` keeps the SHA-256 of every input file, calibration
file and output file; a calibration whose inputs are unchanged is reused, a recording whose inputs and calibration
are unchanged (and whose outputs are intact) is skipped. Units and recordings are worked on in parallel processes
with tqdm progress bars.
"""

from __future__ import annotations

import json
import os
import shutil
from collections.abc import Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

from tqdm import tqdm

from limbkit._io import atomic_write_text, outputs_intact, read_state
from limbkit._version import __version__
from limbkit.calibration import CalibrationError
from limbkit.calibration.model import Calibration, today
from limbkit.calibration.pipeline import METHODS
from limbkit.calibration.raw_channels import only_point, raw_units_of
from limbkit.calibration.unit import (
    CALIBRATION_FOLDER,
    FACTORY_METHOD,
    SIXPOS_TASKS,
    apply_calibration,
    calibrate_unit,
    calibration_file_name,
    gyro_offset_check,
    six_position,
)
from limbkit.devices.factory import factory_calibration, has_factory_calibration
from limbkit.manifest import build_manifest, compare_manifest, install_tree, sha256_file
from limbkit.pipeline.raw_dataset import (
    DeviceUnit,
    RecordingEntry,
    acquisition_date,
    recording_files,
    recording_stem,
    scan_dataset,
)
from limbkit.recording import (
    read_recording,
    write_dataset_description,
    write_recording,
)

STATE_FILE = ".limbkit-calibrate.json"
"""Bookkeeping of a derivative (SHA-256 of inputs and outputs) in its root; not part of the dataset proper."""
STATE_VERSION = 1
DERIVATIVE_NAME = "limbkit calibrated recordings"


# ----------------------------------------------------------------------------------------------------------------
# The derivative
# ----------------------------------------------------------------------------------------------------------------


def _input_digests(root: Path, entries: Sequence[RecordingEntry]) -> dict[str, str]:
    out = {}
    for entry in entries:
        for path in recording_files(entry.path):
            out[path.relative_to(root).as_posix()] = sha256_file(path)
    return dict(sorted(out.items()))


@dataclass
class CalibrateReport:
    """What :func:`calibrate_dataset` did.

    Attributes
    ----------
    out : Path
    calibrations : dict
        ``device_id -> calibration file`` (relative to ``out``).
    computed, reused : list of str
        Device ids whose calibration was computed now / taken from the previous run.
    written, skipped : list of str
        Recordings (relative motion paths) written now / unchanged since the previous run.
    removed : list of str
        Outputs of recordings no longer in the raw dataset.
    actions : dict
        ``tracksys -> action`` (``calibrate``, ``pass-through``, ``copy``).
    """

    out: Path
    calibrations: dict = field(default_factory=dict)
    computed: list = field(default_factory=list)
    reused: list = field(default_factory=list)
    written: list = field(default_factory=list)
    skipped: list = field(default_factory=list)
    removed: list = field(default_factory=list)
    actions: dict = field(default_factory=dict)
    sources: dict = field(default_factory=dict)
    """``device_id -> what its calibration is from`` (a calibration session, or the factory calibration)."""
    warnings: list = field(default_factory=list)
    """``<tracksys>: <warning>`` of every calibration (an uncalibrated magnetometer, a factory fallback ...)."""

    def format(self) -> str:
        """One line per kind of work, then one per factory calibration and per warning."""
        lines = [
            f"{self.out}: {len(self.calibrations)} calibration(s) ({len(self.computed)} computed, "
            f"{len(self.reused)} unchanged); {len(self.written)} recording(s) written, {len(self.skipped)} "
            f"unchanged" + (f", {len(self.removed)} removed" if self.removed else "")
        ]
        lines += [
            f"{device}: calibrated from {source}"
            for device, source in sorted(self.sources.items())
            if source.startswith("the device's factory")
        ]
        lines += [f"warning: {warning}" for warning in self.warnings]
        return "\n".join(lines)


def _calibrate_unit_job(raw_root: str, unit: DeviceUnit, method: str) -> tuple[str, str, dict]:
    """Worker: compute one unit's calibration; returns (device_id, calibration JSON, check)."""
    root = Path(raw_root)
    sixpos_entry = unit.sixpos
    if unit.action == "pass-through":
        check = {}
        if sixpos_entry is not None:
            try:
                check = gyro_offset_check(read_recording(sixpos_entry.path))
            except CalibrationError as exc:
                check = {"error": str(exc)}
            check["source_recording"] = sixpos_entry.path.name
        return unit.device_id, "", check
    name = f"device {unit.device_id!r} (tracksys '{unit.tracksys}')"
    try:
        found = find_six_position(unit)
        if found is None:
            calibration = _factory_fallback(root, unit)
            if calibration is None:
                raise CalibrationError(
                    f"no six-position recording (events naming the faces pose_x_up ... pose_z_down, a task label "
                    f"{'/'.join(SIXPOS_TASKS[:2])}, or a recording that rests on all six faces) among "
                    f"{sorted(r.path.name for r in unit.recordings)}, and no factory calibration in their sidecars "
                    f"(limbkit.device_info of a PS Move or Wii Remote recorded by 'limbkit record')"
                )
            return unit.device_id, calibration.to_json(), {}
        sixpos_entry, sixpos = found
        turntable = [
            (f"{e.task} run {e.run}" if e.run is not None else e.task, read_recording(e.path)) for e in unit.turntable
        ]
        turn360 = [(e.path.name, read_recording(e.path)) for e in unit.turn360 if e is not sixpos_entry]
        magcal = read_recording(unit.magcal.path) if unit.magcal is not None else None
        calibration = calibrate_unit(
            sixpos,
            turntable=turntable,
            magcal=magcal,
            method=method,
            device_id=unit.device_id,
            date=acquisition_date(root, sixpos_entry),
            source_recording=sixpos_entry.path.name,
            turn360=turn360,
        )
    except CalibrationError as exc:
        raise CalibrationError(f"{name}: {exc}") from None
    return unit.device_id, calibration.to_json(), {}


def find_six_position(unit: DeviceUnit):
    """``(entry, Recording)`` of the unit's six-position recording, or None when it has none.

    In this order: the recording whose events name the six faces; else the first whose task label says
    six-position (:data:`SIXPOS_TASKS`), whose faces are then detected from the data -- a face missing there is an
    error naming the face(s) and the file; else the first other recording (not a magnetometer, turntable or
    360 deg turn recording) that rests on all six faces.
    """
    if unit.sixpos is not None:
        return unit.sixpos, read_recording(unit.sixpos.path)
    special = {e.relative for e in ([unit.magcal] if unit.magcal else []) + unit.turntable + unit.turn360}
    by_task = [e for e in unit.sixpos_by_task if e.relative not in special]
    if by_task:
        entry = by_task[0]
        recording = read_recording(entry.path)
        try:
            six_position(recording)
        except CalibrationError as exc:
            raise CalibrationError(f"{entry.relative}: six-position recording (task '{entry.task}'): {exc}") from None
        return entry, recording
    for entry in sorted(unit.recordings, key=lambda r: r.relative):
        if entry.relative in special or entry.action != "calibrate":
            continue
        recording = read_recording(entry.path)
        try:
            six_position(recording)
        except CalibrationError:
            continue
        return entry, recording
    return None


def _factory_fallback(root: Path, unit: DeviceUnit) -> Calibration | None:
    """The unit's factory calibration from the first of its recordings whose sidecar holds it, or None."""
    for entry in sorted(unit.recordings, key=lambda r: r.relative):
        json_path = entry.path.with_name(recording_stem(entry.path) + "_motion.json")
        meta = json.loads(json_path.read_text(encoding="utf-8"))
        if not has_factory_calibration(meta, unit.device):
            continue
        recording = read_recording(entry.path)
        point = only_point(recording)
        names = set(recording.samples.columns)
        has_gyro = f"{point}_gyr_x" in names
        has_raw_mag = f"{point}_mag_x" in names and raw_units_of(recording, point, "mag") not in ("a.u.", "uT")
        relative = json_path.relative_to(root).as_posix()
        return factory_calibration(
            meta,
            unit.device,
            device_id=unit.device_id,
            date=acquisition_date(root, entry) or today(),
            where=relative,
            has_gyro=has_gyro,
            has_raw_mag=has_raw_mag,
            source_recording=entry.path.name,
        )
    return None


def _write_recording_job(
    raw_root: str, out_root: str, relative: str, action: str, calibration_path: str | None
) -> dict[str, str]:
    """Worker: write one recording of the derivative; returns ``relative output path -> sha256``."""
    raw = Path(raw_root) / relative
    target_dir = Path(out_root) / Path(relative).parent
    target_dir.mkdir(parents=True, exist_ok=True)
    written = []
    if action in ("copy", "pass-through"):
        for path in recording_files(raw):
            target = target_dir / path.name
            shutil.copyfile(path, target)
            written.append(target)
    else:
        calibration = Calibration.load(calibration_path)
        recording = read_recording(raw)
        try:
            calibrated = apply_calibration(calibration, recording)
        except CalibrationError as exc:
            raise CalibrationError(f"{relative}: {exc}") from None
        written = write_recording(calibrated, target_dir, recording_stem(raw))
    return {p.relative_to(out_root).as_posix(): sha256_file(p) for p in written}


def _write_json(path: Path, document) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    tmp.write_text(json.dumps(document, indent=2, sort_keys=False) + "\n", encoding="utf-8")
    os.replace(tmp, path)


def _run(jobs: int, function, argument_lists: Sequence[tuple], progress: bool, description: str) -> list:
    results = [None] * len(argument_lists)
    if not argument_lists:
        return results
    with tqdm(total=len(argument_lists), desc=description, unit="item", disable=not progress) as bar:
        if jobs <= 1 or len(argument_lists) == 1:
            for index, arguments in enumerate(argument_lists):
                results[index] = function(*arguments)
                bar.update()
            return results
        with ProcessPoolExecutor(max_workers=min(jobs, len(argument_lists))) as pool:
            futures = {pool.submit(function, *arguments): index for index, arguments in enumerate(argument_lists)}
            for future in as_completed(futures):
                results[futures[future]] = future.result()
                bar.update()
    return results


_README = """# {name}

A BIDS derivative of the raw dataset `{source}`, written by `limbkit calibrate` (limbkit {version},
method `{method}`). Every recording of the raw dataset is here, under the same name:

- **calibrated**: recordings of low-cost devices in raw units (PS Move, Wii Remote, phone), converted to SI
  (m/s^2, rad/s, magnetometer normalised to |B| = 1, `a.u.`) with the calibration of their unit, in
  `{folder}/<device>.json` (schema `limbkit-calibration`; the model is `si = matrix @ (raw - bias)`).
  Wii MotionPlus gyro counts are first decoded with their range flags to nominal deg/s (Linux `hid-wiimote`
  constants), which is what their calibration converts.
- **passed through**: factory-calibrated devices (Xsens MTx), copied unchanged; their static gyro offset over
  the six-position recording is in `{folder}/checks.json` (a check, not applied: it is the turn-on bias of that
  power-up).
- **copied**: the ground truth (`tracksys-truth`), SI already.

`{folder}/devices.tsv` lists the units and what was done with each. Calibration of a unit:

- accelerometer: the six faces of the six-position recording; {acc_method};
- gyro offset: the same faces (paper eq. 20);
- gyro scale: the axis along the turntable's spin from the turntable runs (paper eq. 25, each run's offset from
  its own rests, 33.3 rpm taken as 33 1/3 rpm); the other axes from the moves between the six poses (gravity
  matching, Tedaldi et al. 2014);
- magnetometer: hard and soft iron from an ellipsoid fit (Li and Griffiths 2004) over the magnetometer
  recording, each axis's sign from the poses pointing it north and south.

The gyro offset is that of the six-position recording's power-up; recordings made after another power-up carry
their own turn-on bias (for the twin's low-cost devices about 0.2 deg/s), which an orientation filter or a rest
at the start of each test removes.

Regenerate with `limbkit calibrate <source dataset> --out <this folder>`; only what changed is recomputed
(`{state}` keeps the SHA-256 of every input and output).
"""


def _readme_notes(notes: Mapping) -> str:
    """README paragraphs for factory calibrations and uncalibrated magnetometers (none for a full session)."""
    text = ""
    if notes.get("factory"):
        text += (
            f"\n**Factory calibration.** {', '.join(notes['factory'])} had no calibration session: their "
            f"calibration (method `factory`) is the device's own factory calibration that `limbkit record` kept "
            f"in the raw sidecar (`limbkit.device_info`: the PS Move calibration blob, the Wii Remote EEPROM "
            f"and MotionPlus block). Their calibrated recordings say so in `limbkit.calibration_source` and in "
            f"the channel descriptions.\n"
        )
    if notes.get("mag"):
        text += (
            f"\n**Magnetometer not calibrated.** {', '.join(notes['mag'])} had no magnetometer calibration "
            f"recording: their magnetometer channels stay in raw device units (`units` n/a, `raw_units` count, "
            f"described as NOT calibrated), their calibration file has no `mag` sensor and says so in "
            f"`warnings`, and `limbkit.uncalibrated_sensors` of each recording lists `mag`.\n"
        )
    return text


def calibrate_dataset(
    raw_root: Path | str,
    out_root: Path | str,
    *,
    method: str = "paper",
    jobs: int | None = None,
    progress: bool = True,
    force: bool = False,
) -> CalibrateReport:
    """Calibrate every device of a raw BIDS-motion dataset and write the BIDS derivative.

    Parameters
    ----------
    raw_root : path
        The raw dataset (e.g. ``data/raw``).
    out_root : path
        The derivative to write (e.g. ``data/calibrated``); created if needed.
    method : {"paper", "misalignment"}
        See :func:`calibrate_unit`.
    jobs : int, optional
        Worker processes (default: every core).
    progress : bool
        tqdm progress bars on stderr.
    force : bool
        Recompute and rewrite everything, whatever the state file says.

    Returns
    -------
    CalibrateReport

    Raises
    ------
    CalibrationError
        Naming the device (or recording) whose calibration cannot be computed or applied.
    """
    if method not in METHODS:
        raise CalibrationError(f"method must be one of {METHODS}, got {method!r}")
    raw = Path(raw_root).resolve()
    out = Path(out_root).resolve()
    if raw == out or raw in out.parents:
        raise CalibrationError(f"the output folder {out} must not be inside the raw dataset {raw}")
    if out.exists() and any(out.iterdir()) and not (out / "dataset_description.json").exists():
        raise CalibrationError(f"{out} is not empty and is not a dataset; refusing to write into it")
    jobs = max(1, int(jobs if jobs is not None else (os.cpu_count() or 1)))
    units = scan_dataset(raw)
    out.mkdir(parents=True, exist_ok=True)
    previous = {} if force else read_state(out / STATE_FILE, STATE_VERSION)
    if previous and (previous.get("method") != method or previous.get("limbkit_version") != __version__):
        previous = {}
    report = CalibrateReport(out=Path(out_root))
    state = {
        "state_version": STATE_VERSION,
        "limbkit_version": __version__,
        "method": method,
        "calibrations": {},
        "outputs": {},
    }

    # 1. Calibrations (and checks), one job per unit whose inputs changed.
    folder = out / CALIBRATION_FOLDER
    folder.mkdir(exist_ok=True)
    needed = []
    checks = {}
    for _key, unit in sorted(units.items(), key=lambda item: item[1].tracksys):
        if unit.action == "copy":
            continue
        inputs = _input_digests(raw, unit.calibration_entries())
        old = (previous.get("calibrations") or {}).get(unit.device_id)
        file_name = calibration_file_name(unit.device_id) if unit.action == "calibrate" else None
        if (
            old
            and old.get("inputs") == inputs
            and (
                file_name is None
                or ((folder / file_name).is_file() and sha256_file(folder / file_name) == old.get("sha256"))
            )
        ):
            state["calibrations"][unit.device_id] = old
            report.reused.append(unit.device_id)
            if old.get("check"):
                checks[unit.device_id] = old["check"]
        else:
            needed.append((unit, inputs, file_name))
    results = _run(
        jobs, _calibrate_unit_job, [(str(raw), unit, method) for unit, _, _ in needed], progress, "calibrating"
    )
    for (unit, inputs, file_name), (device_id, text, check) in zip(needed, results, strict=True):
        entry = {"inputs": inputs, "tracksys": unit.tracksys}
        if file_name:
            atomic_write_text(folder / file_name, text)
            entry.update(file=f"{CALIBRATION_FOLDER}/{file_name}", sha256=sha256_file(folder / file_name))
        if check:
            check = {"tracksys": unit.tracksys, **check}
            entry["check"] = check
            checks[device_id] = check
        state["calibrations"][device_id] = entry
        report.computed.append(device_id)
    notes = {"factory": [], "mag": []}
    for unit in sorted(units.values(), key=lambda u: u.tracksys):
        if unit.action == "calibrate":
            report.calibrations[unit.device_id] = f"{CALIBRATION_FOLDER}/{calibration_file_name(unit.device_id)}"
            calibration = Calibration.load(folder / calibration_file_name(unit.device_id))
            if calibration.method == FACTORY_METHOD:
                report.sources[unit.device_id] = (
                    "the device's factory calibration ("
                    + "; ".join(
                        sensor.method[len("factory calibration: ") :] for sensor in calibration.sensors.values()
                    )
                    + ")"
                )
                notes["factory"].append(unit.tracksys)
            else:
                report.sources[unit.device_id] = f"the calibration session {calibration.source_recording}"
            if any(w.startswith("mag: NOT calibrated") for w in calibration.warnings):
                notes["mag"].append(unit.tracksys)
            report.warnings += [
                f"{unit.tracksys}: {w}"
                for w in calibration.warnings
                if w.startswith(("mag: NOT", "no calibration session"))
            ]
    known_files = {calibration_file_name(u.device_id) for u in units.values() if u.action == "calibrate"}
    for stale in folder.glob("*.json"):
        if stale.name not in known_files and stale.name != "checks.json":
            stale.unlink()

    # 2. Recordings, one job per recording whose inputs or calibration changed.
    work = []
    for unit in units.values():
        calibration_sha = (state["calibrations"].get(unit.device_id) or {}).get("sha256")
        for entry in unit.recordings:
            inputs = _input_digests(raw, [entry])
            key = {
                "inputs": inputs,
                "action": entry.action,
                "calibration_sha256": calibration_sha if entry.action == "calibrate" else None,
            }
            old = (previous.get("outputs") or {}).get(entry.relative)
            report.actions[entry.tracksys] = entry.action
            if old and all(old.get(k) == v for k, v in key.items()) and outputs_intact(out, old.get("files", {})):
                state["outputs"][entry.relative] = old
                report.skipped.append(entry.relative)
                continue
            calibration_path = str(out / report.calibrations[unit.device_id]) if entry.action == "calibrate" else None
            work.append((entry, key, calibration_path))
    written = _run(
        jobs,
        _write_recording_job,
        [(str(raw), str(out), entry.relative, entry.action, path) for entry, _, path in work],
        progress,
        "writing",
    )
    for (entry, key, _), files in zip(work, written, strict=True):
        state["outputs"][entry.relative] = {**key, "files": files}
        report.written.append(entry.relative)
    for relative, old in (previous.get("outputs") or {}).items():
        if relative not in state["outputs"]:
            for rel in old.get("files", {}):
                if (out / rel).is_file():
                    (out / rel).unlink()
            report.removed.append(relative)

    # 3. Dataset-level files.
    _write_dataset_files(raw, out, units, checks, method, __version__, write_dataset_description, notes)
    _write_json(out / STATE_FILE, state)
    return report


def _write_dataset_files(
    raw: Path,
    out: Path,
    units: Mapping[str, DeviceUnit],
    checks: Mapping,
    method: str,
    version: str,
    write_dataset_description,
    notes: Mapping | None = None,
) -> None:
    raw_description = json.loads((raw / "dataset_description.json").read_text(encoding="utf-8"))
    # A relative URL: the derivative sits beside its source (data/raw -> data/calibrated), and no machine path
    # ends up in committed files.
    source = {"URL": os.path.relpath(raw, out).replace(os.sep, "/")}
    write_dataset_description(
        out,
        f"{DERIVATIVE_NAME}: {raw_description.get('Name', raw.name)}",
        dataset_type="derivative",
        generated_by=[{"Name": "limbkit", "Version": version, "Description": f"limbkit calibrate, method '{method}'"}],
        source_datasets=[source],
        license=str(raw_description.get("License", "CC0")),
    )
    for name in ("participants.tsv", "participants.json"):
        if (raw / name).is_file():
            shutil.copyfile(raw / name, out / name)
    for scans in list(raw.glob("sub-*/*_scans.tsv")) + list(raw.glob("sub-*/ses-*/*_scans.tsv")):
        target = out / scans.relative_to(raw)
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(scans, target)
    (out / ".bidsignore").write_text(f"{CALIBRATION_FOLDER}\n", encoding="utf-8")
    acc_method = (
        "paper eq. 17-19, offset in its physically consistent form"
        if method == "paper"
        else "Ferraris 3 x 3 model with cross-axis misalignment"
    )
    (out / "README.md").write_text(
        _README.format(
            name=DERIVATIVE_NAME,
            source=os.path.relpath(raw, out).replace(os.sep, "/"),
            version=version,
            method=method,
            folder=CALIBRATION_FOLDER,
            acc_method=acc_method,
            state=STATE_FILE,
        )
        + _readme_notes(notes or {}),
        encoding="utf-8",
    )
    rows = ["tracksys\tdevice_id\tdevice_model\taction\tcalibration_file"]
    for unit in sorted(units.values(), key=lambda u: (u.tracksys, u.device_id)):
        if unit.action == "copy" and unit.tracksys == "truth":
            continue
        file = f"{CALIBRATION_FOLDER}/{calibration_file_name(unit.device_id)}" if unit.action == "calibrate" else "n/a"
        rows.append("\t".join([unit.tracksys, unit.device_id, unit.model or "n/a", unit.action, file]))
    if any(u.tracksys == "truth" for u in units.values()):
        rows.append("truth\tn/a\tsimulated ground truth\tcopy\tn/a")
    (out / CALIBRATION_FOLDER / "devices.tsv").write_text("\n".join(rows) + "\n", encoding="utf-8")
    _write_json(
        out / CALIBRATION_FOLDER / "checks.json",
        {
            "description": "Factory-calibrated devices, passed through unchanged: the static gyro offset (paper eq. "
            "20) and face |acc| of their six-position recording. A check, not applied: the offset is "
            "that power-up's turn-on bias.",
            "devices": {k: checks[k] for k in sorted(checks)},
        },
    )


def derivative_manifest(out_root: Path | str):
    """Manifest entries (:mod:`limbkit.manifest`) of a derivative, without the state file."""
    return build_manifest(Path(out_root), exclude=frozenset({STATE_FILE}))


def install_derivative(staging: Path | str, out_root: Path | str) -> list[str]:
    """Install a derivative written into ``staging`` as ``out_root`` (:func:`limbkit.manifest.install_tree`).

    Files that agree by value with those already in ``out_root`` are kept; the state file is then brought up to
    date with the SHA-256 of what is installed, so the next run still skips what has not changed.
    """
    out = Path(out_root)
    changed = install_tree(Path(staging), out, exclude=frozenset({STATE_FILE}))
    state = read_state(out / STATE_FILE, STATE_VERSION)
    if state:
        renamed = {}
        for entry in state.get("calibrations", {}).values():
            if entry.get("file") and (out / entry["file"]).is_file():
                renamed[entry.get("sha256")] = entry["sha256"] = sha256_file(out / entry["file"])
        for entry in state.get("outputs", {}).values():
            if entry.get("calibration_sha256") in renamed:
                entry["calibration_sha256"] = renamed[entry["calibration_sha256"]]
            entry["files"] = {
                rel: sha256_file(out / rel) if (out / rel).is_file() else sha
                for rel, sha in entry.get("files", {}).items()
            }
        _write_json(out / STATE_FILE, state)
    return changed


def compare_derivative_manifest(out_root: Path | str, expected) -> list[str]:
    """Differences between a derivative and its manifest (the state file is not compared)."""
    return compare_manifest(Path(out_root), expected, exclude=frozenset({STATE_FILE}))
