"""The ``limbkit`` command. Each subcommand imports what it needs only when it runs, so ``--help`` is instant."""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path


def _report_manifest_mismatch(what, manifest_path, problems: list[str], command: str) -> None:
    """Say on stderr how a written dataset differs from its manifest, and how to accept an intended change."""
    listed = "\n  ".join(problems[:20]) + ("\n  ..." if len(problems) > 20 else "")
    print(
        f"error: {what} differs from {manifest_path}:\n  {listed}\nIf the change is intended, run: {command} "
        f"--manifest {manifest_path} --write-manifest, and commit the new manifest and sidecars.",
        file=sys.stderr,
    )


def _simulate(args: argparse.Namespace) -> int:
    from limbkit import manifest

    out = Path(args.out)
    manifest_path = Path(args.manifest) if args.manifest else None
    expected = manifest.read_manifest(manifest_path) if manifest_path and manifest_path.exists() else None

    if args.if_needed:
        if expected is None:
            print(
                f"error: --if-needed needs an existing manifest (--manifest), {manifest_path} not found",
                file=sys.stderr,
            )
            return 2
        if not manifest.compare_manifest(out, expected):
            print(f"{out}: up to date with {manifest_path} ({len(expected)} files)")
            return 0
        print(f"{out}: missing or different from {manifest_path}; regenerating (seed {args.seed})")

    if out.exists() and any(out.iterdir()) and not (out / "dataset_description.json").exists():
        print(f"error: {out} is not empty and is not a dataset; refusing to overwrite it", file=sys.stderr)
        return 2

    from limbkit.sim.experiments import simulate_dataset

    out.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=".simulate-", dir=out.parent) as tmp:
        staging = Path(tmp) / "dataset"
        simulate_dataset(staging, seed=args.seed, progress=not args.quiet)
        if expected is not None and not args.write_manifest:
            problems = manifest.compare_manifest(staging, expected)
            if problems:
                _report_manifest_mismatch(
                    "the simulator's output", manifest_path, problems, f"limbkit simulate --out {out}"
                )
                return 1
        # Files that agree with their new version by value stay as they are: on another processor the committed
        # sidecars would otherwise be rewritten with last-digit float differences.
        manifest.install_tree(staging, out)
    if args.write_manifest:
        if manifest_path is None:
            print("error: --write-manifest needs --manifest PATH", file=sys.stderr)
            return 2
        entries = manifest.build_manifest(out)
        manifest.write_manifest(entries, manifest_path)
        print(f"wrote {manifest_path}: {len(entries)} files, {sum(e.size for e in entries) / 1e6:.1f} MB")
    total = sum(p.stat().st_size for p in out.rglob("*") if p.is_file())
    print(f"{out}: simulated dataset written (seed {args.seed}, {total / 1e6:.1f} MB)")
    return 0


def _calibrate(args: argparse.Namespace) -> int:
    from limbkit import manifest
    from limbkit.calibration import CalibrationError
    from limbkit.pipeline.calibrate import (
        calibrate_dataset,
        compare_derivative_manifest,
        derivative_manifest,
        install_derivative,
    )

    if args.write_manifest and not args.manifest:
        print("error: --write-manifest needs --manifest PATH", file=sys.stderr)
        return 2
    if args.jobs is not None and args.jobs < 1:
        print(f"error: --jobs must be at least 1, got {args.jobs}", file=sys.stderr)
        return 2
    raw = Path(args.raw)
    if not (raw / "dataset_description.json").is_file():
        print(f"error: {raw} is not a BIDS dataset (no dataset_description.json)", file=sys.stderr)
        return 2
    out = Path(args.out)
    expected = None
    if args.manifest and not args.write_manifest:
        if not Path(args.manifest).exists():
            print(f"error: manifest {args.manifest} not found (write it with --write-manifest)", file=sys.stderr)
            return 2
        expected = manifest.read_manifest(Path(args.manifest))
    try:
        if expected is None:
            report = calibrate_dataset(
                raw, out, method=args.method, jobs=args.jobs, progress=not args.quiet, force=args.force
            )
        else:
            # Checked against the manifest before anything is installed; files that agree by value with what is
            # there stay untouched (see limbkit.manifest).
            out.parent.mkdir(parents=True, exist_ok=True)
            # The staging folder sits beside the output, so the relative links to the raw dataset are the same.
            with tempfile.TemporaryDirectory(prefix=".calibrate-", dir=out.parent) as tmp:
                staging = Path(tmp)
                if out.is_dir():
                    shutil.copytree(out, staging, symlinks=True, dirs_exist_ok=True)
                report = calibrate_dataset(
                    raw, staging, method=args.method, jobs=args.jobs, progress=not args.quiet, force=args.force
                )
                report.out = out
                problems = compare_derivative_manifest(staging, expected)
                if problems:
                    print(report.format())
                    _report_manifest_mismatch(
                        out, args.manifest, problems, f"limbkit calibrate {args.raw} --out {args.out}"
                    )
                    return 1
                install_derivative(staging, out)
    except CalibrationError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(report.format())
    if expected is not None:
        print(f"{out}: matches {args.manifest}")
    elif args.write_manifest:
        entries = derivative_manifest(out)
        manifest.write_manifest(entries, Path(args.manifest))
        print(f"wrote {args.manifest}: {len(entries)} files, {sum(e.size for e in entries) / 1e6:.1f} MB")
    if args.validate:
        from limbkit.recording import validate_dataset

        validation = validate_dataset(Path(args.out))
        print(validation.format())
        if validation.errors:
            return 1
    return 0


