"""``limbkit record --protocol`` and what ``limbkit calibrate`` makes of its recordings (SIMULATED data).

The device twins play the simulated six-position session (its own order of faces). They run here with
``realtime=False`` behind :class:`ScheduledReader`, which releases sample ``k`` when the test's clock reaches
``start + k / rate`` and stamps it with that time; the recorder is given the same clock (``record(clock=...)``),
which runs :data:`SPEED` times faster than the host's. So what is recorded, which faces the guide accepts and
the events it writes depend only on the sample counter, never on how fast the host runs; host-time limits only
stop a test that would otherwise hang.

Physical truths checked on the calibrated recordings: at rest the specific force is g (|a| = 9.81 m/s^2) and
the angular rate is zero, on every rest of the session (not only the six faces the calibration used).
"""

from __future__ import annotations

import json
import math
import re
import shutil
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from limbkit.calibration import CalibrationError
from limbkit.calibration import dataset as ds
from limbkit.calibration.segments import detect_static_segments
from limbkit.devices.guide import ProtocolGuide
from limbkit.devices.reader import Reader, Sample
from limbkit.devices.recorder import OpenDevice, RecordError, record
from limbkit.frames import GRAVITY_MPS2
from limbkit.pipeline import calibrate as driver
from limbkit.recording import read_recording, restamp_recording

SPEED = 25.0
"""How much faster than the host's clock the test clock runs."""
GUARD_S = 25.0 * 600
"""Longest recording in the test clock: ten minutes of the host's."""
ACC_TOLERANCE_MPS2 = 0.05
"""|a| at rest after a six-position calibration: within 0.5 % of g (the twins' accelerometer noise averaged
over a rest is below 0.01 m/s^2; what is left is the cross-axis error the paper's diagonal model ignores)."""
GYRO_REST_TOLERANCE_RADPS = math.radians(0.3)
"""Gyro at rest after calibration: the offset of the same power-up is removed, leaving noise and drift."""


def fast_clock() -> float:
    return SPEED * time.monotonic()


class ScheduledReader(Reader):
    """A device reader over a twin that answers at once, releasing sample k at ``start + k / rate`` (test clock)."""

    def __init__(self, inner: Reader, clock=fast_clock) -> None:
        super().__init__(inner.transport)
        self.inner, self.clock = inner, clock
        self.device, self.counter_modulus = inner.device, inner.counter_modulus
        self.manufacturer, self.model_name = inner.manufacturer, inner.model_name
        self._buffer: list = []
        self.k = 0
        self.start = None

    def configure(self) -> None:
        self.inner.configure()
        self.rate_hz, self.info, self.stats = self.inner.rate_hz, self.inner.info, self.inner.stats
        self.model_name = self.inner.model_name
        self.start = self.clock()

    def channels(self):
        return self.inner.channels()

    def poll(self, timeout_s: float):
        time.sleep(timeout_s / 10)
        now = self.clock()
        due = int((now - self.start) * self.rate_hz) + 1
        out = []
        while self.k < due:
            while not self._buffer:
                self._buffer.extend(self.inner.poll(0.0))
            sample = self._buffer.pop(0)
            out.append(Sample(self.start + self.k / self.rate_hz, sample.values, sample.counter, sample.missed))
            self.k += 1
        return out

    def close(self) -> None:
        self.inner.close()


def twin_device(kind: str) -> OpenDevice:
    if kind == "psmove":
        from limbkit.devices.psmove_reader import PSMoveReader
        from limbkit.devices.twins.psmove import PSMoveTwin

        twin = PSMoveTwin(realtime=False)
        reader = PSMoveReader(twin)
    else:
        from limbkit.devices.twins.wiimote import WiimoteTwin
        from limbkit.devices.wiimote_reader import WiimoteReader

        twin = WiimoteTwin(realtime=False)
        reader = WiimoteReader(twin)
    return OpenDevice(
        ScheduledReader(reader),
        kind,
        True,
        f"{kind} twin, scheduled (test)",
        twin=twin,
        provenance={"generator": "limbkit.sim", "twin": f"sim-{kind}"},
    )


