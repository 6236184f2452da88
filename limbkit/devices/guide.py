"""Guided calibration protocols for ``limbkit record --protocol``: the user is told what to do, the poses are
found in the data as they arrive, and the recording gets the events ``limbkit calibrate`` needs.

Protocols (:data:`PROTOCOLS`)
-----------------------------
``six-position`` (task ``sixpos``)
    The device is laid on a table on each of its six faces in turn, still for :attr:`ProtocolGuide.hold_s`
    seconds each. A face is accepted when the device has rested that long with gravity within
    :attr:`ProtocolGuide.max_tilt_deg` of one of its axes; faces are accepted in any order, and the guide keeps
    naming the next missing one. Each accepted face becomes an event ``pose_<axis>_<up|down>`` spanning that rest
    (from :data:`TRIM_S` after it began to one window before it ended, so that the slow start of the next move
    stays out of it). What ``limbkit calibrate`` takes from it: the accelerometer (paper
    eq. 17-19), the gyro offset (eq. 20) and, from the moves between the faces, the gyro scales (gravity matching).
``turn360`` (task ``turn360``)
    The device rests flat on a table, is turned by hand one full turn (360 deg) about the vertical, back to a
    mark, and rests again. The rate integrated over the turn, less the rests' mean, is ``2 pi`` times the gyro
    sensitivity of the axis that points up or down: the scale of that axis, whatever the speed profile (a
    record-player turntable is not needed). Events: ``rest``, ``turn360_<axis>``, ``rest``. The turn is
    checked while recording when the gyro's nominal scale is known (factory calibration, or SI units): one that
    does not come to 360 deg within :data:`TURN_TOLERANCE_DEG` is refused and has to be done again. The other
    two gyro axes are not excited by the turn; the magnetometer would be calibrated only in the horizontal
    plane, so it is not calibrated from this protocol (record a ``magcal`` tumble for it).

Rest
----
Over a trailing window of :attr:`ProtocolGuide.window_s`, the device is at rest when the accelerometer's moving
standard deviation (norm over the axes) is at most :data:`ACC_REST_FRACTION` of the mean specific force
(scale-free, so it holds for raw counts as for m/s^2) and, when the gyro's nominal scale is known, the gyro's
at most :data:`GYR_REST_RADPS`. The twins' sensors at rest are 5 to 10 times below these limits and 10 times
above them while moving (measured on the simulated six-position session). Raw counts are turned into nominal
units with the device's factory calibration (:mod:`limbkit.calibration.factory`) when the reader read one, so
that gravity's direction and the turn's angle are known while recording; the calibration proper is computed
later by ``limbkit calibrate``.

Clock
-----
Durations are counted in samples of the device's rate, from the times the recorder gives (the recording's own
time base), never from the host's clock, so what the guide accepts depends only on the data.

Display
-------
The recorder calls :meth:`ProtocolGuide.feed` from each device's thread with every batch of samples it has
written, and :meth:`ProtocolGuide.show` from its main loop. :class:`TerminalDisplay` prints each instruction as
a line; :class:`JupyterDisplay` keeps one output area up to date through ``IPython.display`` (one line per
device and the latest instructions). :func:`auto_display` picks the Jupyter one inside a kernel.
"""

from __future__ import annotations

import collections
import math
import sys
import threading
from dataclasses import dataclass, field

import numpy as np

from limbkit.calibration import CalibrationError
from limbkit.calibration.raw_channels import decode_range_switched_gyro
from limbkit.devices.factory import psmove_sensors, wiimote_sensors

POSES = ("x_up", "x_down", "y_up", "y_down", "z_up", "z_down")
AXES = ("x", "y", "z")
ACC_REST_FRACTION = 0.02
"""Largest moving standard deviation of the accelerometer at rest, as a fraction of the mean specific force."""
GYR_REST_RADPS = 0.05
"""Largest moving standard deviation of the gyro at rest (rad/s, when its nominal scale is known)."""
TRIM_S = 0.1
"""Each pose or rest event starts this much after the rest began and ends this much before it ended."""
TURN_TOLERANCE_DEG = 45.0
"""How far from 360 deg a turn may integrate (with the nominal gyro scale) and still be taken."""


class ProtocolError(ValueError):
    """An unknown protocol or a bad protocol option; the message names it and what is known."""


@dataclass(frozen=True)
class Protocol:
    """A guided calibration protocol: its name, default task label and the event levels it writes."""

    name: str
    task: str
    description: str
    levels: dict


