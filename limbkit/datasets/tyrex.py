"""tyrex (Michel et al. 2017, tyrex-team/benchmarks-attitude-smartphones): the smartphone recordings (Android text
files, iOS Core Motion files) beside a Qualisys rigid body, loaded into a :class:`~limbkit.recording.Session`
(:func:`load_tyrex_recording`), and which folders of a copy are loadable (:func:`tyrex_survey`).

Frames: every orientation limbkit returns is R_GS in NWU. The Qualisys rigid body refers to the lab frame of the
motion capture, which is neither the earth frame nor the phone frame: it is returned as it is (reference frame
"qualisys"), and the two constant rotations are estimated by :mod:`limbkit.benchmark`.
"""

from __future__ import annotations

import configparser
import logging
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.io import loadmat

from limbkit import frames
from limbkit.datasets.load_report import is_number, read_text_lines
from limbkit.devices import phone as phone_files
from limbkit.recording import Recording, Session

_LOG = logging.getLogger(__package__)  # "limbkit.datasets", the logger the docstrings name

TYREX_PHONE_STREAMS = ("acc", "gyr", "mag", "ori")
"""Streams of a tyrex recording that become channels of the ``phone`` recording (``ori``: Android's rotation vector)."""

TYREX_RECORDING_FILES = (
    "accelerometer.txt",
    "gyroscope-calibrated.txt",
    "magnetometer-calibrated.txt",
    "rotation-vector.txt",
    "timeAlignment.txt",
)
"""Files of an ``android/<recording>/`` folder that :func:`load_tyrex_recording` needs (beside the Qualisys export
``qualisys/<recording>.mat``). The calibration sessions of the dataset (``calib_*``) have no ``timeAlignment.txt``:
they were not recorded beside the motion capture."""

TYREX_IOS_RECORDING_FILES = (
    "accelerometer.txt",
    "gyroscope.txt",
    "magnetometer-calibrated.txt",
    "attitude.txt",
    "description.txt",
    "timeAlignment.txt",
)
"""Files of an ``ios/<recording>/`` folder that :func:`load_tyrex_recording` needs (beside the Qualisys export)."""

STANDARD_GRAVITY_M_S2 = 9.80665
"""The conversion of Core Motion's accelerations (in g) to m/s^2."""

# The iOS files (iPhone 4S, Core Motion), each line "time value...", space-separated, time in s on the phone's
# clock since boot; description.txt gives BootTime, the clock reading at the start of the recording (the time
# origin of timeAlignment.txt, as the Android files' times start at 0). Checked on the two shared recordings:
#   accelerometer.txt  x y z in g, Core Motion's sign (a phone at rest face up reads z = -1 g): the specific force
#                      is MINUS the value; |a| at rest 1.009-1.013 g; about 90 Hz;
#   gyroscope.txt      x y z rad/s (device motion's rotation rate, bias-compensated), 107.5 Hz;
#   magnetometer-calibrated.txt  x y z uT and Core Motion's calibration accuracy (-1 uncalibrated, 0 low,
#                      1 medium, 2 high), 107.5 Hz; |B| 40-42 uT (magnetometer.txt is the raw field, offsets
#                      of about 600 uT, 38 Hz, not used);
#   attitude.txt       w x y z, the rotation taking device-frame vectors into Core Motion's reference frame, which
#                      is x magnetic north, z up (i.e. NWU): the specific force rotated by it averages +z (0.99-1.005
#                      g) and the calibrated field averages (0.47..0.54, 0.00, -0.84) -- north and down, no west
#                      part, dip 57-61 deg; read as x y z w, or inverted, neither holds.
# The device axes are Android's: x right, y up the screen, z out of the screen.