@pytest.fixture(scope="module")
def session(tmp_path_factory):
    """A guided six-position session of a PS Move and a Wii Remote twin (SIMULATED), recorded once."""
    root = tmp_path_factory.mktemp("guided") / "raw"
    guide = ProtocolGuide("six-position", display=False)
    # The recording ends when both devices have completed the protocol (a count of samples); the duration, in
    # the test clock, only guards against a hang: a busy host delivers the scheduled samples late, not fewer.
    result = record(
        [twin_device("psmove"), twin_device("wiimote")],
        GUARD_S,
        root,
        protocol=guide,
        clock=fast_clock,
        placements=["psmove1=forearm", "wiimote1=upperarm,x=distal,z=lateral"],
    )
    return root, result, guide


def motion_files(root: Path) -> dict[str, Path]:
    return {p.name.split("tracksys-")[1].split("_")[0]: p for p in sorted(root.glob("sub-*/motion/*_motion.tsv"))}


def rests_of(recording, point):
    """Static segments of a calibrated recording (its own rests), found from the data."""
    acc = recording.vectors(point, "acc")
    gyr = recording.vectors(point, "gyr")
    segments = detect_static_segments(gyr, acc, recording.fs_hz, min_duration_s=2.0)
    # the six faces and the first rest; the recording stops as soon as the last face has been held, so its rest
    # may be too short to be found again
    assert len(segments) >= 5
    return segments


def check_rests(recording, point, acc_tolerance, gyro_tolerance=GYRO_REST_TOLERANCE_RADPS):
    worst_acc, worst_gyr = 0.0, 0.0
    for segment in rests_of(recording, point):
        worst_acc = max(worst_acc, abs(float(np.linalg.norm(segment.mean_acc)) - GRAVITY_MPS2))
        worst_gyr = max(worst_gyr, float(np.linalg.norm(segment.mean_gyr)))
    assert worst_acc <= acc_tolerance, (point, worst_acc)
    if gyro_tolerance is not None:
        assert worst_gyr <= gyro_tolerance, (point, worst_gyr)
    return worst_acc, worst_gyr


# -- the guided recording ---------------------------------------------------------------------------------------


def test_guided_six_position_writes_every_face_as_an_event(session):
    root, result, guide = session
    assert result.ok()
    files = motion_files(root)
    assert set(files) == {"psmove1", "wiimote1"}
    for tracksys, path in files.items():
        assert "_task-sixpos_" in path.name
        recording = read_recording(path)
        events = recording.events
        poses = events[events["trial_type"].str.startswith("pose_")]
        assert sorted(poses["trial_type"]) == sorted(f"pose_{p}" for p in ds.POSES)
        assert (poses["duration"] >= 3.0 - 0.65).all()  # held at least hold_s, less the trims
        assert list(events["onset"]) == sorted(events["onset"])
        levels = json.loads(path.with_name(path.name.replace("_motion.tsv", "_events.json")).read_text())
        assert "pose_x_up" in levels["trial_type"]["Levels"]
        assert guide.devices[tracksys].complete
        # the faces are where gravity says: each pose event's mean acceleration is along its axis
        point = tracksys
        acc = recording.vectors(point, "acc").astype(float)
        centre = (acc.max(axis=0) + acc.min(axis=0)) / 2
        for _, row in poses.iterrows():
            mask = (recording.time >= row.onset) & (recording.time < row.onset + row.duration)
            mean = acc[mask].mean(axis=0) - centre
            axis, direction = row.trial_type[5:].split("_")
            j = "xyz".index(axis)
            assert np.argmax(np.abs(mean)) == j and np.sign(mean[j]) == (1 if direction == "up" else -1)