def _pose_text(pose: str) -> str:
    axis, direction = pose.split("_")
    return f"{'+' if direction == 'up' else '-'}{axis} axis pointing up"


PROTOCOLS = {
    "six-position": Protocol(
        "six-position",
        "sixpos",
        "the device laid still on each of its six faces in turn (accelerometer, gyro offset and scale)",
        {
            **{
                f"pose_{pose}": f"static pose: the sensor's {_pose_text(pose)} (found at rest by 'limbkit record "
                f"--protocol six-position')"
                for pose in POSES
            },
        },
    ),
    "turn360": Protocol(
        "turn360",
        "turn360",
        "one full turn by hand about the vertical on a table, between two rests (gyro scale of the vertical axis)",
        {
            "rest": "the device still on the table before or after the turn (its gyro offset)",
            **{
                f"turn360_{axis}": f"one full turn (360 deg) about the vertical, sensor {axis} axis vertical, from the "
                f"end of one rest to the start of the next"
                for axis in AXES
            },
        },
    ),
}
"""``--protocol`` names -> :class:`Protocol`."""


def get_protocol(name: str) -> Protocol:
    """The protocol called ``name``; :class:`ProtocolError` naming the known ones otherwise."""
    if isinstance(name, Protocol):
        return name
    key = str(name).strip().lower().replace("_", "-")
    aliases = {"sixpos": "six-position", "six-pos": "six-position", "turn-360": "turn360"}
    key = aliases.get(key, key)
    if key not in PROTOCOLS:
        raise ProtocolError(f"--protocol {name!r} does not exist; known protocols: {', '.join(PROTOCOLS)}")
    return PROTOCOLS[key]


# ----------------------------------------------------------------------------------------------------------------
# Nominal units while recording
# ----------------------------------------------------------------------------------------------------------------


def _nominal_converters(device: str, info: dict, channels, point: str):
    """(acc, gyr, note): functions from the raw (N, 3) acc / gyr (and flags) to nominal units, gyr may be None."""

    def units_of(kind):
        row = channels[channels["name"] == f"{point}_{kind}_x"]
        if not len(row):
            return None
        raw = str(row["raw_units"].iloc[0]) if "raw_units" in row.columns else "n/a"
        return raw if raw != "n/a" else str(row["units"].iloc[0])

    acc_units, gyr_units = units_of("acc"), units_of("gyr")
    factory = {}
    note = ""
    if device in ("psmove", "wiimote") and (acc_units == "count" or gyr_units == "count"):
        meta = {"limbkit": {"device_info": info}}
        try:
            factory = (
                psmove_sensors(meta, where="device")
                if device == "psmove"
                else wiimote_sensors(meta, where="device", with_gyro=gyr_units is not None)
            )
            note = "nominal units from the device's factory calibration"
        except CalibrationError as error:
            note = f"no factory calibration ({error}); gravity from raw counts, rest from the accelerometer only"
    if acc_units == "m/s^2":
        acc = lambda raw: raw  # noqa: E731
    elif "acc" in factory:
        acc = factory["acc"].apply
    else:
        zero = 512.0 if device == "wiimote" else 0.0  # the Wii's 10-bit zero; other raw counts are signed
        acc = lambda raw: raw - zero  # noqa: E731
    gyr = None
    if gyr_units in ("rad/s", "deg/s"):
        factor = 1.0 if gyr_units == "rad/s" else math.pi / 180.0
        gyr = lambda raw, flags=None: raw * factor  # noqa: E731
    elif gyr_units == "count" and device == "wiimote":
        sensor = factory.get("gyr")

        def gyr(raw, flags=None):
            deg_s = decode_range_switched_gyro(raw, flags if flags is not None else np.zeros_like(raw))
            return sensor.apply(deg_s) if sensor is not None else np.radians(deg_s)
    elif "gyr" in factory:
        gyr = lambda raw, flags=None: factory["gyr"].apply(raw)  # noqa: E731
    return acc, gyr, note


# ----------------------------------------------------------------------------------------------------------------
# One device
# ----------------------------------------------------------------------------------------------------------------