def _process(args: argparse.Namespace) -> int:
    from limbkit.pipeline import PipelineError, process
    from limbkit.placement import PlacementError, parse_assignment

    placements = {}
    try:
        for text in args.placement or []:
            tracksys, placement = parse_assignment(text)
            if tracksys in placements:
                print(f"error: --placement {text!r}: {tracksys} is placed twice", file=sys.stderr)
                return 2
            placements[tracksys] = placement
    except PlacementError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    if args.jobs is not None and args.jobs < 1:
        print(f"error: --jobs must be at least 1, got {args.jobs}", file=sys.stderr)
        return 2
    try:
        lengths = None
        if args.upper_arm_m is not None or args.forearm_m is not None:
            if args.upper_arm_m is None or args.forearm_m is None:
                print("error: --upper-arm-m and --forearm-m go together (the wrist path needs both)", file=sys.stderr)
                return 2
            lengths = {"upperarm": args.upper_arm_m, "forearm": args.forearm_m}
        report = process(
            Path(args.dir),
            Path(args.out),
            estimator=args.estimator,
            placements=placements,
            jobs=args.jobs,
            scheduler=args.scheduler,
            progress=not args.quiet,
            force=args.force,
            alignment=args.alignment,
            segment_lengths=lengths,
        )
    except PipelineError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # e.g. a Dask scheduler that cannot be reached
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(report.format())
    if report.failed:
        print(f"error: {len(report.failed)} session(s) failed (listed above)", file=sys.stderr)
        return 1
    print(f"reports: {Path(args.out) / 'reports' / 'index.html'}")
    return 0


def _existing_folder(path: Path, what: str) -> str | None:
    """Why ``path`` is not a folder to read ``what`` from, or None when it is one."""
    if not path.exists():
        return f"{path}: no such folder; name the {what}"
    if not path.is_dir():
        return f"{path}: not a folder; name the {what}"
    return None


def _validate(args: argparse.Namespace) -> int:
    from limbkit.recording import validate_dataset

    problem = _existing_folder(Path(args.dir), "BIDS dataset's folder")
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return 1
    report = validate_dataset(Path(args.dir))
    print(report.format())
    return 0 if not report.errors else 1


def _reproduce(args: argparse.Namespace) -> int:
    from limbkit.reports import NotebookExecutionError, reproduce

    root = Path(args.root).resolve()
    problem = _existing_folder(root, "repository (the folder holding notebooks/) with --root")
    if problem is None and not (root / "notebooks").is_dir():
        problem = f"{root}: no notebooks/ folder; name the repository (the folder holding notebooks/) with --root"
    if problem:
        print(f"error: {problem}", file=sys.stderr)
        return 1
    try:
        if args.seeds < 1:
            print(f"error: --seeds must be 1 or more, got {args.seeds}", file=sys.stderr)
            return 2
        reproduce(root, notebooks=args.notebooks or None, progress=not args.quiet, seeds=args.seeds, jobs=args.jobs)
    except NotebookExecutionError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(f"rendered notebooks and the summary into {root / 'reports'} (open reports/index.html)")
    return 0