def test_placement_is_written_and_carried_into_the_calibrated_derivative(session, tmp_path):
    from limbkit.placement import placement_of

    root, _, _ = session
    out = tmp_path / "calibrated"
    driver.calibrate_dataset(root, out, jobs=1, progress=False)
    for tracksys, segment in (("psmove1", "forearm"), ("wiimote1", "upperarm")):
        raw = read_recording(motion_files(root)[tracksys])
        assert set(raw.channels.loc[raw.channels["name"] != "time", "placement"]) == {placement_of(raw).text()}
        assert raw.meta["limbkit"]["placement"]["segment"] == segment
        calibrated = read_recording(motion_files(out)[tracksys])
        assert placement_of(calibrated) == placement_of(raw)
        assert calibrated.meta["limbkit"]["placement"] == raw.meta["limbkit"]["placement"]
    assert placement_of(read_recording(motion_files(out)["wiimote1"])).sensor_x == "distal"


def test_the_guided_session_calibrates_to_g_and_zero_rate_at_every_rest(session, tmp_path):
    root, _, _ = session
    out = tmp_path / "calibrated"
    report = driver.calibrate_dataset(root, out, jobs=1, progress=False)
    measured = {}
    for tracksys in ("psmove1", "wiimote1"):
        calibration = json.loads((out / report.calibrations[f"tracksys-{tracksys}"]).read_text())
        assert calibration["method"] == "paper" and "_task-sixpos_" in calibration["source_recording"]
        calibrated = read_recording(motion_files(out)[tracksys])
        measured[tracksys] = check_rests(calibrated, tracksys, ACC_TOLERANCE_MPS2)
    # the PS Move has a magnetometer and no magcal recording: calibrated without it, and said so
    psmove = read_recording(motion_files(out)["psmove1"])
    assert list(psmove.meta["limbkit"]["uncalibrated_sensors"]) == ["mag"]
    assert set(psmove.channels.loc[psmove.channels["type"] == "MAGN", "raw_units"]) == {"count"}
    assert "mag" not in json.loads((out / report.calibrations["tracksys-psmove1"]).read_text())["sensors"]
    assert any("psmove1: mag: NOT calibrated" in w for w in report.warnings)
    assert "NOT calibrated" in report.format()
    print("six-position |a| - g worst, gyro worst (rad/s):", measured)


def _strip_events(root: Path) -> None:
    for path in root.glob("sub-*/motion/*_events.*"):
        path.unlink()
    _restamp(root)


def _restamp(root: Path) -> None:
    """Record the edited files as the recordings' content (the edits here are on purpose)."""
    for path in root.glob("sub-*/motion/*_motion.tsv"):
        restamp_recording(path)


def test_calibration_without_events_detects_the_faces(session, tmp_path):
    root, _, _ = session
    raw = tmp_path / "raw"
    shutil.copytree(root, raw)
    _strip_events(raw)
    out = tmp_path / "calibrated"
    driver.calibrate_dataset(raw, out, jobs=1, progress=False)
    for tracksys in ("psmove1", "wiimote1"):
        calibrated = read_recording(motion_files(out)[tracksys])
        check_rests(calibrated, tracksys, ACC_TOLERANCE_MPS2)


def _truncate(path: Path, end_s: float) -> None:
    lines = path.read_text().splitlines()
    kept = [lines[0]] + [line for line in lines[1:] if float(line.split("\t")[0]) < end_s]
    path.write_text("\n".join(kept) + "\n")


def test_a_six_position_recording_missing_a_face_is_named_with_its_file(session, tmp_path):
    root, _, _ = session
    raw = tmp_path / "raw"
    shutil.copytree(root, raw)
    _strip_events(raw)
    path = motion_files(raw)["psmove1"]
    recording = read_recording(motion_files(root)["psmove1"])
    events = recording.events.set_index("trial_type")
    last = max((p for p in events.index if p.startswith("pose_")), key=lambda p: events.loc[p, "onset"])
    _truncate(path, float(events.loc[last, "onset"]) - 1.0)  # the last face is never reached
    restamp_recording(path)
    for other in raw.glob("sub-*/motion/*wiimote1*"):
        other.unlink()
    with pytest.raises(CalibrationError) as error:
        driver.calibrate_dataset(raw, tmp_path / "out", jobs=1, progress=False)
    message = str(error.value)
    assert path.name in message and "task 'sixpos'" in message
    assert f"pose {last[5:]} is missing" in message