@dataclass
class _Rest:
    start_index: int
    start_s: float
    last_s: float
    n: int = 0
    acc_sum: np.ndarray = field(default_factory=lambda: np.zeros(3))
    gyr_sum: np.ndarray = field(default_factory=lambda: np.zeros(3))
    accepted: str | None = None
    """The pose (six-position) or role (turn360: ``first``/``second``) this rest was taken as."""
    warned: bool = False

    @property
    def mean_acc(self):
        return self.acc_sum / max(self.n, 1)

    @property
    def mean_gyr(self):
        return self.gyr_sum / max(self.n, 1)


def _face(mean_acc) -> tuple[str, float]:
    """The face pointing up and the tilt (deg) of gravity from that axis."""
    norm = float(np.linalg.norm(mean_acc))
    axis = int(np.argmax(np.abs(mean_acc)))
    pose = f"{AXES[axis]}_{'up' if mean_acc[axis] >= 0 else 'down'}"
    tilt = 90.0 if norm == 0 else math.degrees(math.acos(min(1.0, abs(float(mean_acc[axis])) / norm)))
    return pose, tilt


class DeviceGuide:
    """The protocol's state for one device (fed from that device's thread)."""

    def __init__(
        self, guide: ProtocolGuide, tracksys: str, names: list[str], channels, device: str, info: dict, rate_hz: float
    ) -> None:
        self.guide, self.tracksys = guide, tracksys
        self.protocol = guide.protocol
        points = [n[: -len("_acc_x")] for n in names if n.endswith("_acc_x")]
        if not points:
            raise ProtocolError(
                f"{tracksys}: --protocol {self.protocol.name} needs an accelerometer; this device records {names}"
            )
        self.point = points[0]
        index = {n: j for j, n in enumerate(names)}
        self._acc = [index[f"{self.point}_acc_{a}"] for a in AXES]
        self._gyr = [index[f"{self.point}_gyr_{a}"] for a in AXES] if f"{self.point}_gyr_x" in index else None
        self._flag = [index[f"{self.point}_flag_{a}"] for a in AXES] if f"{self.point}_flag_x" in index else None
        self.to_acc, self.to_gyr, self.note = _nominal_converters(device, info, channels, self.point)
        if self._gyr is None:
            self.to_gyr = None
        self.rate_hz = float(rate_hz) if rate_hz and rate_hz > 0 else 100.0
        self.window_n = max(2, int(round(guide.window_s * self.rate_hz)))
        self.hold_n = max(self.window_n, int(round(guide.hold_s * self.rate_hz)))
        self._window: collections.deque = collections.deque(maxlen=self.window_n)
        self._index = 0
        self._last_s = 0.0
        self._rest: _Rest | None = None
        self.accepted: dict[str, tuple[float, float]] = {}
        self.events: list[dict] = []
        self.complete = False
        # turn360
        self._first: _Rest | None = None
        self._turn_integral = np.zeros(3)
        self._turn_start_s: float | None = None
        self.turns_done = 0
        self.status = "waiting for the device to rest"
        self.say(self._intro())

    # -- messages ----------------------------------------------------------------------------------------------
    def say(self, text: str) -> None:
        """Tell the user ``text``, prefixed with this device's tracksys label."""
        self.guide._message(f"{self.tracksys}: {text}")

    def missing(self) -> list[str]:
        """Faces (six-position) not accepted yet, in the order they are asked for."""
        return [pose for pose in POSES if pose not in self.accepted]

    def _next(self) -> str:
        missing = self.missing()
        return (
            (f"next: {missing[0]} (lay it still with its {_pose_text(missing[0])}); still missing {', '.join(missing)}")
            if missing
            else "all six faces recorded"
        )

    def _intro(self) -> str:
        hold = f"{self.guide.hold_s:g} s"
        if self.protocol.name == "six-position":
            return (
                f"six-position calibration: lay the device still on a table on each of its six faces, {hold} "
                f"each, in any order; {self._next()}" + (f" [{self.note}]" if self.note else "")
            )
        return (
            f"360 deg turn: lay the device flat on a table beside a mark and leave it still {hold}; then turn "
            f"it by hand one full turn about the vertical back to the mark, and leave it still {hold} again"
            + (f" [{self.note}]" if self.note else "")
        )

    # -- samples -----------------------------------------------------------------------------------------------
    def feed(self, batch) -> list[dict]:
        """Samples ``[(time_s, row)]`` in recording order; returns the events completed by them."""
        if not batch:
            return []
        rows = np.asarray([row for _, row in batch], dtype=np.float64)
        times = [float(t) for t, _ in batch]
        acc = np.asarray(self.to_acc(rows[:, self._acc]), dtype=np.float64)
        gyr = None
        if self.to_gyr is not None:
            flags = rows[:, self._flag] if self._flag is not None else None
            gyr = np.asarray(self.to_gyr(rows[:, self._gyr], flags), dtype=np.float64)
        out: list[dict] = []
        for k, t in enumerate(times):
            g = gyr[k] if gyr is not None else None
            out.extend(self._sample(t, acc[k], g))
        return out

    def _quiet(self) -> bool:
        if len(self._window) < self.window_n:
            return False
        block = np.asarray([a for _, a, _ in self._window])
        if not np.all(np.isfinite(block)):
            return False
        mean = float(np.linalg.norm(block.mean(axis=0)))
        if mean == 0 or float(np.sqrt(block.var(axis=0).sum())) > ACC_REST_FRACTION * mean:
            return False
        if self.to_gyr is not None:
            rates = np.asarray([g for _, _, g in self._window])
            if not np.all(np.isfinite(rates)) or float(np.sqrt(rates.var(axis=0).sum())) > GYR_REST_RADPS:
                return False
        return True

    def _sample(self, t: float, acc, gyr) -> list[dict]:
        events: list[dict] = []
        self._window.append((t, acc, gyr))
        self._index += 1
        quiet = self._quiet()
        if (
            self.protocol.name == "turn360"
            and self._first is not None
            and self._first.accepted == "first"
            and gyr is not None
            and (self._rest is None or self._rest is not self._first)
        ):
            self._turn_integral += (gyr - self._first.mean_gyr) / self.rate_hz
        if quiet:
            if self._rest is None:
                first_t = self._window[0][0]
                self._rest = _Rest(self._index - self.window_n, first_t, t)
                for _, a, g in self._window:
                    self._rest.n += 1
                    self._rest.acc_sum += a
                    if g is not None:
                        self._rest.gyr_sum += g
            else:
                self._rest.n += 1
                self._rest.acc_sum += acc
                if gyr is not None:
                    self._rest.gyr_sum += gyr
                self._rest.last_s = t
            if self._rest.n >= self.hold_n and self._rest.accepted is None:
                events.extend(self._held(self._rest))
        elif self._rest is not None:
            rest, self._rest = self._rest, None
            events.extend(self._ended(rest))
        self._last_s = t
        return events

    def _span(self, rest: _Rest) -> tuple[float, float]:
        """A rest's event: from TRIM_S after its first quiet sample to a window before its last one (a slow start
        of the next move stays below the rest threshold for a while, and must not enter a pose's mean).
        """
        period = 1.0 / self.rate_hz
        onset = rest.start_s + TRIM_S
        end = rest.last_s + period - max(TRIM_S, self.guide.window_s)
        return onset, max(end - onset, period)

    # -- protocol logic --------------------------------------------------------------------------------------
    def _held(self, rest: _Rest) -> list[dict]:
        """``rest`` has lasted hold_s: take it (status and messages), events come when it ends."""
        pose, tilt = _face(rest.mean_acc)
        if tilt > self.guide.max_tilt_deg:
            if not rest.warned:
                rest.warned = True
                self.say(f"at rest, but tilted {tilt:.0f} deg from the nearest face ({pose}); lay it flat on a face")
            return []
        if self.protocol.name == "six-position":
            if self.complete:
                return []
            if pose in self.accepted or any(pose == r for r in self._pending_poses()):
                if not rest.warned:
                    rest.warned = True
                    self.say(f"{pose} is already recorded; {self._next()}")
                return []
            rest.accepted = pose
            self.accepted[pose] = (rest.start_s, rest.last_s)
            done = len(self.accepted)
            self.status = f"{done}/6 faces; " + self._next()
            self.say(f"pose {pose} accepted ({done}/6); {self._next()}")
            if not self.missing():
                self.complete = True
                self.say("six-position calibration complete: every face recorded; the recording may end")
            return []
        # turn360
        if self._first is None or self._first.accepted != "first":
            rest.accepted = "first"
            self._first = rest
            self._turn_integral = np.zeros(3)
            self.status = f"resting on {pose}: turn it one full turn about the vertical"
            self.say(
                f"rest on {pose} taken; now turn it by hand one full turn (360 deg) about the vertical, flat on "
                f"the table, back to the mark, and leave it still"
            )
            return []
        first_pose, _ = _face(self._first.mean_acc)
        if pose != first_pose:
            self.say(
                f"it ended on {pose}, not on {first_pose} where it started: a turn about the vertical keeps the "
                f"face; this rest is the new start, turn it again"
            )
            rest.accepted = "first"
            self._first = rest
            self._turn_integral = np.zeros(3)
            return []
        axis = AXES.index(first_pose[0])
        if self.to_gyr is not None:
            angle = abs(math.degrees(float(self._turn_integral[axis])))
            if abs(angle - 360.0) > TURN_TOLERANCE_DEG:
                self.say(
                    f"that turn came to {angle:.0f} deg about the vertical, not 360; this rest is the new "
                    f"start, turn it one full turn again"
                )
                rest.accepted = "first"
                self._first = rest
                self._turn_integral = np.zeros(3)
                return []
            measured = f" ({angle:.0f} deg with the nominal gyro scale)"
        else:
            measured = " (not checked: the gyro's nominal scale is unknown)"
        rest.accepted = "second"
        first = self._first
        events = [self._event(*self._span(first), "rest")]
        turn_onset = first.last_s + 1.0 / self.rate_hz - max(TRIM_S, self.guide.window_s)
        turn_end = rest.start_s + max(TRIM_S, self.guide.window_s)  # a slow end of the turn looks at rest
        events.append(self._event(turn_onset, turn_end - turn_onset, f"turn360_{AXES[axis]}"))
        self._first = None
        self.turns_done += 1
        self.say(f"turn about {AXES[axis]} accepted{measured}")
        if self.turns_done >= self.guide.turns:
            self.complete = True
            self.say("360 deg turn complete; the recording may end")
        else:
            self._first = rest
            rest.accepted = "first"
            self._turn_integral = np.zeros(3)
        return events

    def _pending_poses(self):
        return [self._rest.accepted] if self._rest is not None and self._rest.accepted else []

    def _ended(self, rest: _Rest) -> list[dict]:
        """A rest ended (motion or the end of the recording): write what it was taken as."""
        if rest.accepted in POSES:
            return [self._event(*self._span(rest), f"pose_{rest.accepted}")]
        if rest.accepted == "second":
            return [self._event(*self._span(rest), "rest")]
        if rest.accepted == "first" and self.protocol.name == "turn360":
            self._turn_integral = np.zeros(3)  # the turn starts now
        return []

    def finish(self) -> list[dict]:
        """The recording ended: a rest still going on is closed at the last sample."""
        events = []
        if self._rest is not None:
            rest, self._rest = self._rest, None
            events.extend(self._ended(rest))
        if not self.complete:
            if self.protocol.name == "six-position":
                self.say(
                    f"recording ended with face(s) {', '.join(self.missing())} missing; 'limbkit calibrate' "
                    f"needs all six: record again"
                )
            else:
                self.say("recording ended before a full turn between two rests was taken; record again")
        return events

    def _event(self, onset: float, duration: float, trial_type: str) -> dict:
        event = {"onset": float(onset), "duration": float(duration), "trial_type": trial_type}
        self.events.append(event)
        return event