def _read_tyrex_columns(path: Path, n_values: int, *, min_values: int | None = None):
    """(time, values) of a tyrex text file with ``n_values`` numbers after the time (``min_values`` to accept
    fewer); ValueError names the file and the first bad line.
    """
    if not path.is_file():
        raise FileNotFoundError(f"tyrex sensor file not found: {path}")
    rows, width = [], None
    for number, line in enumerate(read_text_lines(path), start=1):
        fields = line.split()
        if not fields:
            continue
        if width is None:
            width = len(fields)
            low = 1 + (min_values if min_values is not None else n_values)
            if not low <= width <= 1 + n_values:
                raise ValueError(f"{path}, line {number}: {width} fields, expected the time and {n_values} values")
        if len(fields) != width:
            raise ValueError(f"{path}, line {number}: {len(fields)} fields, earlier lines have {width}")
        try:
            rows.append([float(v) for v in fields])
        except ValueError:
            bad = next(v for v in fields if not is_number(v))
            raise ValueError(f"{path}, line {number}: {bad!r} is not a number") from None
    if len(rows) < 2:
        raise ValueError(f"{path}: {len(rows)} samples, a recording needs at least 2")
    table = np.asarray(rows, dtype=float)
    if np.any(np.diff(table[:, 0]) <= 0):
        first = int(np.flatnonzero(np.diff(table[:, 0]) <= 0)[0])
        raise ValueError(
            f"{path}: time does not increase at sample {first + 2} ({table[first, 0]:g} s -> {table[first + 1, 0]:g} s)"
        )
    return table[:, 0], table[:, 1:]


def _read_tyrex_ios(folder: Path) -> dict:
    """The streams of an ``ios/<recording>/`` folder in limbkit's units and frames (see the notes above)."""
    description = folder / "description.txt"
    parser = configparser.ConfigParser(interpolation=None)
    try:
        parser.read_string(
            read_text_lines(description) and "\n".join(read_text_lines(description)), source=str(description)
        )
        boot_s = float(parser["Time"]["BootTime"])
    except (configparser.Error, KeyError, ValueError) as exc:
        raise ValueError(f"{description}: expected a [Time] section with BootTime = <seconds> ({exc})") from None
    alignment = folder / "timeAlignment.txt"
    fields = "\n".join(read_text_lines(alignment)).split()
    if len(fields) != 1 or not is_number(fields[0]):
        raise ValueError(f"{alignment}: expected one number (the phone-to-Qualisys offset in s), got {fields[:3]}")
    streams = {}
    t, values = _read_tyrex_columns(folder / "accelerometer.txt", 3)
    streams["acc"] = (t - boot_s, -STANDARD_GRAVITY_M_S2 * values)
    t, values = _read_tyrex_columns(folder / "gyroscope.txt", 3)
    streams["gyr"] = (t - boot_s, values)
    t, values = _read_tyrex_columns(folder / "magnetometer-calibrated.txt", 4, min_values=3)
    streams["mag"] = (t - boot_s, values[:, :3])
    accuracy = values[:, 3] if values.shape[1] == 4 else np.full(len(t), np.nan)
    t, values = _read_tyrex_columns(folder / "attitude.txt", 4)
    norms = np.linalg.norm(values, axis=1)
    if np.any(np.abs(norms - 1.0) > 1e-2):
        bad = int(np.flatnonzero(np.abs(norms - 1.0) > 1e-2)[0])
        raise ValueError(f"{folder / 'attitude.txt'}, sample {bad + 1}: |q| = {norms[bad]:.4f}, not a unit quaternion")
    streams["ori"] = (t - boot_s, values / norms[:, None])
    levels, counts = np.unique(accuracy[np.isfinite(accuracy)], return_counts=True)
    return {
        "streams": streams,
        "boot_time_s": boot_s,
        "time_alignment_s": float(fields[0]),
        "mag_accuracy_counts": {str(int(level)): int(n) for level, n in zip(levels, counts, strict=True)},
    }


