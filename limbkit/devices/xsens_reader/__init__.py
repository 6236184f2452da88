"""Live readers for the Xsens MTx over a serial port (Xbus protocol, legacy MTData 0x32).

Two readers share one implementation of the Xbus dialogue and of the MTData stream handling:

* :class:`MTxReader` -- one MTx connected directly (BID 0xFF; no Xbus Master).
* :class:`XbusMasterReader` -- an Xbus Master with several MTx daisy-chained behind it, on one serial line
  (the MTx-era way to run four units at once, as in the paper's static test).

The byte layouts are those of :mod:`limbkit.devices.xsens` (PROTOCOLS.md section 3); this module only adds
the dialogues. The MTx dialogue:

1. GoToConfig (0x30), sent again every 0.1 s until GoToConfigAck (0x31) arrives: a streaming MTx may miss a
   single request, and the MTData frames that arrive meanwhile are discarded.
2. ReqDID (0x00), ReqProductCode (0x1C), ReqFWRev (0x12): identification, kept in :attr:`MTxReader.info`.
3. SetOutputMode (0xD0), SetOutputSettings (0xD2), SetPeriod (0x04), SetOutputSkipFactor (0xD4, optional).
4. ReqConfiguration (0x0C): the data length the device will send must equal the one the output mode and
   settings give (:func:`limbkit.devices.xsens.mtdata_layout`), otherwise decoding would be wrong.
5. GoToMeasurement (0x10) and its ack; MTData follows.

The Xbus Master dialogue (:meth:`XbusMasterReader.configure`): GoToConfig to the master (BID 0xFF, repeated
until acknowledged); ReqDID of the master (it must have the Xbus Master type nibble, 0x001xxxxx);
ReqConfiguration, whose per-device blocks (PROTOCOLS.md 3.2) give the number of MTs and their device ids, the
MT in block ``i`` (0-based) having bus id ``i + 1``; SetOutputMode and SetOutputSettings for each MT;
SetPeriod (and SetOutputSkipFactor) on the master; ReqConfiguration again, checking each MT's data length;
GoToMeasurement. The per-MT Set messages are addressed with BID = the MT's bus id (1..N), and their acks are
accepted from that bus id or from the master (0xFF) [unverified: PROTOCOLS.md does not say whether a real
master expects per-MT addressing or broadcasts a BID 0xFF setting to every MT, nor which BID the ack carries].
Each MT's data length in the Configuration is expected to be its block length without a sample counter
(:func:`~limbkit.devices.xsens.mtdata_layout` with ``sample_counter=False``), since the master's MTData holds a
single counter of its own [unverified on hardware]. SetPeriod and SetOutputSkipFactor go to the master, which
paces the bus [unverified].

Every step waits about a second for its reply and retries a few times; when it fails, the
:class:`~limbkit.devices.errors.DeviceProtocolError` names the step and what came back instead (an Error
0x42 message is decoded with its meaning). A WakeUp (0x3E, the device was just powered or reset) is answered
with WakeUpAck (0x3F) during the dialogue so that the device stays in configuration mode.

Baud rate: when the reader is given no baud rate and its transport is a
:class:`~limbkit.devices.transport.SerialTransport` (possibly inside a
:class:`~limbkit.devices.transport.TappedTransport`), it tries the rates of :data:`BAUDRATE_CANDIDATES` in
turn with GoToConfig, like :func:`find_baudrate` does for a port name.

Units and frames of the samples: acceleration m/s^2 and rate of turn rad/s in the sensor frame S (fixed to the
housing), magnetic field normalised to the Earth field (|B| = 1, arbitrary units) in S, orientation as the
scalar-first quaternion R_GS rotating S to the MTx global frame (x magnetic north, y west, z up: NWU).
"""

from __future__ import annotations

from limbkit.devices.xsens_reader.baudrate import BAUDRATE_CANDIDATES, find_baudrate
from limbkit.devices.xsens_reader.dialogue import ERROR_CODES, describe_frame, mid_name
from limbkit.devices.xsens_reader.master import MT_ADDRESSING, XbusMasterReader
from limbkit.devices.xsens_reader.mtx import MTxReader
from limbkit.devices.xsens_reader.plausibility import (
    ACC_LIMIT_MPS2,
    GYR_LIMIT_RAD_S,
    MAG_LIMIT,
    ORIENTATION_CORRECTION_RAD,
    ORIENTATION_STEP_RAD,
    QUATERNION_NORM_TOLERANCE,
    TEMPERATURE_LIMITS_C,
    orientation_step_allowed,
    plausible_mtdata,
)

__all__ = [
    "MTxReader",
    "XbusMasterReader",
    "find_baudrate",
    "BAUDRATE_CANDIDATES",
    "ERROR_CODES",
    "MT_ADDRESSING",
    "describe_frame",
    "mid_name",
    "plausible_mtdata",
    "orientation_step_allowed",
    "QUATERNION_NORM_TOLERANCE",
    "ACC_LIMIT_MPS2",
    "GYR_LIMIT_RAD_S",
    "MAG_LIMIT",
    "TEMPERATURE_LIMITS_C",
    "ORIENTATION_STEP_RAD",
    "ORIENTATION_CORRECTION_RAD",
]