# ----------------------------------------------------------------------------------------------------------------
# The guide and its displays
# ----------------------------------------------------------------------------------------------------------------


class TerminalDisplay:
    """Each new instruction as a printed line (on stderr by default, beside the progress line)."""

    def __init__(self, stream=None) -> None:
        self.stream = stream

    def __call__(self, guide: ProtocolGuide, new_messages: list[str]) -> None:
        """Print ``new_messages``, one line each, prefixed with the protocol's name."""
        stream = self.stream or sys.stderr
        for line in new_messages:
            stream.write(("\n" if stream.isatty() else "") + f"[{guide.protocol.name}] {line}\n")
        if new_messages:
            stream.flush()


class JupyterDisplay:
    """One output area kept up to date: a line per device (its state) and the latest instructions."""

    def __init__(self, last: int = 6) -> None:
        self.last = last
        self._handle = None
        self.text = ""

    def __call__(self, guide: ProtocolGuide, new_messages: list[str]) -> None:
        """Redraw the output area when the devices' states or the latest instructions changed."""
        lines = [f"{guide.protocol.name} protocol"]
        lines += [f"  {tracksys}: {device.status}" for tracksys, device in guide.devices.items()]
        lines += ["", *guide.messages[-self.last :]]
        text = "\n".join(lines)
        if text == self.text:
            return
        self.text = text
        try:
            from IPython.display import Pretty, display  # present only in a notebook
        except ImportError:
            return
        if self._handle is None:
            self._handle = display(Pretty(text), display_id=True)
        else:
            self._handle.update(Pretty(text))