def _interpolate_stream(target_s, time_s, values, *, max_gap_s: float, quaternion: bool = False):
    """``values`` (at ``time_s``) linearly interpolated at ``target_s``; NaN outside the stream and inside gaps
    longer than ``max_gap_s``. Quaternions are made sign-continuous first and renormalised after.
    """
    values = np.asarray(values, dtype=float)
    if quaternion:
        values = frames.quat_continuous(values)
    out = np.column_stack([np.interp(target_s, time_s, values[:, i]) for i in range(values.shape[1])])
    index = np.searchsorted(time_s, target_s)
    inside = (index > 0) & (index < len(time_s))
    before = time_s[np.clip(index - 1, 0, len(time_s) - 1)]
    after = time_s[np.clip(index, 0, len(time_s) - 1)]
    exact = np.isin(target_s, time_s)
    usable = exact | (inside & (after - before <= max_gap_s))
    out[~usable] = np.nan
    if quaternion:
        with np.errstate(invalid="ignore"):
            out /= np.linalg.norm(out, axis=1, keepdims=True)
    return out


def _read_qualisys_mat(path: Path):
    """Frame rate, rigid-body rotation matrices ``(N, 3, 3)`` (body to Qualisys frame), positions (N, 3) in mm,
    body name and the file's own time stamp, from a Qualisys Track Manager MATLAB export.
    """
    if not path.is_file():
        raise FileNotFoundError(f"Qualisys export not found: {path}")
    try:
        content = loadmat(path, squeeze_me=True, struct_as_record=False)
    except Exception as exc:
        raise ValueError(
            f"{path}: not a readable MATLAB file, perhaps truncated ({type(exc).__name__}: {exc})"
        ) from None
    structs = [v for k, v in content.items() if not k.startswith("__") and hasattr(v, "_fieldnames")]
    if len(structs) != 1:
        raise ValueError(f"{path}: expected one Qualisys export structure, found {len(structs)}")
    export = structs[0]
    for field in ("FrameRate", "Frames", "RigidBodies"):
        if field not in export._fieldnames:
            raise ValueError(f"{path}: the export has no field {field!r} (fields: {export._fieldnames})")
    bodies = export.RigidBodies
    for field in ("Rotations", "Positions"):
        if field not in bodies._fieldnames:
            raise ValueError(f"{path}: RigidBodies has no field {field!r}")
    rotations = np.asarray(bodies.Rotations, dtype=float)
    positions = np.asarray(bodies.Positions, dtype=float)
    n_frames = int(export.Frames)
    if rotations.shape != (9, n_frames) or positions.shape != (3, n_frames):
        raise ValueError(
            f"{path}: one rigid body of {n_frames} frames expected (Rotations 9 x N, Positions 3 x N), "
            f"got {rotations.shape} and {positions.shape}"
        )
    # The 9 values of a frame are the matrix in MATLAB's column-major order (checked on the data: the body rates
    # of that reading match the phone's gyroscope, the row-major reading does not).
    matrices = rotations.T.reshape(n_frames, 3, 3).transpose(0, 2, 1)
    return float(export.FrameRate), matrices, positions.T, str(getattr(bodies, "Name", "")), str(export.Timestamp)


