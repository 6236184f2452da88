"""Live readers: configure a device over a :class:`~limbkit.devices.transport.Transport`, then decode samples.

A reader knows one device's dialogue (PS Move, Wii Remote + MotionPlus, Xsens MTx) and nothing of files;
``limbkit record`` (:mod:`limbkit.devices.recorder`) runs one reader per device on its own thread and writes what they
return. The device readers are :class:`limbkit.devices.psmove_reader.PSMoveReader`,
:class:`limbkit.devices.wiimote_reader.WiimoteReader` and :class:`limbkit.devices.xsens_reader.MTxReader`.

Channels
--------
:meth:`Reader.channels` lists what each :class:`Sample` carries, in file order, as :class:`ChannelSpec` (a
``kind`` of :data:`limbkit.recording.CHANNEL_TYPES` with its width, units and description). They are the
same channels, with the same units and descriptions, as the simulated dataset of that device
(``data/raw``), so a recording made with real hardware goes through ``limbkit calibrate`` unchanged.
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from dataclasses import dataclass

from limbkit.devices.transport import Transport


@dataclass(frozen=True)
class ChannelSpec:
    """One quantity of a device's samples.

    Attributes
    ----------
    kind : str
        ``acc``, ``gyr``, ``mag``, ``ori``, ``temp``, ``counter``, ``flag`` ...
        (:data:`limbkit.recording.CHANNEL_TYPES`).
    width : int
        1 (scalar), 3 (x, y, z) or 4 (w, x, y, z).
    units : str
        BIDS units, ``"n/a"`` for raw device units.
    raw_units : str
        ``"count"``, ``"boolean"``, ``"a.u."`` ... or ``"n/a"`` for SI channels.
    reference_frame : str
        ``"local"`` (sensor axes) or ``"global"``.
    description : str
        What the channel is, as a person reading ``channels.tsv`` needs it.
    integer : bool
        True for counts, flags and counters (written as integers).
    tracked_point : str or None
        None for a device that is one tracked point (named after its tracksys label); for a device carrying
        several sensors (an Xsens Xbus Master with its MTx), the sensor the channel belongs to.
    """

    kind: str
    width: int
    units: str
    raw_units: str
    reference_frame: str
    description: str
    integer: bool
    tracked_point: str | None = None

    @property
    def key(self) -> str:
        """The key of this channel in :attr:`Sample.values`: the kind, or ``<tracked_point>_<kind>``."""
        return self.kind if self.tracked_point is None else f"{self.tracked_point}_{self.kind}"


@dataclass
class Sample:
    """One decoded sensor sample.

    Attributes
    ----------
    host_time_s : float
        ``time.monotonic()`` when the bytes carrying it were read (for a report holding two samples, the older
        one gets this time minus one sample period).
    values : dict
        ``ChannelSpec.key -> tuple`` (the kind, for single-sensor devices) for every channel of the reader's
        :meth:`~Reader.channels`, in their widths.
    counter : int or None
        The device's sequence counter as sent (PS Move 0..15, MTx 0..65535), None for devices without one.
    missed : int
        Reports or samples the counter says were lost just before this sample.
    """

    host_time_s: float
    values: dict
    counter: int | None = None
    missed: int = 0


@dataclass
class ReaderStats:
    """Running totals of one reader, shown on the progress line and written to the recording's sidecar."""

    samples: int = 0
    frames: int = 0
    """Reports or messages decoded."""
    corrupt: int = 0
    """Reports or frames that failed to decode (bad length, bad checksum, unknown id)."""
    skipped_bytes: int = 0
    """Bytes a stream parser discarded while resynchronising."""
    missed: int = 0
    """Samples or reports the device counter says were lost."""
    ignored: int = 0
    """Well-formed reports that carry no sample (status, acknowledge, pass-through frames)."""


class Reader(ABC):
    """One device's dialogue over a transport.

    Subclasses set :attr:`device` (``"psmove"``, ``"wiimote"``, ``"mtx"``), :attr:`counter_modulus`, and after
    :meth:`configure`, :attr:`rate_hz`.
    """

    device: str = ""
    counter_modulus: int | None = None
    manufacturer: str = ""
    model_name: str = ""

    def __init__(self, transport: Transport) -> None:
        self.transport = transport
        self.stats = ReaderStats()
        self.rate_hz: float = 0.0
        self.info: dict = {}
        """Facts read from the device during :meth:`configure` (serial, firmware, calibration blocks ...),
        kept in the recording's ``*_motion.json`` under ``limbkit.device_info``."""

    @abstractmethod
    def configure(self) -> None:
        """Bring the device into streaming: read what it knows about itself, set its mode, start data.

        Raises :class:`~limbkit.devices.errors.DeviceProtocolError` naming the step that failed.
        """

    @abstractmethod
    def channels(self) -> list[ChannelSpec]:
        """The channels of every :class:`Sample`, in file order."""

    @abstractmethod
    def poll(self, timeout_s: float) -> list[Sample]:
        """Read what has arrived within ``timeout_s`` and return its samples (possibly none).

        Malformed bytes are counted in :attr:`stats`, never raised. Raises
        :class:`~limbkit.devices.errors.DeviceDisconnected` when the device goes away.
        """

    def stop(self) -> None:  # noqa: B027 - a device without a stop command keeps this no-op
        """Ask the device to stop streaming where the protocol allows it; errors are ignored."""

    def close(self) -> None:
        """Stop and release the transport."""
        try:
            self.stop()
        finally:
            self.transport.close()


def now() -> float:
    """The host clock all readers stamp samples with."""
    return time.monotonic()


__all__ = ["ChannelSpec", "Sample", "ReaderStats", "Reader", "now"]