# -- factory calibration ----------------------------------------------------------------------------------------


def test_factory_fallback_gives_g_within_the_factory_tolerance(session, tmp_path):
    """A recording that is not a calibration session (task 'reach', no events, the faces not all there)."""
    from limbkit.devices.factory import FACTORY_TOLERANCE_MPS2

    root, _, _ = session
    raw = tmp_path / "raw"
    shutil.copytree(root, raw)
    _strip_events(raw)
    for path in list(raw.glob("sub-*/motion/*")):
        target = path.with_name(path.name.replace("task-sixpos", "task-reach"))
        path.rename(target)
        if target.name.endswith("_motion.tsv"):
            _truncate(target, 45.0)  # three or four faces, not six
        if target.name.endswith("_motion.json"):
            meta = json.loads(target.read_text())
            meta["TaskName"] = "reach"
            target.write_text(json.dumps(meta))
    _restamp(raw)
    scans = next(raw.glob("sub-*/*_scans.tsv"))
    scans.write_text(scans.read_text().replace("task-sixpos", "task-reach"))
    out = tmp_path / "calibrated"
    report = driver.calibrate_dataset(raw, out, jobs=1, progress=False)
    text = report.format()
    measured = {}
    for tracksys in ("psmove1", "wiimote1"):
        calibration = json.loads((out / report.calibrations[f"tracksys-{tracksys}"]).read_text())
        assert calibration["method"] == "factory"
        assert all(s["method"].startswith("factory calibration:") for s in calibration["sensors"].values())
        assert f"tracksys-{tracksys}: calibrated from the device's factory calibration" in text
        calibrated = read_recording(motion_files(out)[tracksys])
        assert calibrated.meta["limbkit"]["calibration_source"] == "factory"
        descriptions = calibrated.channels.loc[calibrated.channels["type"] == "ACCEL", "description"]
        assert all("factory calibration" in d for d in descriptions)
        acc = calibrated.vectors(tracksys, "acc")
        gyr = calibrated.vectors(tracksys, "gyr")
        segments = detect_static_segments(gyr, acc, calibrated.fs_hz, min_duration_s=2.0)
        assert len(segments) >= 3
        errors = [abs(float(np.linalg.norm(s.mean_acc)) - GRAVITY_MPS2) for s in segments]
        measured[tracksys] = (max(errors), max(float(np.linalg.norm(s.mean_gyr)) for s in segments))
        assert max(errors) <= FACTORY_TOLERANCE_MPS2[tracksys.rstrip("1")], (tracksys, errors)
        # a factory gyro bias is not this power-up's: rest rates stay small, not zero (the twins' turn-on bias)
        assert measured[tracksys][1] <= math.radians(1.0)
    print("factory |a| - g worst, gyro worst (rad/s):", measured)


def test_a_factory_blob_that_does_not_decode_is_refused(session, tmp_path):
    root, _, _ = session
    raw = tmp_path / "raw"
    shutil.copytree(root, raw)
    _strip_events(raw)
    for path in list(raw.glob("sub-*/motion/*wiimote1*")):
        path.unlink()
    for path in list(raw.glob("sub-*/motion/*")):
        path.rename(path.with_name(path.name.replace("task-sixpos", "task-reach")))
    motion = motion_files(raw)["psmove1"]
    _truncate(motion, 20.0)
    sidecar = motion.with_name(motion.name.replace("_motion.tsv", "_motion.json"))
    meta = json.loads(sidecar.read_text())
    meta["limbkit"]["device_info"]["calibration_blob"] = "20" + meta["limbkit"]["device_info"]["calibration_blob"][2:]
    sidecar.write_text(json.dumps(meta))
    restamp_recording(motion)
    with pytest.raises(CalibrationError) as error:
        driver.calibrate_dataset(raw, tmp_path / "out", jobs=1, progress=False)
    message = str(error.value)
    assert sidecar.name in message and "field limbkit.device_info.calibration_blob does not decode" in message
    assert "expected the block-0 header" in message