def load_tyrex_recording(folder: Path | str, qualisys: Path | str | None = None):
    """One recording of the tyrex smartphone benchmark (Michel et al. 2017) as a :class:`~limbkit.recording.Session`.

    Parameters
    ----------
    folder : path
        ``<dataset>/android/<recording>/`` (the Android text files, read by
        :func:`limbkit.devices.phone.read_tyrex_android`) or ``<dataset>/ios/<recording>/`` (the iOS Core Motion
        files, recognised by their ``attitude.txt``; see the notes above :func:`_read_tyrex_ios`).
    qualisys : path, optional
        The Qualisys export; default ``<dataset>/qualisys/<recording>.mat``.

    Returns
    -------
    Session
        Subject ``tyrex``, task = the recording name without underscores; two recordings on the phone's clock
        (s from the start of the phone recording):

        * ``phone``, on the accelerometer's time stamps (about 200 Hz; ``SamplingFrequency`` their median rate):
          ``phone_acc_*`` (m/s^2), ``phone_gyr_*`` (rad/s, Android's calibrated gyroscope), ``phone_mag_*`` (uT,
          calibrated), ``phone_ori_*`` (Android's rotation vector as R_GS in **NWU**), the last three linearly
          interpolated onto those time stamps (quaternions sign-continuous, renormalised) and NaN inside gaps of
          their own stream longer than 3 of its median intervals (the undisturbed recording's gyroscope has one of
          24 s);
        * for an iOS recording the same channels, on the **gyroscope's** time stamps (107.5 Hz, the device-motion
          stream; the accelerometer's 90 Hz are interpolated): ``phone_acc_*`` the specific force in m/s^2 (Core
          Motion's g, sign reversed, times 9.80665), ``phone_gyr_*`` (rad/s), ``phone_mag_*`` (uT, Core Motion's
          calibrated field), ``phone_ori_*`` (Core Motion's attitude, already R_GS in **NWU**: x magnetic north,
          z up); times are the phone clock minus ``BootTime`` of ``description.txt``;
        * ``qualisys`` (60 Hz): ``rigidbody_ori_*`` (the body's rotation to the **Qualisys lab frame**, not the
          earth frame) and ``rigidbody_pos_*`` (m), its time stamps moved onto the phone's clock with the
          recording's ``timeAlignment.txt``: ``t_phone = t_qualisys - offset`` (the sign checked on the data: the
          angular rates of the two systems then coincide).

    Raises
    ------
    FileNotFoundError
        The folder, a needed sensor file or the Qualisys export is missing (named).
    ValueError
        A file is unreadable or truncated (named, with the line for text files).
    """
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"tyrex recording folder not found: {folder}")
    name = folder.name
    ios = (folder / "attitude.txt").is_file()
    needed = TYREX_IOS_RECORDING_FILES if ios else TYREX_RECORDING_FILES
    absent = [f for f in needed if not (folder / f).is_file()]
    if absent:
        raise FileNotFoundError(f"{folder}: missing {', '.join(absent)}")
    qualisys = Path(qualisys) if qualisys is not None else folder.parent.parent / "qualisys" / f"{name}.mat"
    if ios:
        return _tyrex_session(folder, qualisys, _read_tyrex_ios(folder), platform="ios")
    try:
        export = phone_files.read_tyrex_android(folder)
    except phone_files.DecodeError as exc:
        raise ValueError(str(exc)) from None
    streams = {
        kind: (np.asarray(export[kind].time_s, dtype=float), np.asarray(export[kind].values, dtype=float))
        for kind in ("acc", "gyr", "mag", "ori")
    }
    properties = export.meta.get("properties", {})
    return _tyrex_session(
        folder,
        qualisys,
        {
            "streams": streams,
            "time_alignment_s": float(export.meta["time_alignment_s"]),
            "device": properties.get("Device", {}),
            "ori_enu": True,
        },
        platform="android",
    )


