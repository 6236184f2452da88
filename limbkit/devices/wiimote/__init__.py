"""Nintendo Wii Remote (RVL-CNT-01, -TR) and Wii MotionPlus: bytes to samples and back.

Pure functions only. Input reports (remote to host): :func:`decode_input` handles 0x20 status, 0x21 memory
read reply, 0x22 acknowledge and the data reports 0x30, 0x31, 0x35 and 0x37. Output reports (host to remote):
``encode_*`` build LEDs 0x11, reporting mode 0x12, status request 0x15, memory write 0x16 and read 0x17, and
:func:`decode_output` reads them back (for the device twin). The accelerometer is decoded at its full 10 bits
and converted with the EEPROM calibration (:func:`decode_accel_calibration`, checksum verified). The
MotionPlus is activated by :func:`motionplus_activation_reports`, its 6-byte payload is decoded by
:func:`decode_motionplus`, and :class:`MotionPlusScale` converts it to rad/s -- preferably from the device's
own calibration block (:func:`decode_motionplus_calibration`), otherwise with a documented constant.

Byte offsets include the report-id byte at offset 0 (as ``hidapi`` returns them); the layouts follow the
PROTOCOLS design note, section 2 (Linux ``hid-wiimote``, Dolphin, wiiuse, cwiid).

Raw sensor axes
---------------
Accelerometer: raw z points out of the face with the buttons (a remote lying flat, buttons up, reads about
+1 g on z, e.g. Dolphin's resting value 616 against the 512 zero) and raw y points along the remote towards
the IR camera (held upright, camera up, it reads +1 g on y). The sign of raw x (left or right) is
**unverified**: the references disagree on the handedness of the remote's axes. MotionPlus rates are returned
as yaw, roll and pitch counts exactly as the kernel, Dolphin and cwiid label them; their signs with respect to
the accelerometer axes are **unverified** without hardware. limbkit's sensor frame for the remote is
x along the remote towards the camera (raw y), z out of the button face (raw z), y = z cross x (to the left
when the buttons face up).

The reports, the memory map and the EEPROM calibration are in :mod:`limbkit.devices.wiimote.reports`, the
MotionPlus in :mod:`limbkit.devices.wiimote.motionplus`; every name is importable from this package.

After any 0x20 status report the remote stops sending data reports until the reporting mode (0x12) is sent
again; a reader must re-send it (see :func:`needs_reporting_mode_resend`).
"""

from __future__ import annotations

from limbkit.devices.wiimote.motionplus import (  # noqa: F401  (re-exported)
    MotionPlusCalibration,
    MotionPlusCalibrationRange,
    MotionPlusMode,
    MotionPlusRange,
    MotionPlusSample,
    MotionPlusScale,
    PassThroughFrame,
    decode_motionplus,
    decode_motionplus_calibration,
    encode_motionplus,
    encode_motionplus_calibration,
    extension_id_report,
    identify_extension,
    motionplus_activation_reports,
    motionplus_deactivation_reports,
    motionplus_detect_report,
    motionplus_scale,
)
from limbkit.devices.wiimote.reports import (  # noqa: F401  (re-exported)
    ACCEL_CALIBRATION_ADDRESS,
    ACCEL_CALIBRATION_COPY_ADDRESS,
    ACCEL_CALIBRATION_LENGTH,
    ACK,
    ACTIVE_MOTIONPLUS_CALIBRATION_ADDRESS,
    BUTTON_MASK,
    CHANNEL_DESCRIPTIONS,
    CORE,
    CORE_ACCEL,
    CORE_ACCEL_EXT16,
    CORE_ACCEL_IR10_EXT6,
    DATA_REPORT_IDS,
    EXTENSION_ID_ADDRESS,
    MOTIONPLUS_CALIBRATION_ADDRESS,
    MOTIONPLUS_CALIBRATION_LENGTH,
    MOTIONPLUS_ID_ADDRESS,
    PRODUCT_ID,
    PRODUCT_ID_TR,
    READ_MEMORY,
    READ_REPLY,
    REQUEST_STATUS,
    SET_LEDS,
    SET_REPORTING_MODE,
    SPACE_EEPROM,
    SPACE_REGISTERS,
    STATUS,
    VENDOR_ID,
    WRITE_MEMORY,
    AccelCalibration,
    Button,
    ReadMemory,
    RequestStatus,
    SetLeds,
    SetReportingMode,
    Vec3,
    WiimoteAck,
    WiimoteData,
    WiimoteInput,
    WiimoteOutput,
    WiimoteReadReply,
    WiimoteStatus,
    WriteMemory,
    assemble_memory,
    check_range,
    decode_accel_calibration,
    decode_input,
    decode_output,
    encode_accel_calibration,
    encode_input,
    encode_output,
    encode_read_memory,
    encode_reporting_mode,
    encode_write_memory,
    needs_reporting_mode_resend,
    read_accel_calibration_report,
)

__all__ = [
    "ACCEL_CALIBRATION_ADDRESS",
    "AccelCalibration",
    "Button",
    "MotionPlusCalibration",
    "MotionPlusCalibrationRange",
    "MotionPlusMode",
    "MotionPlusRange",
    "MotionPlusSample",
    "MotionPlusScale",
    "PassThroughFrame",
    "ReadMemory",
    "RequestStatus",
    "SetLeds",
    "SetReportingMode",
    "WiimoteAck",
    "WiimoteData",
    "WiimoteReadReply",
    "WiimoteStatus",
    "WriteMemory",
    "assemble_memory",
    "decode_accel_calibration",
    "decode_input",
    "decode_motionplus",
    "decode_motionplus_calibration",
    "decode_output",
    "encode_accel_calibration",
    "encode_input",
    "encode_motionplus",
    "encode_motionplus_calibration",
    "encode_output",
    "encode_read_memory",
    "encode_reporting_mode",
    "encode_write_memory",
    "extension_id_report",
    "identify_extension",
    "motionplus_activation_reports",
    "motionplus_deactivation_reports",
    "motionplus_detect_report",
    "motionplus_scale",
    "needs_reporting_mode_resend",
    "read_accel_calibration_report",
]
