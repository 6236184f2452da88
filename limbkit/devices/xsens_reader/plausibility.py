"""Whether decoded MTData could have come from an MTx: the sensors' full scales with a margin, a unit
quaternion, and how far the on-board orientation can turn between two samples.

An 8-bit checksum passes one corrupted frame in 256; these checks catch most of those that get through.
"""

from __future__ import annotations

import math

from limbkit.devices import xsens

QUATERNION_NORM_TOLERANCE = 1e-5
"""Largest accepted deviation of a quaternion's squared norm from one.

The MTx sends its orientation normalised; rounding each float32 component (relative error 2^-24) moves the
squared norm by at most about 2.4e-7, the twin's by at most 3e-7, 12.20 fixed point (step 2^-20) by at most 2e-6,
and the real MT Manager exports of the shared data (components printed with 6 decimals) stay within 1.5e-6.
1e-5 keeps a factor of five over the coarsest of these while a corrupted byte of any component's upper three
bytes moves the norm by far more (a change of 2^-15 relative in a component of 0.5 already gives 1.5e-5)."""

ACC_LIMIT_MPS2 = 225.0
"""Largest plausible calibrated acceleration component, m/s^2: the MTx's widest accelerometer option is
+-180 m/s^2 (SENSORS.md 4c; the default +-50), plus 25 % for the per-unit gain and misalignment of the factory
calibration, which can put a saturated ADC beyond the nominal full scale. The range option is not something the
Xbus dialogue reports, so the widest one is assumed."""
GYR_LIMIT_RAD_S = 26.2
"""Largest plausible calibrated rate of turn component, rad/s: +-1200 deg/s (20.9 rad/s, the MTx's widest and
default gyroscope range, SENSORS.md 4b) plus 25 % calibration margin."""
MAG_LIMIT = 4.5
"""Largest plausible normalised magnetic field component (|B| = 1 at calibration): the +-750 mGauss full scale
(SENSORS.md 4d) over the weakest geomagnetic field on Earth (about 220 mGauss) is 3.4, plus 25 % margin."""
TEMPERATURE_LIMITS_C = (-55.0, 125.0)
"""Plausible internal temperature, deg C: the usual limits of an on-board silicon temperature sensor."""
ORIENTATION_STEP_RAD = math.sqrt(3.0) * math.radians(1200.0)
"""Largest rotation rate the orientation output can follow, rad/s: every gyroscope axis at its +-1200 deg/s full
scale at once. Between two samples ``dt`` apart the on-board orientation turns by at most this times ``dt``."""
ORIENTATION_CORRECTION_RAD = math.radians(5.0)
"""Largest correction the on-board filter may add in one sample on top of the integrated rate, rad: the MTx's
dynamic accuracy is 2 deg RMS (SENSORS.md 4a), so a step of more than 5 deg beyond what the rate allows is not
a filter update."""


def _unit_quaternion(quaternion) -> bool:
    return quaternion is None or abs(math.fsum(q * q for q in quaternion) - 1.0) <= QUATERNION_NORM_TOLERANCE


def _within(values, limit: float) -> bool:
    """Every value finite and within +-limit (NaN fails the comparison)."""
    return values is None or all(-limit <= v <= limit for v in values)


def plausible_mtdata(sample: xsens.MTDataSample) -> bool:
    """Whether one MT's decoded MTData could have come from an MTx: every calibrated channel finite and within
    the sensor's full scale with a margin (:data:`ACC_LIMIT_MPS2`, :data:`GYR_LIMIT_RAD_S`, :data:`MAG_LIMIT`,
    :data:`TEMPERATURE_LIMITS_C`), the quaternion of unit norm (:data:`QUATERNION_NORM_TOLERANCE`), Euler
    angles within +-180 deg (pitch +-90) and a rotation matrix's entries within +-1.

    Raw ADC counts (output mode 0x4000) are unsigned 16-bit words: every value is one the ADC can give, so raw
    mode has no range to check (corruption is then caught only by the checksum and the counter).
    """
    if not (
        _within(sample.acc_mps2, ACC_LIMIT_MPS2)
        and _within(sample.gyr_rad_s, GYR_LIMIT_RAD_S)
        and _within(sample.mag, MAG_LIMIT)
    ):
        return False
    if sample.temperature_c is not None:
        low, high = TEMPERATURE_LIMITS_C
        if not low <= sample.temperature_c <= high:
            return False
    if sample.quaternion is not None and not (
        _within(sample.quaternion, 1.0 + QUATERNION_NORM_TOLERANCE) and _unit_quaternion(sample.quaternion)
    ):
        return False
    if sample.euler_deg is not None:
        roll, pitch, yaw = sample.euler_deg
        if not (-180.0 <= roll <= 180.0 and -90.0 <= pitch <= 90.0 and -180.0 <= yaw <= 180.0):
            return False
    return sample.matrix is None or _within(sample.matrix, 1.0 + QUATERNION_NORM_TOLERANCE)


def rotation_angle(q1, q2) -> float:
    """Angle in rad of the rotation between two unit quaternions (either sign)."""
    dot = abs(sum(a * b for a, b in zip(q1, q2, strict=True)))
    return 2.0 * math.acos(min(dot, 1.0))


def orientation_step_allowed(steps: int, period_s: float) -> float:
    """Largest plausible rotation of the on-board orientation over ``steps`` sample periods, rad (see
    :data:`ORIENTATION_STEP_RAD` and :data:`ORIENTATION_CORRECTION_RAD`); pi (anything) when it exceeds that.
    """
    return min(math.pi, steps * (ORIENTATION_STEP_RAD * period_s + ORIENTATION_CORRECTION_RAD))