def _tyrex_session(folder: Path, qualisys: Path, content: dict, *, platform: str):
    """The Session of one tyrex recording from its phone streams (limbkit units, ``ori`` R_GS in NWU) and its
    Qualisys export.
    """
    name = folder.name
    streams = content["streams"]
    offset_s = float(content["time_alignment_s"])
    base_kind = "acc" if platform == "android" else "gyr"
    time_s = streams[base_kind][0]
    if len(time_s) < 2 or np.any(np.diff(time_s) <= 0):
        raise ValueError(f"{folder}: the {base_kind} time stamps must increase")
    arrays = {("phone", base_kind): np.asarray(streams[base_kind][1], dtype=float)}
    gaps = {}
    for kind in ("acc", "gyr", "mag", "ori"):
        if kind == base_kind:
            continue
        t, values = streams[kind]
        step = float(np.median(np.diff(t)))
        arrays[("phone", kind)] = _interpolate_stream(time_s, t, values, max_gap_s=3.0 * step, quaternion=kind == "ori")
        long_gaps = np.flatnonzero(np.diff(t) > 3.0 * step)
        gaps[kind] = [[float(t[i]), float(t[i + 1])] for i in long_gaps]
    if content.get("ori_enu"):  # Android's rotation vector refers to ENU: converted after the interpolation
        arrays[("phone", "ori")] = frames.quat_nwu_from_enu(arrays[("phone", "ori")])
    arrays = {key: arrays[key] for key in (("phone", k) for k in ("acc", "gyr", "mag", "ori"))}
    fs_phone = float(1.0 / np.median(np.diff(time_s)))
    task = "".join(ch for ch in name if ch.isalnum()) or "recording"
    others = ", ".join(k for k in ("acc", "gyr", "mag", "ori") if k != base_kind)
    meta_phone = {
        "limbkit": {
            "synthetic": False,
            "dataset": "tyrex",
            "recording": name,
            "platform": platform,
            "device": content.get("device", {}) if platform == "android" else {"Model": name.split("_")[1]},
            "time_alignment_s": offset_s,
            "stream_gaps_s": gaps,
            "resampled": f"{others} linearly interpolated onto the "
            f"{'accelerometer' if base_kind == 'acc' else 'gyroscope'} time stamps",
            "own_fusion": "Android rotation vector"
            if platform == "android"
            else "Core Motion attitude (x magnetic north, z up)",
            "source": str(folder.name),
        }
    }
    if platform == "ios":
        meta_phone["limbkit"].update(
            {
                "boot_time_s": content["boot_time_s"],
                "mag_accuracy_counts": content["mag_accuracy_counts"],
                "units_converted": "acc: Core Motion g with the sign reversed (specific force) times 9.80665 m/s^2",
            }
        )
    phone = Recording.from_arrays(
        "phone",
        fs_phone,
        time_s,
        arrays,
        units={"acc": "m/s^2", "gyr": "rad/s", "mag": "uT", "ori": "n/a"},
        reference_frame={"acc": "local", "gyr": "local", "mag": "local", "ori": "global"},
        meta=meta_phone,
        task_name=task,
    )
    rate_hz, matrices, positions_mm, body, stamp = _read_qualisys_mat(qualisys)
    valid = np.isfinite(matrices).all(axis=(1, 2))
    q_body = np.full((len(matrices), 4), np.nan)
    if valid.any():
        q_body[valid] = frames.quat_continuous(frames.quat_from_matrix(matrices[valid]))
    t_qualisys = np.arange(len(matrices)) / rate_hz - offset_s
    meta_q = {
        "limbkit": {
            "synthetic": False,
            "dataset": "tyrex",
            "recording": name,
            "rigid_body": body,
            "qualisys_timestamp": stamp,
            "time_alignment_s": offset_s,
            "source": qualisys.name,
        }
    }
    qualisys_recording = Recording.from_arrays(
        "qualisys",
        rate_hz,
        t_qualisys,
        {("rigidbody", "ori"): q_body, ("rigidbody", "pos"): positions_mm / 1000.0},
        units={"ori": "n/a", "pos": "m"},
        reference_frame="qualisys",
        meta=meta_q,
        task_name=task,
    )
    qualisys_recording.channels_sidecar = {
        "reference_frame": {
            "Levels": {
                "qualisys": {
                    "Description": "The Qualisys lab frame of the motion capture (z up as calibrated, heading "
                    "arbitrary): neither the earth frame nor the phone frame"
                }
            }
        }
    }
    return Session(subject="tyrex", task=task, recordings={"phone": phone, "qualisys": qualisys_recording})


@dataclass(frozen=True)
class TyrexSurvey:
    """What a tyrex dataset copy holds, as :func:`tyrex_survey` found it.

    Attributes
    ----------
    recordings : tuple of Path
        The ``android/<recording>/`` and ``ios/<recording>/`` folders :func:`load_tyrex_recording` can load (every
        file of :data:`TYREX_RECORDING_FILES`, resp. :data:`TYREX_IOS_RECORDING_FILES`, and the Qualisys export
        present): the Android ones sorted, then the iOS ones sorted.
    skipped : tuple of (str, str)
        Every other recording folder, as ``("<platform>/<folder>", reason)``: the calibration sessions (no
        motion capture), recordings without a needed file or their Qualisys export.
    """

    recordings: tuple[Path, ...]
    skipped: tuple[tuple[str, str], ...]

    def note(self) -> str:
        """One line per skipped folder with the reason; empty when nothing was skipped."""
        if not self.skipped:
            return ""
        lines = [f"tyrex: {len(self.skipped)} folder(s) skipped (not loadable as benchmark recordings):"]
        lines += [f"  - {folder}: {reason}" for folder, reason in self.skipped]
        return "\n".join(lines)