def _fetch_data(args: argparse.Namespace) -> int:
    from limbkit import datasets

    if args.list or not args.name:
        for name, info in datasets.DATASETS.items():
            print(f"{name:18s} {info.licence:12s} {info.description}")
        return 0
    if args.name not in datasets.DATASETS:
        print(f"error: unknown dataset {args.name!r}; known: {', '.join(datasets.DATASETS)}", file=sys.stderr)
        return 2
    deadline = datasets.DOWNLOAD_DEADLINE_S if args.deadline is None else args.deadline
    if not deadline > 0:
        print(f"error: --deadline must be positive, got {args.deadline}", file=sys.stderr)
        return 2
    try:
        path = datasets.fetch(
            args.name, Path(args.dest) if args.dest else None, progress=not args.quiet, deadline_s=deadline
        )
    except datasets.DatasetDownloadError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    print(f"{args.name}: verified in {path}")
    return 0


def _record(args: argparse.Namespace) -> int:
    import signal
    import threading

    from limbkit.devices.recorder import RecordError, print_progress, record

    if args.list_devices:
        return _list_devices()
    if not args.device or args.duration is None or not args.out:
        print("error: record needs --device (one or more), --duration and --out (or --list-devices)", file=sys.stderr)
        return 2
    stop = threading.Event()
    previous = signal.signal(signal.SIGINT, lambda *_: stop.set())
    try:
        protocol = None
        if args.protocol:
            from limbkit.devices.guide import ProtocolError, ProtocolGuide, TerminalDisplay

            try:
                protocol = ProtocolGuide(args.protocol, hold_s=args.hold, display=TerminalDisplay())
            except ProtocolError as error:
                raise RecordError(str(error)) from None
        result = record(
            args.device,
            args.duration,
            args.out,
            subject=args.subject,
            task=args.task,
            session=args.session,
            run=args.run_number,
            stop=stop,
            progress=None if args.quiet else print_progress,
            protocol=protocol,
            placements=args.placement,
        )
    except RecordError as error:
        print(f"error: {error}", file=sys.stderr)
        return 1
    finally:
        signal.signal(signal.SIGINT, previous)
    if not args.quiet:
        print(file=sys.stderr)
    status = 0
    for run in result.runs:
        writer, stats = run.writer, run.stats
        samples = writer.samples_written if writer else 0
        line = (
            f"{run.tracksys} ({run.spec}): {samples} samples, missed {stats.missed}, corrupt frames "
            f"{stats.corrupt}, skipped bytes {stats.skipped_bytes}"
        )
        if writer is not None and samples:
            line += f" -> {writer.motion_path}"
        if run.capture_path is not None:
            line += f"; every byte in {run.capture_path}"
        print(line)
        if run.disconnected:
            print(f"warning: {run.tracksys} disconnected during the recording: {run.disconnected}", file=sys.stderr)
            status = 1
        if not samples:
            print(f"error: {run.tracksys} delivered no samples", file=sys.stderr)
            status = 1
    if protocol is not None:
        for tracksys, device in protocol.devices.items():
            if not device.complete:
                print(
                    f"error: {tracksys}: the {protocol.protocol.name} protocol is incomplete"
                    + (f" (missing {', '.join(device.missing())})" if protocol.protocol.name == "six-position" else ""),
                    file=sys.stderr,
                )
                status = 1
    return status


def _list_devices() -> int:
    from limbkit.devices.device_catalog import HID_IDS
    from limbkit.devices.errors import TransportError
    from limbkit.devices.transport import enumerate_hid

    for kind, (vendor, products) in HID_IDS.items():
        try:
            found = enumerate_hid(vendor, products)
        except TransportError as error:
            print(f"{kind}: {error}")
            continue
        print(f"{kind}: {len(found)} found" + "".join(f"\n  {d.label}" for d in found))
    from serial.tools import list_ports

    ports = list(list_ports.comports())
    print(
        f"serial ports (an MTx is usually an FTDI /dev/ttyUSB*): {len(ports)} found"
        + "".join(f"\n  {p.device}: {p.description}" for p in ports)
    )
    return 0


def _repair(args: argparse.Namespace) -> int:
    from limbkit.devices.recorder import repair

    actions = repair(args.root)  # a path that is no dataset, or a full disk: RecordError, reported by main()
    for action in actions:
        print(f"{action.path}: {action.what}")
    if not actions:
        print(f"{args.root}: every recording is complete; nothing to repair")
    return 0