# -- bad requests -------------------------------------------------------------------------------------------------


def test_an_unknown_protocol_is_refused_with_the_known_ones(tmp_path):
    with pytest.raises(
        RecordError,
        match=r"--protocol 'seven-position' does not exist; known protocols: "
        r"six-position, turn360",
    ):
        record(["sim-psmove"], 1.0, tmp_path, protocol="seven-position")
    assert not (tmp_path / "sub-01").exists()


@pytest.mark.parametrize(
    "placement, message",
    [
        ("psmove1", r"must be TRACKSYS=SEGMENT"),
        ("psmove1=elbow", r"unknown segment 'elbow'"),
        ("psmove1=forearm,x=up", r"unknown direction 'up'"),
        ("mtx1=forearm", r"unknown tracksys 'mtx1'; this recording's devices are psmove1"),
    ],
)
def test_a_placement_that_does_not_parse_is_refused_before_anything_is_written(tmp_path, placement, message):
    with pytest.raises(RecordError, match=message):
        record(["sim-psmove"], 1.0, tmp_path / "out", placements=[placement])
    assert not (tmp_path / "out").exists()


def test_protocol_options_are_checked():
    from limbkit.devices.guide import ProtocolError

    with pytest.raises(ProtocolError, match="hold_s must be a positive number"):
        ProtocolGuide("six-position", hold_s=0, display=False)


# -- the 360 deg turn ---------------------------------------------------------------------------------------------

TURN_FS = 100.0
GYRO_GAIN = 1.03
"""The simulated gyro reads 3 % high: its output in nominal deg/s is 1.03 x the true rate, plus an offset."""
GYRO_OFFSET_DEG_S = np.array([0.4, -0.3, 0.5])


def _min_jerk_turn(angle_rad: float, seconds: float) -> np.ndarray:
    """Rate (rad/s) of a minimum-jerk turn by ``angle_rad`` in ``seconds`` (its integral is the angle)."""
    tau = (np.arange(int(seconds * TURN_FS)) + 0.5) / (seconds * TURN_FS)
    return angle_rad / seconds * 30 * tau**2 * (1 - tau) ** 2


def turn_table_session(turns=((np.pi, 3.0), (2 * np.pi, 4.0)), rest_s=4.0, seed=1):
    """A device flat on a table (z up), turned about the vertical by each angle in turn, resting between.

    Raw accelerometer counts (1000 counts per g, z up), gyro in nominal deg/s (3 % high, offset), noise added.
    """
    from limbkit.recording import Recording

    rng = np.random.default_rng(seed)
    rate = [np.zeros(int(rest_s * TURN_FS))]
    for angle, seconds in turns:
        rate += [_min_jerk_turn(angle, seconds), np.zeros(int(rest_s * TURN_FS))]
    rate_z = np.concatenate(rate)
    n = len(rate_z)
    true = np.column_stack([np.zeros(n), np.zeros(n), rate_z])
    gyr = np.degrees(true) * GYRO_GAIN + GYRO_OFFSET_DEG_S + rng.normal(0, 0.05, (n, 3))
    acc = np.round(np.array([0.0, 0.0, 1000.0]) + rng.normal(0, 2.0, (n, 3)))
    names = [f"dev1_{k}_{a}" for k in ("acc", "gyr") for a in "xyz"]
    samples = pd.DataFrame(
        np.column_stack([acc, gyr]), columns=names, index=pd.Index(np.arange(n) / TURN_FS, name="time")
    )
    channels = pd.DataFrame(
        {
            "name": names,
            "component": list("xyz") * 2,
            "type": ["ACCEL"] * 3 + ["GYRO"] * 3,
            "tracked_point": ["dev1"] * 6,
            "units": ["n/a"] * 3 + ["deg/s"] * 3,
            "reference_frame": ["local"] * 6,
            "raw_units": ["count"] * 3 + ["n/a"] * 3,
        }
    )
    meta = {"SamplingFrequency": TURN_FS, "TaskName": "turn360", "limbkit": {"device": "test", "synthetic": True}}
    return Recording(samples, channels, meta, pd.DataFrame(columns=["onset", "duration", "trial_type"]), "dev1")