def auto_display():
    """:class:`JupyterDisplay` inside an IPython kernel, else :class:`TerminalDisplay`."""
    try:
        from IPython import get_ipython  # present only in a notebook

        shell = get_ipython()
    except ImportError:
        shell = None
    if shell is not None and "IPKernelApp" in getattr(shell, "config", {}):
        return JupyterDisplay()
    return TerminalDisplay()


class ProtocolGuide:
    """Guides the user through a calibration protocol while ``limbkit record`` records (module docstring).

    Parameters
    ----------
    protocol : str or Protocol
        ``six-position`` or ``turn360`` (:data:`PROTOCOLS`).
    hold_s : float
        How long the device must rest on a face to take it (s of the recording's time).
    window_s : float
        Window of the moving standard deviation (s).
    max_tilt_deg : float
        Largest angle between gravity and the nearest axis for a rest to count as a face (``limbkit calibrate``
        accepts 20 deg).
    turns : int
        turn360: how many turns to take.
    display : callable, optional
        ``display(guide, new_messages)``, called from :meth:`show`; default :func:`auto_display`. ``False`` for
        none (the messages stay in :attr:`messages`).
    stop_when_done : bool
        The recorder ends the recording once every device has completed the protocol.
    """

    def __init__(
        self,
        protocol="six-position",
        *,
        hold_s: float = 3.0,
        window_s: float = 0.5,
        max_tilt_deg: float = 15.0,
        turns: int = 1,
        display=None,
        stop_when_done: bool = True,
    ) -> None:
        self.protocol = get_protocol(protocol)
        for name, value in (("hold_s", hold_s), ("window_s", window_s), ("max_tilt_deg", max_tilt_deg)):
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
                raise ProtocolError(f"protocol option {name} must be a positive number, got {value!r}")
        if not isinstance(turns, int) or turns < 1:
            raise ProtocolError(f"protocol option turns must be a positive whole number, got {turns!r}")
        self.hold_s, self.window_s, self.max_tilt_deg, self.turns = (
            float(hold_s),
            float(window_s),
            float(max_tilt_deg),
            turns,
        )
        self.display = auto_display() if display is None else display
        self.stop_when_done = stop_when_done
        self.devices: dict[str, DeviceGuide] = {}
        self.messages: list[str] = []
        self._shown = 0
        self._lock = threading.Lock()

    @property
    def task(self) -> str:
        """The protocol's BIDS task label (``sixpos``, ``turn360``)."""
        return self.protocol.task

    def _message(self, text: str) -> None:
        with self._lock:
            self.messages.append(text)

    def attach(self, tracksys: str, names: list[str], channels, device: str, info: dict, rate_hz: float) -> None:
        """Start guiding one device (the recorder calls it when the device's first samples arrive)."""
        guide = DeviceGuide(self, tracksys, list(names), channels, device, dict(info or {}), rate_hz)
        with self._lock:
            self.devices[tracksys] = guide

    def feed(self, tracksys: str, batch) -> list[dict]:
        """Samples ``[(time_s, row)]`` of one device; returns the events (onset, duration, trial_type) completed."""
        device = self.devices.get(tracksys)
        return device.feed(batch) if device is not None else []

    def finish(self, tracksys: str) -> list[dict]:
        """The recording ended: the last events of device ``tracksys`` (none for a device not guided)."""
        device = self.devices.get(tracksys)
        return device.finish() if device is not None else []

    @property
    def complete(self) -> bool:
        """Every device guided so far has completed the protocol."""
        with self._lock:
            devices = list(self.devices.values())
        return bool(devices) and all(d.complete for d in devices)

    def levels(self) -> dict:
        """The ``trial_type`` levels the protocol writes (for ``events.json``)."""
        return dict(self.protocol.levels)

    def show(self) -> None:
        """Hand the instructions that are new since the last call to the display."""
        with self._lock:
            new = self.messages[self._shown :]
            self._shown = len(self.messages)
        if self.display:
            self.display(self, new)


__all__ = [
    "ProtocolGuide",
    "Protocol",
    "PROTOCOLS",
    "ProtocolError",
    "get_protocol",
    "TerminalDisplay",
    "JupyterDisplay",
    "auto_display",
    "DeviceGuide",
]