def _restamp(args: argparse.Namespace) -> int:
    from limbkit.recording import restamp_recording

    for motion in args.motion:
        # every format check still applies: only a well-formed recording gets a new digest
        sidecar = restamp_recording(Path(motion))
        print(f"{motion}: its present content is recorded as its digest in {sidecar}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``limbkit`` and its subcommands (each sets ``run``, the function that runs it)."""
    parser = argparse.ArgumentParser(prog="limbkit", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)

    sim = sub.add_parser("simulate", help="write the digital twin's BIDS-motion dataset (labelled synthetic)")
    sim.add_argument("--out", required=True, help="dataset folder to write, e.g. data/raw")
    sim.add_argument("--seed", type=int, default=0, help="random seed (default 0, the committed dataset)")
    sim.add_argument("--manifest", help="manifest of the expected files (size and SHA-256)")
    sim.add_argument("--if-needed", action="store_true", help="only regenerate when OUT differs from the manifest")
    sim.add_argument("--write-manifest", action="store_true", help="(re)write the manifest from the new output")
    sim.add_argument("--quiet", action="store_true", help="no progress bar")
    sim.set_defaults(run=_simulate)

    calibrate = sub.add_parser("calibrate", help="calibrate every device of a raw dataset into a BIDS derivative")
    calibrate.add_argument("raw", help="raw BIDS-motion dataset, e.g. data/raw")
    calibrate.add_argument("--out", required=True, help="derivative folder to write, e.g. data/calibrated")
    calibrate.add_argument("--jobs", type=int, default=None, help="worker processes (default: all cores)")
    calibrate.add_argument(
        "--method",
        choices=("paper", "misalignment"),
        default="paper",
        help="accelerometer model: the paper's eq. 17-19 (default) or Ferraris 3 x 3",
    )
    calibrate.add_argument("--force", action="store_true", help="recompute everything, ignoring the state file")
    calibrate.add_argument("--manifest", help="manifest of the expected files: checked after the run")
    calibrate.add_argument("--write-manifest", action="store_true", help="(re)write the manifest instead")
    calibrate.add_argument("--validate", action="store_true", help="run 'limbkit validate' on the result")
    calibrate.add_argument("--quiet", action="store_true", help="no progress bars")
    calibrate.set_defaults(run=_calibrate)

    proc = sub.add_parser("process", help="every session of a dataset to joint angles, repetitions and HTML reports")
    proc.add_argument("dir", help="BIDS-motion dataset, raw (calibrated first) or calibrated")
    proc.add_argument("--out", required=True, help="derivative folder to write, e.g. data/processed")
    proc.add_argument(
        "--estimator",
        default="limbkit",
        help="orientation estimator (a limbkit.orientation.ESTIMATORS key, or 'onboard'; default limbkit)",
    )
    proc.add_argument(
        "--placement",
        action="append",
        metavar="TRACKSYS=PLACEMENT",
        help="where a sensor sits, e.g. psmove2=forearm,x=proximal,z=lateral (repeat; overrides the recordings)",
    )
    proc.add_argument(
        "--alignment",
        choices=("pose", "functional", "auto"),
        default="pose",
        help="sensor-to-segment alignment: the static pose (default), the elbow flexion axis fitted "
        "over the movements (functional), or functional where the movement excites it (auto)",
    )
    proc.add_argument(
        "--upper-arm-m",
        type=float,
        default=None,
        metavar="M",
        help="upper-arm length (shoulder to elbow), m: with --forearm-m, the wrist path and transfers "
        "of peg and bag tasks",
    )
    proc.add_argument("--forearm-m", type=float, default=None, metavar="M", help="forearm length (elbow to wrist), m")
    proc.add_argument("--jobs", type=int, default=None, help="local worker processes (default: all cores)")
    proc.add_argument("--scheduler", metavar="ADDR", help="run on a Dask cluster, e.g. tcp://host:8786")
    proc.add_argument("--force", action="store_true", help="recompute everything, ignoring the state file")
    proc.add_argument("--quiet", action="store_true", help="no progress bars")
    proc.set_defaults(run=_process)

    val = sub.add_parser("validate", help="official BIDS validator plus limbkit's own checks")
    val.add_argument("dir", help="BIDS dataset folder")
    val.set_defaults(run=_validate)

    rep = sub.add_parser("reproduce", help="execute every notebook, render reports/, write the summary table")
    rep.add_argument("--root", default=".", help="repository root (default: current folder)")
    rep.add_argument("--notebooks", nargs="*", help="only these notebooks")
    rep.add_argument(
        "--seeds",
        type=int,
        default=20,
        help="seeds of the twin behind every synthetic number, seed 0 included (default 20; 1: no seed "
        "study); seeds stored by the same code are reused",
    )
    rep.add_argument("--jobs", type=int, help="seeds at a time (default: every core)")
    rep.add_argument("--quiet", action="store_true", help="no progress bar")
    rep.set_defaults(run=_reproduce)

    fetch = sub.add_parser("fetch-data", help="download a public dataset into data/external/ and verify it")
    fetch.add_argument("name", nargs="?", help="dataset name (see --list)")
    fetch.add_argument("--dest", help="destination folder (default data/external/NAME)")
    fetch.add_argument("--list", action="store_true", help="list the known datasets")
    fetch.add_argument(
        "--deadline",
        type=float,
        default=None,
        metavar="SECONDS",
        help="give up when the whole download takes longer (default limbkit.datasets.DOWNLOAD_DEADLINE_S, two hours)",
    )
    fetch.add_argument("--quiet", action="store_true", help="no progress bar")
    fetch.set_defaults(run=_fetch_data)

    from limbkit.devices.device_catalog import DEVICE_HELP

    rec = sub.add_parser(
        "record",
        help="record devices (or their twins) into a BIDS-motion dataset",
        epilog=DEVICE_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    rec.add_argument("--device", action="append", metavar="NAME", help="a device to record (repeat for several)")
    rec.add_argument("--duration", type=float, metavar="SECONDS", help="how long to record (Ctrl-C stops early)")
    rec.add_argument("--out", help="dataset folder (created if needed), e.g. data/recorded")
    rec.add_argument("--subject", default="01", help="BIDS subject label (default 01)")
    rec.add_argument("--task", help="BIDS task label (default: the protocol's, e.g. sixpos; else recording)")
    rec.add_argument(
        "--protocol",
        help="guide a calibration: six-position (task sixpos) or turn360 (task turn360); "
        "says which pose comes next, writes the pose events, ends when done",
    )
    rec.add_argument(
        "--hold",
        type=float,
        default=3.0,
        metavar="SECONDS",
        help="with --protocol: how long the device must rest on a face (default 3)",
    )
    rec.add_argument(
        "--placement",
        action="append",
        metavar="TRACKSYS=PLACEMENT",
        help="where a device sits, e.g. psmove1=forearm,x=proximal,z=lateral (repeatable); written to "
        "channels.tsv (placement) and motion.json (limbkit.placement)",
    )
    rec.add_argument("--session", help="BIDS session label (optional)")
    rec.add_argument("--run", type=int, dest="run_number", help="BIDS run number (default: the next free one)")
    rec.add_argument(
        "--list-devices", action="store_true", help="list connected PS Moves, Wii Remotes and serial ports, then exit"
    )
    rec.add_argument("--quiet", action="store_true", help="no progress line")
    rec.set_defaults(run=_record)

    fix = sub.add_parser("repair", help="close recordings that a crash or kill interrupted")
    fix.add_argument("root", help="dataset folder written by 'limbkit record'")
    fix.set_defaults(run=_repair)

    stamp = sub.add_parser(
        "restamp", help="accept a recording edited on purpose: record its present content as its digest"
    )
    stamp.add_argument("motion", nargs="+", help="*_motion.tsv file(s) of the edited recording(s)")
    stamp.set_defaults(run=_restamp)
    return parser


_ORDINARY_ERRORS = (
    ("limbkit.recording", "RecordingFormatError"),
    ("limbkit._io", "UnreadableFileError"),
    ("limbkit.calibration", "CalibrationError"),
    ("limbkit.datasets", "DatasetCopyError"),
    ("limbkit.devices.errors", "RecordError"),
    ("limbkit.devices.errors", "DecodeError"),
    ("limbkit.devices.guide", "ProtocolError"),
    ("limbkit.pipeline.run", "PipelineError"),
    ("limbkit.placement", "PlacementError"),
    ("limbkit.reports", "NotebookExecutionError"),
)
"""Errors that describe a mistake in the input or the machine (module, class), not a bug: ``limbkit`` reports them
as one ``error:`` line. ``OSError`` (missing files, permissions, a full disk, device transports, downloads) is
one too."""


def _is_ordinary(error: BaseException) -> bool:
    if isinstance(error, OSError):
        return True
    # A class whose module was never imported cannot have been raised: nothing is imported here for the check.
    for module_name, class_name in _ORDINARY_ERRORS:
        cls = getattr(sys.modules.get(module_name), class_name, None)
        if isinstance(cls, type) and isinstance(error, cls):
            return True
    return False


def main(argv: list[str] | None = None) -> int:
    """Run one subcommand; its ordinary errors become ``error: <message>`` and exit code 1, bugs a traceback."""
    args = build_parser().parse_args(argv)
    try:
        return args.run(args)
    except KeyboardInterrupt:
        print("error: interrupted", file=sys.stderr)
        return 130
    except Exception as error:
        if not _is_ordinary(error):
            raise  # a bug: its traceback is what a report needs
        print(f"error: {error}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