TYREX_REGISTERED_RECORDINGS: tuple[str, ...] = ("Guillaume_Nexus5_Dist_AR", "Guillaume_Nexus5_NoDist_AR")
"""The recordings the stored smartphone benchmark results cover (notebook 10's default): the first two the
registry listed. The registry (``DATASETS["tyrex"]``, what :func:`fetch` downloads) now holds more (Android and
iOS recordings, calibration sessions); scoring them is asked for by name (``TYREX_RECORDINGS``)."""


def _tyrex_problem(folder: Path, needed: tuple[str, ...]) -> str | None:
    """Why :func:`load_tyrex_recording` cannot load ``folder`` (with its default Qualisys export), or None."""
    problems = []
    if folder.name.startswith("calib_"):
        problems.append("a sensor calibration session, not a benchmark recording")
    absent = [f for f in needed if not (folder / f).is_file()]
    if absent:
        problems.append(f"no {', '.join(absent)}")
    qualisys = folder.parent.parent / "qualisys" / f"{folder.name}.mat"
    if not qualisys.is_file():
        problems.append(f"no Qualisys export qualisys/{qualisys.name}")
    return "; ".join(problems) or None


def tyrex_survey(root: Path | str) -> TyrexSurvey:
    """The loadable recordings of a tyrex dataset copy, and every other recording folder with why it was skipped.

    Loadable: an ``android/<recording>/`` folder holding every file of :data:`TYREX_RECORDING_FILES`, or an
    ``ios/<recording>/`` folder holding every file of :data:`TYREX_IOS_RECORDING_FILES`, whose Qualisys export
    ``qualisys/<recording>.mat`` exists, and that is not a calibration session (``calib_*``: recorded without
    the motion capture, no time alignment, nothing to score against). Skipped, with the reason: the calibration
    sessions and the folders missing a needed file or their export. Only existence is checked: a present but
    broken file is reported when it is loaded.

    Raises
    ------
    FileNotFoundError
        ``root`` has neither an ``android/`` nor an ``ios/`` sub-folder.
    """
    root = Path(root)
    android, ios = root / "android", root / "ios"
    if not android.is_dir() and not ios.is_dir():
        raise FileNotFoundError(f"tyrex folder has no android/ sub-folder (nor ios/): {root}")
    recordings, skipped = [], []
    for platform, needed in (("android", TYREX_RECORDING_FILES), ("ios", TYREX_IOS_RECORDING_FILES)):
        base = root / platform
        if not base.is_dir():
            continue
        for folder in sorted(p for p in base.iterdir() if p.is_dir()):
            problem = _tyrex_problem(folder, needed)
            if problem is None:
                recordings.append(folder)
            else:
                skipped.append((f"{platform}/{folder.name}", problem))
    return TyrexSurvey(recordings=tuple(recordings), skipped=tuple(skipped))


def tyrex_recordings(root: Path | str, *, log: Callable[[str], None] | None = None) -> list[Path]:
    """The recording folders of a tyrex dataset copy that :func:`load_tyrex_recording` can load, sorted.

    The other folders (calibration sessions, recordings without a needed file or export) are left out;
    what was left out and why is logged (logger ``limbkit.datasets``, level INFO) and passed to ``log`` when given.
    :func:`tyrex_survey` returns both lists.
    """
    survey = tyrex_survey(root)
    if survey.skipped:
        note = survey.note()
        _LOG.info(note)
        if log is not None:
            log(note)
    return list(survey.recordings)
