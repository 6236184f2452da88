"""Simulated Xsens devices on a real pseudo-terminal: an MTx (:class:`MTxTwin`) and an Xbus Master with several
MTx behind it (:class:`XbusMasterTwin`); they answer the Xbus configuration dialogue and stream MTData.

:class:`MTxTwin` opens a pseudo-terminal pair (``os.openpty``) and plays the device end on the master side,
so that a :class:`~limbkit.devices.transport.SerialTransport` (pyserial) on :attr:`MTxTwin.port` reads and
writes a real serial device node, end to end, exactly as it would an MTx on an FTDI cable. Every byte it
sends is built with the encoders of :mod:`limbkit.devices.xsens` (PROTOCOLS.md section 3).

What it does, like an MTx connected directly (BID 0xFF):

* On :meth:`~MTxTwin.start` it sends WakeUp (0x3E) and stays in configuration mode (as if the host had
  answered WakeUpAck), unless ``measuring_at_start`` makes it stream at once (an MTx whose WakeUp nobody
  acknowledged).
* Configuration mode: GoToConfig, ReqDID, ReqProductCode, ReqFWRev, Req/Set OutputMode, OutputSettings,
  Period, OutputSkipFactor, Baudrate, ErrorMode, ReqDataLength, ReqConfiguration (``encode_configuration`` of
  the current settings), ResetOrientation, Reset (ack then WakeUp) and WakeUpAck are answered;
  SetOutputConfiguration (0xC0, Mark IV only) gets Error 0x04 as a real MTx gives it, and so does any other
  MID. An output mode the twin cannot produce (auxiliary, position, velocity, status, raw GPS: MTi / MTi-G
  outputs) and settings the layout rejects get Error 0x21 (invalid parameter) [unverified: which code a real
  MTx uses]; a period of 0 gets Error 0x03.
* GoToMeasurement: ack, then one MTData (0x32) message per output period (``period * (skip factor + 1)``
  ticks of 1/115200 s). In measurement mode only GoToConfig, Reset and ResetOrientation are acted on; other
  requests are ignored [unverified: real firmware may answer some of them].

Values: message ``i`` carries sample ``i`` of :func:`~limbkit.devices.twins.source.twin_recording` ("mtx";
:func:`~limbkit.devices.twins.source.sample_at`, so the session repeats after 92 s), one sample per message
whatever the period. With ``task=`` the twin plays an arm task instead
(:func:`~limbkit.devices.twins.source.arm_playback`: the same unit strapped to the upper arm or the forearm): the
messages fall due on the grid ``epoch + m * output period`` of its
:class:`~limbkit.devices.twins.source.PlaybackEpoch` (shared by the twins open at the same time unless one is
given), the first one the first due after GoToMeasurement, and message ``m`` carries the arm-task sample measured
at that time (sample ``round(m * period * 100 Hz)`` of the 100 Hz playback), so the motion follows the host clock
whatever the configured period; the sample counter counts the messages as above.

Calibrated acc (m/s^2), gyr (rad/s), mag (normalised) and the orientation quaternion
are put on the wire in the configured real format (float32 by default, so the host receives the recording's
values rounded to float32). Euler angles are derived from the quaternion (Z-Y'-X'', degrees, sent as roll,
pitch, yaw); the matrix is R_GS sent row by row (a b c = first row) [unverified: the row/column order of real
MTx output]. Temperature (mode 0x0001) is the session's 25.0 deg C. Raw mode (0x4000) sends counts made from
the calibrated values as ``clip(32768 + round(value / step), 0, 65535)`` with the steps of :data:`RAW_STEPS`
(full scale +-50 m/s^2, +-1200 deg/s, +-2 normalised field units, temperature 1/16 deg C per count): a
twin convention, not the unit-specific ADC transfer function of a real MTx. The sample counter starts at
``counter_start`` (0) and wraps at 65536.

Everything sent in measurement is in :attr:`MTxTwin.sent` as ``(counter, MTDataSample)`` (the sample decoded
from the uncorrupted bytes, i.e. exactly the values on the wire); frames with a corrupted byte are in
:attr:`MTxTwin.corrupted` by counter.

:class:`XbusMasterTwin` is an :class:`MTxTwin` whose device is a master (device id type nibble 0x1) with N MTx
at bus ids 1..N: the master answers at BID 0xFF, each MT at its bus id, ReqConfiguration lists one block per
MT, and each measurement message is one master MTData (a u16 counter, then every MT's block in bus order;
PROTOCOLS.md 3.4). See its docstring for what it plays and which of its answers are conventions.
"""

from __future__ import annotations

from limbkit.devices.twins.xsens.master import (
    DEFAULT_MASTER_DEVICE_ID,
    DEFAULT_MASTER_PRODUCT_CODE,
    XbusMasterTwin,
    default_mt_device_ids,
)
from limbkit.devices.twins.xsens.mtx import DEFAULT_DEVICE_ID, DEFAULT_FIRMWARE, DEFAULT_PRODUCT_CODE, MTxTwin
from limbkit.devices.twins.xsens.samples import RAW_STEPS, TEMPERATURE_C, mtdata_sample

__all__ = [
    "MTxTwin",
    "XbusMasterTwin",
    "RAW_STEPS",
    "TEMPERATURE_C",
    "DEFAULT_DEVICE_ID",
    "DEFAULT_PRODUCT_CODE",
    "DEFAULT_FIRMWARE",
    "DEFAULT_MASTER_DEVICE_ID",
    "DEFAULT_MASTER_PRODUCT_CODE",
    "default_mt_device_ids",
    "mtdata_sample",
]
