"""Device twins: simulated devices that speak the real protocols, byte for byte (their data are SIMULATED).

* :class:`limbkit.devices.twins.xsens.MTxTwin` -- an Xsens MTx on a real pseudo-terminal (``os.openpty``): it
  answers the Xbus configuration dialogue and streams legacy MTData, so ``pyserial`` reads a real serial device;
  :class:`limbkit.devices.twins.xsens.XbusMasterTwin` does the same for an Xbus Master with several MTx.
* :class:`limbkit.devices.twins.psmove.PSMoveTwin` -- a PS Move behind the HID transport interface (input
  report 0x01, calibration feature report 0x10, LED report 0x06).
* :class:`limbkit.devices.twins.wiimote.WiimoteTwin` -- a Wii Remote with MotionPlus behind the HID transport
  interface (reporting modes, memory reads and writes, MotionPlus activation, status reports).

Each plays :func:`limbkit.devices.twins.source.twin_recording` of its device (the six-position session) and keeps
in ``sent`` what it put on the wire. The MTx and PS Move twins can play an arm task instead (``task=``, strapped
to the ``segment=`` upper arm or forearm), on a playback clock shared by the twins of one recording; a test (never
the pipeline) gets the arm's truth at a recording's times from the twin,
:meth:`~limbkit.devices.twins.source.TaskPlayback.truth` (see :mod:`limbkit.devices.twins.source`).

No kernel HID emulation is available to the project, so the HID twins are transports, not
``/dev/hidraw`` nodes; the readers above them are the ones used with real hardware.
"""

from __future__ import annotations

import numpy as np

from limbkit import frames
from limbkit.devices.transport import SerialTransport
from limbkit.devices.twins.psmove import PSMoveTwin
from limbkit.devices.twins.source import run_truth as truth_of_run
from limbkit.devices.twins.wiimote import WiimoteTwin
from limbkit.devices.twins.xsens import MTxTwin, XbusMasterTwin
from limbkit.placement import DIRECTIONS, Placement, direction_vector

TWIN_OPTIONS = {
    "seed": int,
    "corrupt": float,
    "disconnect": float,
    "model": str,
    "mts": int,
    "task": str,
    "segment": str,
    "run": int,
}


def open_twin(kind: str, **options):
    """Start a twin for ``limbkit record --device sim-<kind>[:options]``.

    Options (strings, as typed on the command line): ``seed`` (the simulated unit), ``corrupt`` (MTx: fraction
    of bytes replaced at random), ``disconnect`` (seconds of streaming after which the twin goes away), ``model``
    (PS Move: ``ZCM1`` or ``ZCM2``), ``mts`` (Xbus Master: number of MTx behind it, default 4).

    Arm tasks (sim-mtx and sim-psmove): ``task`` (one of the simulated dataset's arm tasks: ``abductionHealthy``,
    ``abductionPatient``, ``elbowExtension``, ``ninePeg``, ``beanBag``) plays that task instead of the
    six-position session; ``segment`` (``upperarm``, default, or ``forearm``) is where the unit is strapped,
    with the task's nominal mounting for a device of its kind there (:func:`limbkit.sim.arm.nominal_mount`; as
    a ``--placement``: :func:`nominal_placement`); ``run`` picks the run of ``abductionHealthy`` (1 or 2). The
    unit is the same as without ``task`` for the same ``seed`` (same drawn sensor errors and factory
    calibration), so a calibration of its six-position recording applies. All arm-task twins open at once share
    one playback epoch (:func:`limbkit.devices.twins.source.join_shared_epoch`): they play the same arm at the
    same host time, after holding the reference pose for about
    :data:`~limbkit.devices.twins.source.EPOCH_LEAD_S` s from the first one's opening.

    Returns
    -------
    (twin, transport, cleanup)
        The twin, the transport a reader uses (for the MTx a :class:`~limbkit.devices.transport.SerialTransport`
        on the pseudo-terminal), and a function that stops the twin.
    """
    unknown = sorted(set(options) - set(TWIN_OPTIONS))
    if unknown:
        raise ValueError(f"unknown twin option(s) {unknown}; known: {sorted(TWIN_OPTIONS)}")
    values = {}
    for key, text in options.items():
        try:
            values[key] = TWIN_OPTIONS[key](text)
        except ValueError:
            raise ValueError(f"twin option {key}={text!r} is not a {TWIN_OPTIONS[key].__name__}") from None
    seed = values.get("seed", 0)
    disconnect = values.get("disconnect")
    task_options = {key: values[key] for key in ("task", "segment", "run") if key in values}
    if task_options:
        if "task" not in task_options:
            raise ValueError(f"option(s) {sorted(task_options)} apply with task=<arm task> only")
        if kind not in ("mtx", "psmove"):
            raise ValueError(
                "option 'task' applies to sim-mtx and sim-psmove only (the arm tasks strap MTx and "
                "PS Move units to the arm)"
            )
        _check_task(task_options)
    if kind == "mtx":
        if "model" in values:
            raise ValueError("option 'model' applies to sim-psmove only")
        mtx = MTxTwin(
            seed=seed,
            corrupt_fraction=values.get("corrupt", 0.0),
            realtime=True,
            disconnect_after_s=disconnect,
            **task_options,
        )
        mtx.start()
        assert mtx.port is not None  # start() opened the pseudo-terminal
        return mtx, SerialTransport(mtx.port), mtx.stop
    if kind == "xbus":
        if "model" in values:
            raise ValueError("option 'model' applies to sim-psmove only")
        master = XbusMasterTwin(
            values.get("mts", 4),
            seed=seed,
            corrupt_fraction=values.get("corrupt", 0.0),
            realtime=True,
            disconnect_after_s=disconnect,
        )
        master.start()
        assert master.port is not None  # start() opened the pseudo-terminal
        return master, SerialTransport(master.port), master.stop
    if "mts" in values:
        raise ValueError("option 'mts' applies to sim-xbus only")
    if "corrupt" in values:
        raise ValueError(
            "option 'corrupt' applies to sim-mtx and sim-xbus only (a HID report arrives whole or not at all)"
        )
    if kind == "psmove":
        controller = PSMoveTwin(
            seed=seed, model=values.get("model", "ZCM1"), realtime=True, disconnect_after_s=disconnect, **task_options
        )
        return controller, controller, controller.close
    if kind == "wiimote":
        if "model" in values:
            raise ValueError("option 'model' applies to sim-psmove only")
        remote = WiimoteTwin(seed=seed, realtime=True, disconnect_after_s=disconnect)
        return remote, remote, remote.close
    raise ValueError(f"no twin for '{kind}'; twins: sim-mtx, sim-xbus, sim-psmove, sim-wiimote")