def _guide_events(recording, guide):
    guide.attach("dev1", list(recording.samples.columns), recording.channels, "test", {}, recording.fs_hz)
    rows = recording.samples.to_numpy().tolist()
    times = recording.time.tolist()
    events = []
    for start in range(0, len(rows), 37):  # batches of samples, as a reader delivers them
        events += guide.feed("dev1", list(zip(times[start : start + 37], rows[start : start + 37], strict=True)))
    events += guide.finish("dev1")
    return pd.DataFrame(events)


def test_turn360_guide_refuses_a_half_turn_and_takes_the_full_one():
    recording = turn_table_session()
    guide = ProtocolGuide("turn360", display=False)
    events = _guide_events(recording, guide)
    assert list(events.sort_values("onset")["trial_type"]) == ["rest", "turn360_z", "rest"]
    # 180 deg read 3 % high (185 deg), less the slow start of the turn that is still under the rest threshold
    assert any(re.search(r"that turn came to 18\d deg about the vertical, not 360", m) for m in guide.messages)
    turn = events[events["trial_type"] == "turn360_z"].iloc[0]
    # the turn event holds the whole second turn: 4 s rest + 3 s + 4 s rest before it starts
    assert turn["onset"] <= 11.0 and turn["onset"] + turn["duration"] >= 15.0
    assert guide.devices["dev1"].complete


def test_turn360_gives_the_vertical_gyro_scale_from_the_known_angle():
    recording = turn_table_session()
    guide = ProtocolGuide("turn360", display=False)
    events = _guide_events(recording, guide)
    recording.events = events
    (measured,) = ds.measure_turn360(recording)
    assert measured.axis == 2 and measured.kind == "turn360"
    # sensitivity in nominal deg/s per true rad/s: 1.03 x 180/pi; a turn is 2 pi whatever its speed profile
    expected = GYRO_GAIN * 180.0 / np.pi
    assert measured.sensitivity == pytest.approx(expected, rel=2e-3)


def test_a_turn_about_a_tilted_axis_or_without_rests_is_refused():
    recording = turn_table_session(turns=((2 * np.pi, 4.0),))
    guide = ProtocolGuide("turn360", display=False)
    recording.events = _guide_events(recording, guide)
    without_rests = recording.events[recording.events["trial_type"] != "rest"]
    recording.events = without_rests
    with pytest.raises(CalibrationError, match="no 'rest' events"):
        ds.measure_turn360(recording)
    recording = turn_table_session(turns=((2 * np.pi, 4.0),))
    recording.events = _guide_events(recording, ProtocolGuide("turn360", display=False))
    recording.events["trial_type"] = recording.events["trial_type"].replace({"turn360_z": "turn360_x"})
    with pytest.raises(CalibrationError, match="names axis x but the device turned about z"):
        ds.measure_turn360(recording)


def test_the_command_line_names_a_bad_protocol_and_a_bad_placement(tmp_path, capsys):
    from limbkit import cli

    assert (
        cli.main(
            [
                "record",
                "--device",
                "sim-psmove",
                "--duration",
                "1",
                "--out",
                str(tmp_path / "a"),
                "--protocol",
                "eight-position",
            ]
        )
        == 1
    )
    assert "--protocol 'eight-position' does not exist" in capsys.readouterr().err
    assert (
        cli.main(
            [
                "record",
                "--device",
                "sim-psmove",
                "--duration",
                "1",
                "--out",
                str(tmp_path / "b"),
                "--placement",
                "psmove2=forearm",
            ]
        )
        == 1
    )
    assert "unknown tracksys 'psmove2'" in capsys.readouterr().err
