"""Facts about the devices that the decoders, the twin and calibration all read: one place for each.

This module sits low (beside the data model) and imports nothing of limbkit, so that the simulator and the
calibration can know what a device's channels are without importing the device decoders.
"""

from __future__ import annotations

PSMOVE_CHANNEL_DESCRIPTIONS = {
    "acc": "accelerometer, signed 16-bit word (0x8000 removed)",
    "gyr": "gyroscope, signed 16-bit word (0x8000 removed)",
    "mag": "magnetometer, 12-bit signed, y axis negated as the controller reports it",
}
"""What each raw channel of a PS Move recording is: one text for the simulated dataset and for recordings."""

WIIMOTE_CHANNEL_DESCRIPTIONS = {
    "acc": "ADXL330 accelerometer, 10-bit counts (zero about 512; Y and Z have LSB 0)",
    "gyr": "MotionPlus gyroscope, 14-bit counts (zero about 8192), range per the flag channel",
    "flag": "MotionPlus range of the gyro axis: 1 = fast (8192/2000 counts per deg/s), 0 = slow "
    "(8192/440 counts per deg/s); the report's 'slow' bit is its complement",
}
"""What each raw channel of a Wii Remote + MotionPlus recording is: one text for the simulated dataset and for
recordings."""

XSENS_CHANNEL_DESCRIPTIONS = {
    "acc": "calibrated acceleration (specific force)",
    "gyr": "calibrated rate of turn",
    "mag": "calibrated magnetic field normalised to the local Earth field (|B| = 1)",
    "ori": "orientation of the on-board Xsens filter, R_GS (NWU)",
}
"""What each channel of a calibrated-mode MTx recording is: one text for the simulated dataset and recordings."""

PSMOVE_SAMPLE_RATE_ONE_CONTROLLER_HZ = 60.0
"""Samples per second of one PS Move controller streaming alone; N controllers share it (60/N Hz each). Bai et
al. 2020, section on the PS Move (unverified on hardware; psmoveapi assumes at least 120 samples/s)."""

# Raw ranges: the first and last count each ADC word can carry (what a saturated axis reads). The decoders' tests
# check these against what the decoders produce from all-0x00 and all-0xFF reports.
PSMOVE_RAW_RANGE = (-32768, 32767)
"""PS Move accelerometer and gyro: signed 16-bit words (offset binary 0x8000 removed)."""
WIIMOTE_ACC_RAW_RANGE = (0, 1023)
"""Wii Remote accelerometer: 10-bit counts (Y and Z carry their LSB as 0, so they top out at 1022)."""
WIIMOTE_ACC_RAW_RANGES = ((0, 1023), (0, 1022), (0, 1022))
"""Wii Remote accelerometer per axis x, y, z: Y and Z carry their LSB as 0, so their highest count is 1022."""
MOTIONPLUS_RAW_RANGE = (0, 16383)
"""MotionPlus gyro: 14-bit unsigned counts."""

MOTIONPLUS_ZERO_COUNTS = 8192.0
"""Nominal MotionPlus zero rate, counts (Linux hid-wiimote)."""
MOTIONPLUS_SLOW_COUNTS_PER_DEG_S = 8192.0 / 440.0
"""Nominal MotionPlus sensitivity in the slow range, full scale ±440 deg/s (Linux hid-wiimote)."""
MOTIONPLUS_FAST_COUNTS_PER_DEG_S = 8192.0 / 2000.0
"""Nominal MotionPlus sensitivity in the fast range, full scale ±2000 deg/s (Linux hid-wiimote)."""