def _check_task(options: dict) -> None:
    """Refuse an unknown arm task, segment or run with the known ones (before any simulation runs)."""
    from limbkit.sim import arm  # seconds to import; only an arm task needs it

    if options["task"] not in arm.ARM_TASKS:
        raise ValueError(f"task={options['task']!r} is not an arm task; arm tasks: {', '.join(arm.ARM_TASKS)}")
    segment = options.get("segment", "upperarm")
    if segment not in arm.SEGMENTS:
        raise ValueError(f"segment={segment!r}: a twin is strapped to one of {', '.join(arm.SEGMENTS)}")
    arm.arm_protocol(options["task"], options.get("run"))


def nominal_placement(kind: str, task: str, segment: str = "upperarm", run: int | None = None) -> str:
    """The nominal mounting of a ``sim-<kind>`` twin playing ``task`` on ``segment``, as a ``--placement`` text.

    This is what the person strapping the unit on knows (which way its axes point), not the truth: the unit's
    attachment and housing misalignments are not in it. E.g. ``nominal_placement("mtx", "elbowExtension",
    "forearm")`` is ``"forearm,x=proximal,z=anterior,side=right"``.
    """
    from limbkit.sim import arm  # seconds to import; only an arm task needs it

    mount = arm.nominal_mount(arm.arm_protocol(task, run), kind, segment)
    matrix = frames.quat_to_matrix(np.asarray(mount.q_segment_sensor, dtype=float))

    def named(column: np.ndarray) -> str:
        return next(d for d in DIRECTIONS if np.allclose(direction_vector(d), column, atol=1e-9))

    return Placement(segment, named(matrix[:, 0]), named(matrix[:, 2])).text()


def run_truth(run, recording_time_s, recording_start_s: float):
    """The arm's truth at a recording's ``time`` values, from the twin behind one ``RecordResult.runs`` entry.

    For a test comparing a pipeline's joint angles with the simulated arm (never for the pipeline)::

        result = record(["sim-psmove:task=elbowExtension,segment=forearm",
                         "sim-mtx:task=elbowExtension,segment=upperarm"], 28.0, out)
        recording = read_recording(result.runs[0].writer.motion_path)
        truth = run_truth(result.runs[0], recording.time, result.start_monotonic)
        truth.elbow_flexion_deg, truth.shoulder_elevation_deg, truth.q_t_forearm, truth.q_global_trunk

    See :meth:`limbkit.devices.twins.source.TaskPlayback.truth` and :class:`limbkit.sim.arm.ArmTruth`.
    """
    return truth_of_run(run, recording_time_s, recording_start_s)


__all__ = ["open_twin", "nominal_placement", "run_truth", "TWIN_OPTIONS"]
