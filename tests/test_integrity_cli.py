"""Integrity of ``limbkit record`` / ``limbkit repair`` / ``limbkit fetch-data`` and of the command line as a whole:
one writer per output, ordinary mistakes as one ``error:`` line (never a traceback), no folders left by a failed
start, nothing lost to a full disk, a kill or a bad download."""

import errno
import hashlib
import http.client
import io
import json
import os
import signal
import ssl
import subprocess
import sys
import time
from pathlib import Path

import pytest

from limbkit import cli, datasets
from limbkit.datasets import DATASETS, DatasetDownloadError, DatasetFile, DatasetInfo, fetch, verify
from limbkit.devices.recorder import RecordError, record, repair
from limbkit.devices.transport import read_capture
from limbkit.recording import read_recording

LIMBKIT = [sys.executable, "-m", "limbkit.cli"]
MOTION = Path("sub-01") / "motion"
CAPTURES = Path("sourcedata") / "sub-01" / "motion"


def _tree(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*")) if folder.exists() else None


def _scans(root):
    lines = (root / "sub-01" / "sub-01_scans.tsv").read_text().splitlines()
    header = lines[0].split("\t")
    return {row["filename"]: row for row in (dict(zip(header, line.split("\t"), strict=True)) for line in lines[1:])}


def _one_error_line(stderr):
    lines = [line for line in stderr.splitlines() if line.strip() and not line.startswith("[")]
    assert "Traceback" not in stderr, stderr
    assert len(lines) == 1 and lines[0].startswith("error: "), stderr
    return lines[0]


# --- 1. two recorders into one folder ----------------------------------------------------------------------


@pytest.mark.slow
def test_two_concurrent_recorders_into_one_folder_each_get_their_own_complete_run(tmp_path):
    out = tmp_path / "same"
    command = LIMBKIT + ["record", "--device", "sim-psmove", "--duration", "1", "--out", str(out), "--quiet"]
    processes = [subprocess.Popen(command, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    results = [(p.wait(timeout=120), *p.communicate()) for p in processes]
    assert [code for code, _, _ in results] == [0, 0], results
    motions = sorted((out / MOTION).glob("*_motion.tsv"))
    assert [p.name for p in motions] == [f"sub-01_task-recording_tracksys-psmove1_run-{n}_motion.tsv" for n in (1, 2)]
    for motion in motions:
        recording = read_recording(motion)
        assert recording.n_samples > 50
        assert recording.meta["limbkit"]["acquisition"]["complete"] is True
    captures = sorted((out / CAPTURES).glob("*_capture.lkcap"))
    assert [p.name.replace("_capture.lkcap", "") for p in captures] == [
        p.name.replace("_motion.tsv", "") for p in motions
    ]
    digests = {hashlib.sha256(p.read_bytes()).hexdigest() for p in captures}
    assert len(digests) == 2 and all(read_capture(p).truncated_bytes == 0 for p in captures)
    assert set(_scans(out)) == {f"motion/{p.name}" for p in motions}
    # an explicit run that is taken is refused, naming the file; nothing is written over it
    before = captures[0].read_bytes()
    with pytest.raises(RecordError, match=r"run-1_motion\.tsv exists; choose another --run"):
        record(["sim-psmove"], 0.5, out, run=1)
    assert captures[0].read_bytes() == before


# --- 2. a full disk ----------------------------------------------------------------------------------------


def test_a_full_disk_during_record_and_repair_is_one_error_line_and_keeps_what_was_written(
    tmp_path, monkeypatch, capsys
):
    out = tmp_path / "rec"
    real_fsync = os.fsync
    calls = {"n": 0}

    def fsync_until_the_disk_is_full(fd):
        calls["n"] += 1
        if calls["n"] > 5:  # the first flushes go through, then the disk is full
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        real_fsync(fd)

    monkeypatch.setattr(os, "fsync", fsync_until_the_disk_is_full)
    code = cli.main(["record", "--device", "sim-psmove", "--duration", "6", "--out", str(out), "--quiet"])
    monkeypatch.setattr(os, "fsync", real_fsync)
    line = _one_error_line(capsys.readouterr().err)
    assert code == 1
    motion = out / MOTION / "sub-01_task-recording_tracksys-psmove1_run-1_motion.tsv"
    assert f"{motion}: No space left on device" in line and f"limbkit repair {out}" in line
    kept = read_recording(motion)  # readable up to the last flush, marked incomplete
    assert kept.n_samples > 0 and kept.meta["limbkit"]["acquisition"]["complete"] is False

    # repair on a full disk (every new file it writes is /dev/full): one line naming the recording, nothing lost,
    # and a second repair once there is space finishes the work
    import limbkit._io

    def on_a_full_disk(path, suffix=".tmp"):
        placeholder = tmp_path / f"placeholder-{path.name}"
        placeholder.write_text("")
        return os.open("/dev/full", os.O_WRONLY), str(placeholder)

    monkeypatch.setattr(limbkit._io, "temporary_beside", on_a_full_disk)
    code = cli.main(["repair", str(out)])
    line = _one_error_line(capsys.readouterr().err)
    assert code == 1 and f"{motion}: No space left on device" in line
    assert read_recording(motion).n_samples == kept.n_samples
    monkeypatch.undo()
    assert cli.main(["repair", str(out / MOTION)]) == 0  # a folder inside the dataset serves too
    assert f"motion/{motion.name}" in _scans(out)
    repaired = read_recording(motion)
    assert repaired.n_samples == kept.n_samples and repaired.meta["limbkit"]["acquisition"]["complete"] is True
    assert repaired.samples.equals(kept.samples)


# --- 3. a missing device -----------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "devices", [["psmove"], ["wiimote"], ["mtx:/dev/ttyNONE"], ["sim-psmove", "xbus:/dev/ttyNONE"]]
)
def test_a_missing_device_is_one_error_line_naming_it_and_leaves_no_folder_behind(tmp_path, capsys, devices):
    existing = tmp_path / "existing"
    (existing / "notes").mkdir(parents=True)
    (existing / "notes" / "keep.txt").write_text("mine\n")
    before = _tree(existing)
    for out in (tmp_path / "new" / "dataset", existing):
        argv = ["record", "--duration", "1", "--out", str(out), "--quiet"]
        for device in devices:
            argv += ["--device", device]
        assert cli.main(argv) == 1
        line = _one_error_line(capsys.readouterr().err)
        assert f"--device {devices[-1]}" in line and "check" in line.lower()
    assert not (tmp_path / "new").exists()
    assert _tree(existing) == before


# --- 4. a device that fails during configuration -----------------------------------------------------------


def test_a_device_failing_during_configuration_keeps_its_capture_and_the_rerun_takes_the_next_run(tmp_path):
    from limbkit.devices.psmove_reader import PSMoveReader
    from limbkit.devices.recorder import OpenDevice
    from limbkit.devices.twins.psmove import PSMoveTwin

    twin = PSMoveTwin(bus="bluetooth", realtime=True)  # refuses its calibration report: configure() fails
    with pytest.raises(RecordError, match="its dialogue is kept in .*run-1_capture.lkcap"):
        record([OpenDevice(PSMoveReader(twin), "psmove", True, "bt", twin.close, twin)], 1.0, tmp_path)
    failed = tmp_path / CAPTURES / "sub-01_task-recording_tracksys-psmove1_run-1_capture.lkcap"
    evidence = failed.read_bytes()
    assert read_capture(failed).records  # the refused dialogue is in it
    raw = OpenDevice(PSMoveReader(PSMoveTwin(bus="bluetooth"), require_calibration=False), "psmove", True, "bt")
    rerun = record([raw], 0.5, tmp_path)
    assert rerun.ok() and rerun.runs[0].writer.stem.endswith("_run-2")
    assert failed.read_bytes() == evidence
    assert rerun.runs[0].capture_path.name.endswith("_run-2_capture.lkcap")


# --- 5. scans.tsv after a kill and repair ------------------------------------------------------------------


@pytest.mark.slow
def test_repair_lists_a_killed_recording_in_scans_tsv_with_its_acq_time(tmp_path):
    out = tmp_path / "rec"
    process = subprocess.Popen(
        LIMBKIT + ["record", "--device", "sim-psmove", "--duration", "600", "--out", str(out), "--quiet"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    motion = out / MOTION / "sub-01_task-recording_tracksys-psmove1_run-1_motion.tsv"
    sidecar = motion.with_name(motion.name.replace("_motion.tsv", "_motion.json"))
    try:
        deadline = time.monotonic() + 120
        while not (sidecar.exists() and motion.exists() and motion.read_bytes().count(b"\n") > 20):
            assert time.monotonic() < deadline, "the recording wrote no samples"
            time.sleep(0.1)
    finally:
        process.send_signal(signal.SIGKILL)
        process.communicate()
    assert not (out / "sub-01" / "sub-01_scans.tsv").exists()  # the kill came before the recording's end
    acq_time = json.loads(sidecar.read_text())["limbkit"]["acq_time"]
    actions = repair(out)
    assert any(a.what.startswith("listed motion/") for a in actions)
    assert _scans(out) == {f"motion/{motion.name}": {"filename": f"motion/{motion.name}", "acq_time": acq_time[:19]}}
    assert repair(out) == []  # listed once
    # closed by repair, the recording carries the digest of what it now holds, and reads with it checked
    assert len(json.loads(sidecar.read_text())["limbkit"]["content_sha256"]) == 64
    assert read_recording(motion).n_samples == motion.read_bytes().count(b"\n")


# --- the recorder's content digest --------------------------------------------------------------------------


def _recorded(tmp_path):
    out = tmp_path / "rec"
    record(["sim-psmove"], 1.0, out)
    return out, out / MOTION / "sub-01_task-recording_tracksys-psmove1_run-1_motion.tsv"


def _change_one_digit(motion):
    lines = motion.read_text().splitlines(keepends=True)
    cells = lines[5].split("\t")
    cells[-1] = str(int(cells[-1]) + 1) + "\n" if cells[-1].strip().lstrip("-").isdigit() else "0\n"
    lines[5] = "\t".join(cells)
    motion.write_text("".join(lines))


def test_a_recording_made_by_record_is_stamped_and_a_later_change_is_refused_until_restamped(tmp_path, capsys):
    from limbkit.recording import RecordingChangedError

    out, motion = _recorded(tmp_path)
    sidecar = json.loads(motion.with_name(motion.name.replace("_motion.tsv", "_motion.json")).read_text())
    assert sidecar["limbkit"]["acquisition"]["complete"] is True
    original = read_recording(motion)  # flushed several times, then closed: the digest covers every flush
    assert original.n_samples > 50
    _change_one_digit(motion)
    with pytest.raises(RecordingChangedError, match="limbkit restamp"):
        read_recording(motion)
    assert cli.main(["restamp", str(motion)]) == 0
    edited = read_recording(motion)
    assert edited.n_samples == original.n_samples
    assert not edited.samples.equals(original.samples)  # the edit is what is read now


def test_repair_removes_a_cut_last_line_of_a_finished_recording_and_restamps_it(tmp_path):
    out, motion = _recorded(tmp_path)
    original = read_recording(motion)
    with open(motion, "r+b") as handle:  # cut inside the last cell, as a full disk during a copy would
        handle.truncate(motion.stat().st_size - 2)
    with pytest.raises(ValueError, match="limbkit repair"):
        read_recording(motion)
    actions = repair(out)
    assert [a.what.split(" (")[0] for a in actions if a.path == motion] == [
        "removed an incomplete last line",
        "content digest re-stamped after removing the incomplete line",
    ]
    repaired = read_recording(motion)
    assert repaired.n_samples == original.n_samples - 1
    assert repaired.samples.equals(original.samples.iloc[:-1])


# --- 6. repair of a path that is no dataset ----------------------------------------------------------------


def test_repair_of_a_missing_path_a_file_or_a_folder_without_dataset_is_an_error_naming_it(tmp_path, capsys):
    a_file = tmp_path / "file.txt"
    a_file.write_text("x\n")
    (tmp_path / "empty").mkdir()
    cases = {
        tmp_path / "no" / "such": "no such folder",
        a_file: "not a folder",
        tmp_path / "empty": "not a BIDS dataset",
    }
    for path, reason in cases.items():
        with pytest.raises(RecordError, match=f"{path}: {reason}"):
            repair(path)
        assert cli.main(["repair", str(path)]) == 1
        line = _one_error_line(capsys.readouterr().err)
        assert str(path) in line and "every recording is complete" not in line
    assert not (tmp_path / "no").exists()


# --- 7. fetch-data: malformed replies, stale temporary files, an overall deadline --------------------------

TOY = {"a.txt": b"first file\n", "sub/b.bin": bytes(range(256)) * 400}


@pytest.fixture
def toy(monkeypatch):
    files = tuple(
        DatasetFile(path, len(data), hashlib.sha256(data).hexdigest(), f"upstream/{path}") for path, data in TOY.items()
    )
    info = DatasetInfo(
        name="toy",
        repository="someone/toy",
        commit="0123456789abcdef0123456789abcdef01234567",
        upstream_folder="upstream",
        licence="MIT",
        citation="Someone, Toy data, 2026",
        description="toy",
        files=files,
    )
    monkeypatch.setitem(DATASETS, "toy", info)
    return info


class Reply(io.BytesIO):
    """A reply whose ``read`` fails after ``fail_after`` bytes, or sleeps ``delay_s`` per read."""

    def __init__(self, data, *, fail_after=None, error=None, delay_s=0.0):
        super().__init__(data)
        self.fail_after, self.error, self.delay_s = fail_after, error, delay_s

    def read(self, n=-1):
        if self.fail_after is not None and self.tell() >= self.fail_after:
            raise self.error
        time.sleep(self.delay_s)
        return super().read(min(n, 1000) if self.delay_s else n)


def test_fetch_turns_every_malformed_reply_into_a_one_line_download_error_naming_file_and_url(toy, tmp_path):
    url = toy.url(toy.file("sub/b.bin"))
    data = TOY["sub/b.bin"]
    raised = [
        http.client.IncompleteRead(b"abc", 10),
        http.client.RemoteDisconnected("Remote end closed connection"),
        http.client.BadStatusLine("HTTP/1.1 2OO\r\nOK"),
        http.client.InvalidURL("nonnumeric port: 'x'"),
        http.client.HTTPException(),
        ssl.SSLError(1, "[SSL: DECRYPTION_FAILED_OR_BAD_RECORD_MAC]"),
        ValueError("unknown url type: 'htp'"),
        TimeoutError("timed out"),
        TimeoutError(),
    ]
    openers = [lambda u, e=e: (_ for _ in ()).throw(e) for e in raised]  # the request itself fails
    openers += [lambda u, e=e: Reply(data, fail_after=1 << 16, error=e) for e in raised[:3]]  # a reply cut mid-way
    for opener in openers:
        dest = tmp_path / "toy"
        with pytest.raises(DatasetDownloadError) as info:
            fetch("toy", dest, progress=False, opener=lambda u, o=opener: Reply(TOY["a.txt"]) if "a.txt" in u else o(u))
        message = str(info.value)
        assert "\n" not in message and "sub/b.bin" in message and url in message
        assert type(info.value.__cause__).__name__ in message
        assert not (dest / "sub" / "b.bin").exists() and not list(dest.rglob("*.part"))
        assert verify("toy", dest) == ["sub/b.bin: missing"]  # the file that came whole is kept


def test_fetch_removes_stale_part_files_and_stops_at_its_deadline(toy, tmp_path):
    dest = tmp_path / "toy"
    (dest / "sub").mkdir(parents=True)
    stale = dest / "sub" / ".b.bin.k1ll3d.part"
    stale.write_bytes(b"half a download")
    os.utime(stale, (time.time() - 3600, time.time() - 3600))
    other = dest / "sub" / ".notes.txt.x.part"  # not a file of this dataset: not ours to remove
    other.write_bytes(b"x")
    os.utime(other, (time.time() - 3600, time.time() - 3600))
    fresh = dest / ".a.txt.writing.part"  # being written since this process started: kept
    fresh.write_bytes(b"x")

    started = time.monotonic()
    with pytest.raises(DatasetDownloadError, match=r"sub/b\.bin from .* passed the deadline of 0\.5 s") as info:
        fetch(
            "toy",
            dest,
            progress=False,
            deadline_s=0.5,
            opener=lambda u: Reply(TOY["sub/b.bin"] if u.endswith("b.bin") else TOY["a.txt"], delay_s=0.05),
        )
    assert time.monotonic() - started < 5.0 and "\n" not in str(info.value)
    assert not stale.exists() and other.exists() and fresh.exists()
    assert not list(dest.glob("sub/.b.bin.*.part"))
    with pytest.raises(ValueError, match="deadline_s must be positive"):
        fetch("toy", dest, progress=False, deadline_s=0)
    # with time enough, the same fetch completes
    fetch(
        "toy", dest, progress=False, opener=lambda u: Reply(TOY["sub/b.bin"] if u.endswith("b.bin") else TOY["a.txt"])
    )
    assert verify("toy", dest) == []


def test_fetch_data_deadline_option_reaches_fetch(monkeypatch, capsys, tmp_path):
    seen = {}

    def fake_fetch(name, dest, *, progress, deadline_s):
        seen["deadline_s"] = deadline_s
        raise DatasetDownloadError(f"{name}: downloading x from https://example.invalid/x passed the deadline")

    monkeypatch.setattr(datasets, "fetch", fake_fetch)
    assert cli.main(["fetch-data", "wise", "--dest", str(tmp_path), "--deadline", "12.5", "--quiet"]) == 1
    assert seen["deadline_s"] == 12.5 and "passed the deadline" in _one_error_line(capsys.readouterr().err)
    assert cli.main(["fetch-data", "wise", "--dest", str(tmp_path), "--quiet"]) == 1
    assert seen["deadline_s"] == datasets.DOWNLOAD_DEADLINE_S
    capsys.readouterr()


# --- 8. no tracebacks for ordinary mistakes ----------------------------------------------------------------


@pytest.mark.slow
def test_every_subcommand_given_a_bad_path_says_error_without_a_traceback(tmp_path):
    missing = tmp_path / "no" / "such"
    a_file = tmp_path / "file.tsv"
    a_file.write_text("time\tx\n0\t1\n")
    commands = [
        ["validate", str(missing)],
        ["validate", str(a_file)],
        ["calibrate", str(missing), "--out", str(tmp_path / "cal")],
        ["process", str(missing), "--out", str(tmp_path / "proc")],
        ["reproduce", "--root", str(missing), "--seeds", "1"],
        ["simulate", "--out", str(a_file / "x"), "--quiet"],
        ["fetch-data", "wise", "--dest", str(a_file / "x"), "--quiet"],
        ["record", "--device", "sim-psmove", "--duration", "1", "--out", str(a_file / "x"), "--quiet"],
        [
            "record",
            "--device",
            "replay:" + str(missing / "x_capture.lkcap"),
            "--duration",
            "1",
            "--out",
            str(tmp_path / "rec"),
        ],
        ["repair", str(missing)],
        ["repair", str(a_file)],
    ]
    processes = []
    for i in range(0, len(commands), 4):  # a few at a time: the machine has few cores
        batch = [
            (
                c,
                subprocess.Popen(
                    LIMBKIT + c, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, stdin=subprocess.DEVNULL
                ),
            )
            for c in commands[i : i + 4]
        ]
        processes += [(c, p, *p.communicate(timeout=180)) for c, p in batch]
    for command, process, _, stderr in processes:
        assert "Traceback" not in stderr, (command, stderr)
        assert process.returncode != 0, command
        assert "error:" in stderr, (command, stderr)
    assert not missing.exists() and not (tmp_path / "rec").exists()


def test_a_real_bug_still_shows_its_traceback_while_an_os_error_is_one_line(monkeypatch, capsys):
    def bug(args):
        raise KeyError("a bug")

    parser = cli.build_parser()
    args = parser.parse_args(["validate", "x"])
    monkeypatch.setattr(cli, "build_parser", lambda: type("P", (), {"parse_args": lambda self, argv: args})())
    args.run = bug
    with pytest.raises(KeyError):
        cli.main([])

    def denied(args):
        raise PermissionError(errno.EACCES, "Permission denied", "/data/x.tsv")

    args.run = denied
    assert cli.main([]) == 1
    assert _one_error_line(capsys.readouterr().err) == "error: [Errno 13] Permission denied: '/data/x.tsv'"
