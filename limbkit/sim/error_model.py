"""The sourced error-model table of the simulated devices: one row per parameter, each naming its source.

Every number the twin's devices use is a row of :data:`ERROR_MODEL`, with its source copied from the project's
sensor compilation (design document SENSORS.md, the section is named) and that document's ``[unverified]`` tag
where it has one. Three further tags appear:

* ``[stand-in]``: no datasheet value exists for the part (PS Move sensors, the MotionPlus gyros, residuals of a
  phone's calibration); the value was measured on a public recording of another low-cost IMU (``broad/``,
  ``imucal/``, ``tyrex/``, see the project's ``shared/data`` README) and is used in its place, labelled.
* ``[assumed]``: a modelling choice no source makes (a nominal raw scale, a correlation time); the source string
  gives the rationale.
* ``[derived]``: computed from other rows by the formula given.

Nothing here is tuned to reproduce the paper's results. Spread conventions (the ``draw`` column, used by
:func:`limbkit.sim.sensors.draw_unit`): ``uniform`` draws uniformly within ``±value`` (a quoted tolerance, typical
or guaranteed: no shape is invented inside it); ``normal`` draws with 1-sigma ``value`` (a measured spread or a
1-sigma specification); ``angle`` draws a rotation about a uniformly random axis by an angle uniform in
``[0, value]`` (a bound on a mounting misalignment).

The table also gives each device's output rate (:func:`sample_rate_hz`) and the raw scales of its words.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from limbkit import device_facts, frames

DEG = np.pi / 180.0
G = frames.GRAVITY_MPS2
REFERENCE_TEMPERATURE_C = 25.0
"""Temperature at which the datasheet offsets and sensitivities apply; temperature terms scale with T - 25 C."""

DEVICES = ("psmove", "wiimote", "phone", "mtx")

# Sources, quoted from SENSORS.md (section given) so that each row names where its number comes from.
_S_PAPER = "paper (Bai et al. 2020, Sec. III.A; SENSORS.md §1)"
_S_BROAD_GYR = (
    "measured on broad/ rest phases (SENSORS.md §5a: white-noise density std/sqrt(fs/2) "
    "0.00825 / 0.00712 / 0.00849 deg/s/√Hz) [stand-in]"
)
_S_BROAD_ACC = (
    "measured on broad/ rest phases (SENSORS.md §5a: white-noise density std/sqrt(fs/2) "
    "3.60e-3 / 3.88e-3 / 5.85e-3 m/s^2/√Hz) [stand-in]"
)
_S_BROAD_MAG = (
    "measured on broad/ rest phases (SENSORS.md §5a: magnetometer Welch ASD 0.11 uT/√Hz at 1-10 Hz, "
    "0.08 at 10-50 Hz; modelled white at the output rate with the 1-10 Hz value) [stand-in]"
)
_S_BROAD_TURN_ON = (
    "measured on broad/ (SENSORS.md §5a: gyro bias across-trial std 0.196 / 0.119 / 0.283 deg/s "
    "= 3.4e-3 / 2.1e-3 / 4.9e-3 rad/s, read as the turn-on-to-turn-on spread) [stand-in]"
)
_S_BROAD_RW_GYR = (
    "[derived] from broad/ (SENSORS.md §5a): Allan deviation still falls as tau^-1/2 up to "
    "tau = 15 s, so a rate random walk K obeys K*sqrt(tau/3) <= N/sqrt(tau), K <= sqrt(3)*N/15 s, "
    "with ARW N = 9.9e-5 / 8.9e-5 / 1.13e-4 rad/√s; the upper bound is used [stand-in]"
)
_S_BROAD_RW_ACC = (
    "[derived] from broad/ (SENSORS.md §5a): K <= sqrt(3)*N/15 s with the accelerometer Allan "
    "deviation at tau = 1 s N = 2.7e-3 / 2.8e-3 / 4.3e-3 m/s^2; the upper bound is used [stand-in]"
)
_S_IMUCAL_ACC_OFFSET = (
    "measured on imucal/ static faces (SENSORS.md §5b: six-position bias +0.537 / -0.616 / "
    "+0.399 m/s^2 of one uncalibrated unit); RMS over axes used as 1-sigma [stand-in]"
)
_S_IMUCAL_ACC_SCALE = (
    "measured on imucal/ static faces (SENSORS.md §5b: scale factor 0.9966 / 1.0024 / 1.0233 "
    "of one uncalibrated unit); RMS of the errors over axes used as 1-sigma [stand-in]"
)
_S_IMUCAL_GYR_OFFSET = (
    "measured on imucal/ (SENSORS.md §5b: gyro bias at rest -0.600 / -0.369 / +0.059 deg/s "
    "of one uncalibrated unit); RMS over axes (0.408 deg/s) used as 1-sigma [stand-in]"
)
_S_IMUCAL_GYR_SCALE = (
    "measured on imucal/ example_ferraris_session.csv: the x_rot / y_rot / z_rot 360 deg turns "
    "integrate (bias of the six faces removed) to 370.03 / 353.66 / 359.36 deg, scale errors "
    "+2.79 / -1.76 / -0.18 %; RMS over axes (1.91 %) used as 1-sigma [stand-in]"
)
_S_TYREX_HARD = (
    "measured on tyrex/ Guillaume_Nexus5_NoDist_AR magnetometer.txt (uncalibrated): ellipsoid "
    "centre (62.0, -53.5, 407.3) uT, agreeing with Android's bias columns; RMS over axes (240 uT) "
    "used as 1-sigma per axis [stand-in]"
)
_S_TYREX_SOFT_DIAG = (
    "measured on tyrex/ Guillaume_Nexus5_NoDist_AR magnetometer.txt: ellipsoid fit, "
    "volume-normalised distortion diagonal 1.011 / 1.050 / 0.943; RMS deviation from 1 "
    "(0.044) used as 1-sigma [stand-in]"
)
_S_TYREX_SOFT_OFF = (
    "measured on tyrex/ Guillaume_Nexus5_NoDist_AR magnetometer.txt: ellipsoid fit, "
    "off-diagonal terms -0.021 / 0.005 / -0.019; RMS (0.0165) used as 1-sigma [stand-in]"
)
_S_TYREX_RESIDUAL = (
    "measured on tyrex/ Guillaume_Nexus5_NoDist_AR magnetometer.txt: std of Android's "
    "successive hard-iron estimates within one recording 1.85 / 0.68 / 2.38 uT, RMS 1.79 uT, "
    "used as 1-sigma of the residual after the phone's own calibration [stand-in]"
)
_S_MT0100P = "Xsens MT0100P rev. N"


@dataclass(frozen=True)
class ErrorParameter:
    """One row of the error model.

    Attributes
    ----------
    device, sensor, parameter : str
        Which device (:data:`DEVICES`), which sensor (``acc gyr mag ori device``) and which quantity.
    value : float or tuple of float
        The number (per axis x, y, z when a tuple).
    unit : str
        Unit of ``value``.
    source : str
        Where the number comes from, with SENSORS.md's ``[unverified]`` tag where it has one.
    draw : str
        ``fixed`` (a constant), ``uniform`` (per unit within ±value), ``normal`` (1-sigma value), ``angle``
        (rotation angle uniform in [0, value] about a random axis).
    scope : str
        ``model`` (same for every unit), ``unit`` (drawn once per physical unit), ``power-up`` (drawn per
        session), ``sample`` (a noise or drift process).
    """

    device: str
    sensor: str
    parameter: str
    value: Any
    unit: str
    source: str
    draw: str = "fixed"
    scope: str = "model"


def _p(device, sensor, parameter, value, unit, source, draw="fixed", scope="model") -> ErrorParameter:
    return ErrorParameter(device, sensor, parameter, value, unit, source, draw, scope)


_GYR_RW = tuple(np.sqrt(3.0) * n / 15.0 for n in (9.9e-5, 8.9e-5, 1.13e-4))
_ACC_RW = tuple(np.sqrt(3.0) * n / 15.0 for n in (2.7e-3, 2.8e-3, 4.3e-3))
_GYR_TURN_ON = (3.4e-3, 2.1e-3, 4.9e-3)
_IMUCAL_ACC_OFFSET = float(np.sqrt(np.mean(np.square([0.537, -0.616, 0.399]))))
_IMUCAL_ACC_SCALE = float(np.sqrt(np.mean(np.square([-0.0034, 0.0024, 0.0233]))))
_IMUCAL_GYR_OFFSET = float(np.sqrt(np.mean(np.square([-0.600, -0.369, 0.059])))) * DEG
_IMUCAL_GYR_SCALE = 0.0191
MTX_GYR_TURN_ON_RAD_S = 0.5 * DEG
MTX_ACC_DISTURBANCE_DENSITY = 0.15
MTX_FILTER_WARMUP_S = 0.0

PSMOVE_ACC_COUNTS_PER_MPS2 = 32768.0 / (6.0 * G)
PSMOVE_GYR_COUNTS_PER_RAD_S = 32768.0 / (2000.0 * DEG)
PSMOVE_MAG_UT_PER_COUNT = 1200.0 / 2048.0
WIIMOTE_ACC_COUNTS_PER_G = 102.4
WIIMOTE_GYR_SLOW_COUNTS_PER_DEG_S = device_facts.MOTIONPLUS_SLOW_COUNTS_PER_DEG_S
WIIMOTE_GYR_FAST_COUNTS_PER_DEG_S = device_facts.MOTIONPLUS_FAST_COUNTS_PER_DEG_S

# One row per parameter, laid out as a table.
# fmt: off
ERROR_MODEL: tuple[ErrorParameter, ...] = (
    # ------------------------------------------------------------------ Sony PlayStation Move (CECH-ZCM1)
    _p("psmove", "device", "sample_rate_one_controller", device_facts.PSMOVE_SAMPLE_RATE_ONE_CONTROLLER_HZ, "Hz",
       "paper: 60/N Hz per controller for N controllers (30 Hz with two) (SENSORS.md §1)"),
    _p("psmove", "device", "mount_misalignment", 0.0, "deg",
       "not modelled: no housing-alignment figure for the Move in SENSORS.md §1"),
    _p("psmove", "acc", "range", 6.0 * G, "m/s^2",
       "paper (sec. on Move, eq. 17) [unverified against a Kionix datasheet: none found] (SENSORS.md §1a)"),
    _p("psmove", "acc", "counts_per_unit", PSMOVE_ACC_COUNTS_PER_MPS2, "count/(m/s^2)",
       "[assumed] the ±6 g range of the paper over the signed 16-bit word (moveonpc wiki: 16-bit word, zero "
       "0x8000; SENSORS.md §1, §6 'quantise to the device's own word length'): 32768/6 counts per g"),
    _p("psmove", "acc", "quantisation_step", 1.0 / PSMOVE_ACC_COUNTS_PER_MPS2, "m/s^2",
       "[derived] one count of the 16-bit word at the assumed scale"),
    _p("psmove", "acc", "offset", _IMUCAL_ACC_OFFSET, "m/s^2", _S_IMUCAL_ACC_OFFSET, "normal", "unit"),
    _p("psmove", "acc", "scale_error", _IMUCAL_ACC_SCALE, "1", _S_IMUCAL_ACC_SCALE, "normal", "unit"),
    _p("psmove", "acc", "cross_axis", 0.0, "1", "not modelled: KXSC4 cross-axis not found (SENSORS.md §1a)"),
    _p("psmove", "acc", "noise_density", (3.60e-3, 3.88e-3, 5.85e-3), "m/s^2/√Hz", _S_BROAD_ACC, "fixed",
       "sample"),
    _p("psmove", "acc", "bias_random_walk", _ACC_RW, "m/s^2/√s", _S_BROAD_RW_ACC, "fixed", "sample"),
    _p("psmove", "gyr", "range", 2000.0 * DEG, "rad/s",
       "[assumed] ±2000 deg/s over the 16-bit word: the 16-bit scale of both measured low-cost IMUs (SENSORS.md "
       "§5: 0.061 deg/s LSB); above the 480 deg/s (80 rpm) factory calibration reference (PROTOCOLS.md §1.4) "
       "and the >= 270 deg/s of paper E2 (SENSORS.md §1b: range, sensitivity unknown)"),
    _p("psmove", "gyr", "counts_per_unit", PSMOVE_GYR_COUNTS_PER_RAD_S, "count/(rad/s)",
       "[assumed] 32768 counts per 2000 deg/s (see range)"),
    _p("psmove", "gyr", "quantisation_step", 1.0 / PSMOVE_GYR_COUNTS_PER_RAD_S, "rad/s",
       "[derived] one count of the 16-bit word at the assumed scale"),
    _p("psmove", "gyr", "offset", _IMUCAL_GYR_OFFSET, "rad/s", _S_IMUCAL_GYR_OFFSET, "normal", "unit"),
    _p("psmove", "gyr", "scale_error", _IMUCAL_GYR_SCALE, "1", _S_IMUCAL_GYR_SCALE, "normal", "unit"),
    _p("psmove", "gyr", "cross_axis", 0.0, "1", "not modelled: gyro parts not identified (SENSORS.md §1b)"),
    _p("psmove", "gyr", "turn_on_bias", _GYR_TURN_ON, "rad/s", _S_BROAD_TURN_ON, "normal", "power-up"),
    _p("psmove", "gyr", "noise_density", (1.44e-4, 1.24e-4, 1.48e-4), "rad/s/√Hz", _S_BROAD_GYR, "fixed",
       "sample"),
    _p("psmove", "gyr", "bias_random_walk", _GYR_RW, "rad/s/√s", _S_BROAD_RW_GYR, "fixed", "sample"),
    _p("psmove", "mag", "range", 1200.0, "uT",
       "Linux IIO driver ak8974.c: ±12 Gauss, marked 'GUESSING' for the AK8974 [unverified] (SENSORS.md §1c)"),
    _p("psmove", "mag", "quantisation_step", PSMOVE_MAG_UT_PER_COUNT, "uT",
       "12-bit signed (-2048...2047) guessed -> 0.586 uT/LSB [unverified] (SENSORS.md §1c)"),
    _p("psmove", "mag", "hard_iron", 240.0, "uT", _S_TYREX_HARD, "normal", "unit"),
    _p("psmove", "mag", "soft_iron_diagonal", 0.044, "1", _S_TYREX_SOFT_DIAG, "normal", "unit"),
    _p("psmove", "mag", "soft_iron_off_diagonal", 0.0165, "1", _S_TYREX_SOFT_OFF, "normal", "unit"),
    _p("psmove", "mag", "noise_density", 0.11, "uT/√Hz", _S_BROAD_MAG, "fixed", "sample"),
    # ------------------------------------------------------------------ Nintendo Wii Remote + MotionPlus
    _p("wiimote", "device", "sample_rate_one_remote", 100.0, "Hz",
       "paper: 100 Hz with one remote, 50 Hz each with two (SENSORS.md §2)"),
    _p("wiimote", "device", "mount_misalignment", 1.0, "deg",
       "ADXL330 alignment: package ±1° [unverified] (SENSORS.md §2a)", "angle", "unit"),
    _p("wiimote", "acc", "range", 3.0 * G, "m/s^2",
       "ADXL330 datasheet Rev. A (2007), ±3 g min (SENSORS.md §2a); clipped at the guaranteed minimum"),
    _p("wiimote", "acc", "counts_per_unit", WIIMOTE_ACC_COUNTS_PER_G / G, "count/(m/s^2)",
       "≈ 102 counts/g (derived: ratiometric Vs/10 per g into a 10-bit ADC referenced to Vs) [unverified] "
       "(SENSORS.md §2a): 1024/10 = 102.4 counts/g"),
    _p("wiimote", "acc", "zero_counts", 512.0, "count",
       "10-bit, zero ≈ 512 counts (Linux hid-wiimote-modules.c decode; WiiBrew) (SENSORS.md §2a)"),
    _p("wiimote", "acc", "quantisation_step", (1.0, 2.0, 2.0), "count",
       "10-bit; X has 10 bits, Y and Z 9 bits (LSB always 0) (Linux hid-wiimote-modules.c; SENSORS.md §2a)"),
    _p("wiimote", "acc", "offset", 1.0 * G, "m/s^2",
       "zero-g level Vs/2 typ, spread about ±0.3 V (≈ ±1 g) [unverified] (SENSORS.md §2a)", "uniform", "unit"),
    _p("wiimote", "acc", "scale_error", 0.10, "1",
       "sensitivity 300 mV/g typ, 270-330 mV/g (±10 %) [unverified] (SENSORS.md §2a)", "uniform", "unit"),
    _p("wiimote", "acc", "cross_axis", 0.01, "1", "cross-axis sensitivity ±1 % [unverified] (SENSORS.md §2a)",
       "uniform", "unit"),
    _p("wiimote", "acc", "temp_offset_coefficient", 1e-3 * G, "m/s^2/°C",
       "zero-g drift vs temperature ±1 mg/°C [unverified] (SENSORS.md §2a)", "uniform", "unit"),
    _p("wiimote", "acc", "temp_scale_coefficient", 0.015e-2, "1/°C",
       "sensitivity vs temperature ±0.015 %/°C [unverified] (SENSORS.md §2a)", "uniform", "unit"),
    _p("wiimote", "acc", "noise_density", (280e-6 * G, 280e-6 * G, 350e-6 * G), "m/s^2/√Hz",
       "noise density 280 ug/√Hz (X, Y), 350 ug/√Hz (Z) [unverified] (SENSORS.md §2a)", "fixed", "sample"),
    _p("wiimote", "gyr", "zero_counts", 8192.0, "count",
       "14-bit per axis, zero ≈ 8192 (Linux hid-wiimote-modules.c; Dolphin MotionPlus.h) (SENSORS.md §2b)"),
    _p("wiimote", "gyr", "counts_per_unit_slow", WIIMOTE_GYR_SLOW_COUNTS_PER_DEG_S / DEG, "count/(rad/s)",
       "nominal scale, slow: 8192/440 = 18.6 LSB/(deg/s), full scale ±440 deg/s (Linux driver constant) "
       "(SENSORS.md §2b)"),
    _p("wiimote", "gyr", "counts_per_unit_fast", WIIMOTE_GYR_FAST_COUNTS_PER_DEG_S / DEG, "count/(rad/s)",
       "nominal scale, fast: 8192/2000 = 4.096 LSB/(deg/s), ±2000 deg/s (Linux driver constant) "
       "(SENSORS.md §2b)"),
    _p("wiimote", "gyr", "range", 2000.0 * DEG, "rad/s",
       "IDG-600 standard output ±2000 deg/s [unverified] (SENSORS.md §2b); the fast range"),
    _p("wiimote", "gyr", "offset", _IMUCAL_GYR_OFFSET, "rad/s", _S_IMUCAL_GYR_OFFSET, "normal", "unit"),
    _p("wiimote", "gyr", "scale_error", _IMUCAL_GYR_SCALE, "1", _S_IMUCAL_GYR_SCALE, "normal", "unit"),
    _p("wiimote", "gyr", "cross_axis", 0.0, "1",
       "not modelled: cross-axis not found for IDG-600 or X3500W (SENSORS.md §2b)"),
    _p("wiimote", "gyr", "turn_on_bias", _GYR_TURN_ON, "rad/s", _S_BROAD_TURN_ON, "normal", "power-up"),
    _p("wiimote", "gyr", "noise_density", (1.44e-4, 1.24e-4, 1.48e-4), "rad/s/√Hz",
       _S_BROAD_GYR + "; noise not found for IDG-600 or X3500W (SENSORS.md §2b)", "fixed", "sample"),
    _p("wiimote", "gyr", "bias_random_walk", _GYR_RW, "rad/s/√s", _S_BROAD_RW_GYR, "fixed", "sample"),
    # ------------------------------------------------------------------ Samsung Galaxy S II (GT-I9100)
    _p("phone", "device", "sample_rate", 100.0, "Hz",
       "[assumed] the paper states none; 100 Hz is the lowest ODR of the K3G/L3G4200D (100/200/400/800 Hz "
       "[unverified], SENSORS.md §3b), within the K3DH's 1-400 Hz, and equals the MTx rate"),
    _p("phone", "device", "mount_misalignment", 0.0, "deg", "not modelled: no alignment figure (SENSORS.md §3)"),
    _p("phone", "acc", "range", 2.0 * G, "m/s^2",
       "LIS3DH ranges ±2/4/8/16 g [unverified for K3DH] (SENSORS.md §3a); ±2 g, the range whose sensitivity is "
       "confirmed"),
    _p("phone", "acc", "quantisation_step", 1e-3 * G, "m/s^2",
       "1 mg/digit at ±2 g confirmed by ST support on community.st.com (SENSORS.md §3a)"),
    _p("phone", "acc", "offset", 40e-3 * G, "m/s^2",
       "zero-g offset ±40 mg typ (±2 g), LIS3DH DocID17530 Table 4 [unverified] (SENSORS.md §3a); drawn as the "
       "residual of the factory calibration", "uniform", "unit"),
    _p("phone", "acc", "scale_error", 0.01, "1",
       "sensitivity tolerance not confirmed (SENSORS.md §3a); residual of a factory calibration measured on broad/ "
       "(SENSORS.md §5a: norm of the mean at rest 9.818-9.909 m/s^2, offset/scale error up to ≈ 0.1 m/s^2 = 1 %) "
       "[stand-in]", "uniform", "unit"),
    _p("phone", "acc", "cross_axis", 0.0, "1", "not modelled: cross-axis not confirmed (SENSORS.md §3a)"),
    _p("phone", "acc", "temp_offset_coefficient", 0.5e-3 * G, "m/s^2/°C",
       "offset vs temperature ±0.5 mg/°C [unverified] (SENSORS.md §3a)", "uniform", "unit"),
    _p("phone", "acc", "temp_scale_coefficient", 0.01e-2, "1/°C",
       "sensitivity vs temperature ±0.01 %/°C [unverified] (SENSORS.md §3a)", "uniform", "unit"),
    _p("phone", "acc", "noise_density", 220e-6 * G, "m/s^2/√Hz",
       "noise density 220 ug/√Hz (normal mode) [unverified] (SENSORS.md §3a)", "fixed", "sample"),
    _p("phone", "acc", "bias_random_walk", _ACC_RW, "m/s^2/√s", _S_BROAD_RW_ACC, "fixed", "sample"),
    _p("phone", "gyr", "range", 500.0 * DEG, "rad/s",
       "L3G4200D ranges ±250/500/2000 deg/s, DocID 17116 Rev 3 (confirmed) (SENSORS.md §3b); ±500 is the "
       "smallest range above the 270 deg/s of the 45 rpm turntable [assumed choice]"),
    _p("phone", "gyr", "quantisation_step", 17.50e-3 * DEG, "rad/s",
       "sensitivity 17.50 mdps/digit at ±500 deg/s, DocID 17116 Table 3 [unverified] (SENSORS.md §3b)"),
    _p("phone", "gyr", "offset", 15.0 * DEG, "rad/s",
       "zero-rate level ±15 deg/s typ at ±500 deg/s [unverified] (SENSORS.md §3b); drawn as the residual of "
       "the factory calibration", "uniform", "unit"),
    _p("phone", "gyr", "scale_error", _IMUCAL_GYR_SCALE, "1",
       "sensitivity tolerance not found (SENSORS.md §3b); " + _S_IMUCAL_GYR_SCALE, "normal", "unit"),
    _p("phone", "gyr", "cross_axis", 0.0, "1", "not modelled: cross-axis not found (SENSORS.md §3b)"),
    _p("phone", "gyr", "temp_offset_coefficient", 0.03 * DEG, "rad/s/°C",
       "zero-rate change vs temperature ±0.03 deg/s/°C (250 dps) [unverified] (SENSORS.md §3b)", "uniform",
       "unit"),
    _p("phone", "gyr", "temp_scale_coefficient", 0.02 / 125.0, "1/°C",
       "[derived] sensitivity change vs temperature ±2 % over -40...85 °C [unverified] (SENSORS.md §3b), "
       "spread over the 125 °C span", "uniform", "unit"),
    _p("phone", "gyr", "turn_on_bias", _GYR_TURN_ON, "rad/s", _S_BROAD_TURN_ON, "normal", "power-up"),
    _p("phone", "gyr", "noise_density", 0.03 * DEG, "rad/s/√Hz",
       "rate noise density 0.03 deg/s/√Hz [unverified] (SENSORS.md §3b)", "fixed", "sample"),
    _p("phone", "gyr", "bias_random_walk", _GYR_RW, "rad/s/√s", _S_BROAD_RW_GYR, "fixed", "sample"),
    _p("phone", "mag", "range", 1200.0, "uT",
       "±1200 uT (diozero AK8975 driver header comment, citing the datasheet) (SENSORS.md §3c)"),
    _p("phone", "mag", "quantisation_step", 0.3, "uT",
       "13-bit, 0.3 uT/LSB (diozero AK8975 driver) (SENSORS.md §3c)"),
    _p("phone", "mag", "hard_iron", 1.79, "uT", _S_TYREX_RESIDUAL, "normal", "unit"),
    _p("phone", "mag", "soft_iron_diagonal", 0.044, "1",
       "[assumed] Android's calibration of the time estimates only the hard-iron offset, so the soft iron "
       "remains; " + _S_TYREX_SOFT_DIAG, "normal", "unit"),
    _p("phone", "mag", "soft_iron_off_diagonal", 0.0165, "1", _S_TYREX_SOFT_OFF, "normal", "unit"),
    _p("phone", "mag", "noise_density", 0.11, "uT/√Hz",
       "noise not confirmed for AK8975 (SENSORS.md §3c); " + _S_BROAD_MAG, "fixed", "sample"),
    # ------------------------------------------------------------------ Xsens MTx
    _p("mtx", "device", "sample_rate", 100.0, "Hz",
       "100 Hz (MT0100P default period 1152 = 100 Hz, PROTOCOLS.md §3.2); 50 Hz in the goniometer test "
       "(paper: 1500 samples in 30 s)"),
    _p("mtx", "device", "mount_misalignment", 3.0, "deg",
       "housing alignment: sensor frame to housing bottom < 3°, " + _S_MT0100P + " §4.1.1 (SENSORS.md §4a)",
       "angle", "unit"),
    _p("mtx", "device", "export_decimals", 6, "digits",
       "MT Manager text exports carry 6 decimals (xsens-mtmanager/ data_xsens.txt)"),
    _p("mtx", "acc", "range", 50.0, "m/s^2",
       "full scale ±50 m/s^2 (5 g, default), " + _S_MT0100P + " §4.4 (SENSORS.md §4c)"),
    _p("mtx", "acc", "quantisation_step", 100.0 / 65536.0, "m/s^2",
       "[derived] calibrated outputs come from 16-bit ADCs (" + _S_MT0100P + ", SENSORS.md §4): full span / 2^16"),
    _p("mtx", "acc", "cross_axis", 0.1 * DEG, "rad",
       "alignment error 0.1° Table 1 [unverified] (SENSORS.md §4c)", "uniform", "unit"),
    _p("mtx", "acc", "turn_on_bias", 0.02, "m/s^2",
       "bias stability 0.02 m/s^2 Table 1 [unverified] (SENSORS.md §4c), read as the spread of one power-up's "
       "residual bias", "normal", "power-up"),
    _p("mtx", "acc", "noise_density", 0.002, "m/s^2/√Hz",
       "noise density 0.002 m/s^2/√Hz (±50 m/s^2, Table 1) [unverified] (SENSORS.md §4c)", "fixed", "sample"),
    _p("mtx", "acc", "bias_random_walk", _ACC_RW, "m/s^2/√s",
       "no MTx figure; " + _S_BROAD_RW_ACC, "fixed", "sample"),
    _p("mtx", "gyr", "range", 1200.0 * DEG, "rad/s",
       "full scale ±1200 deg/s (MTx default), " + _S_MT0100P + " §4.4 (SENSORS.md §4b)"),
    _p("mtx", "gyr", "quantisation_step", 2400.0 * DEG / 65536.0, "rad/s",
       "[derived] 16-bit ADC (" + _S_MT0100P + ", SENSORS.md §4): full span / 2^16"),
    _p("mtx", "gyr", "cross_axis", 0.1 * DEG, "rad",
       "alignment error 0.1° Table 1 [unverified]; < 0.1° non-orthogonality confirmed in §4.1.1 (SENSORS.md §4b)",
       "uniform", "unit"),
    _p("mtx", "gyr", "turn_on_bias", MTX_GYR_TURN_ON_RAD_S, "rad/s",
       "bias repeatability (turn-on to turn-on bias stability) ±0.5 deg/s within one year: Xsens BASE article "
       "'Bias repeatability of gyroscopes', stated for the MTi 10/100 series, not the MTx (SENSORS.md §4b) "
       "[stand-in]. The MTx's own 'bias stability 1 deg/s (1σ)' (Table 1 [unverified], SENSORS.md §4b) is not "
       "used as the turn-on spread: it is no in-run figure (those are quoted in deg/h, the Allan minimum, IEEE "
       "Std 952) and Xsens specify turn-on repeatability separately; read as the bias's whole deviation over the "
       "operating temperature range and lifetime, it bounds the spread at 25 °C from above", "uniform", "power-up"),
    _p("mtx", "gyr", "noise_density", 0.1 * DEG, "rad/s/√Hz",
       "noise density 0.1 deg/s/√Hz at ±1200 deg/s, " + _S_MT0100P + " §4.4 (confirmed) (SENSORS.md §4b)",
       "fixed", "sample"),
    _p("mtx", "gyr", "bias_random_walk", _GYR_RW, "rad/s/√s",
       "in-run drift: no MTx figure (MT0100P gives no in-run bias stability); " + _S_BROAD_RW_GYR, "fixed",
       "sample"),
    _p("mtx", "mag", "range", 75.0, "uT", "full scale ±750 mGauss Table 1 [unverified] (SENSORS.md §4d)"),
    _p("mtx", "mag", "quantisation_step", 150.0 / 65536.0, "uT",
       "[derived] 16-bit ADC (" + _S_MT0100P + ", SENSORS.md §4): full span / 2^16"),
    _p("mtx", "mag", "cross_axis", 0.1 * DEG, "rad",
       "linearity / alignment / bandwidth 0.2 % FS / 0.1° / 10 Hz Table 1 [unverified] (SENSORS.md §4d)",
       "uniform", "unit"),
    _p("mtx", "mag", "turn_on_bias", 0.01, "uT",
       "bias stability 0.1 mGauss Table 1 [unverified] (SENSORS.md §4d)", "normal", "power-up"),
    _p("mtx", "mag", "noise_sigma", 0.05, "uT",
       "noise 0.5 mGauss (1σ) Table 1 [unverified] (SENSORS.md §4d); a per-sample sigma, not a density",
       "fixed", "sample"),
    _p("mtx", "mag", "normalisation", "local field magnitude", "—",
       "output unit: arbitrary units normalised to the local earth field at calibration, " + _S_MT0100P
       + " §4.5.2 (SENSORS.md §4d)"),
    _p("mtx", "ori", "onboard_filter", "error-state quaternion EKF with gyro-bias states (limbkit.sim.mtx_onboard)",
       "—",
       "MT0100P rev. N §3.2-3.3: XKF-3 integrates the rate gyros, "
       "stabilises inclination with gravity under 'the assumption that on average the acceleration due to the "
       "movement is zero' and heading with magnetic north, and estimates the gyro biases itself; Xsens publish "
       "no equations or gains, so the filter is limbkit's error-state EKF of that description, run on the twin's "
       "own calibrated MTx data (limbkit.sim.mtx_onboard)"),
    _p("mtx", "ori", "filter_gyr_noise_density", 0.1 * DEG, "rad/s/√Hz",
       "[derived] = mtx/gyr/noise_density (the filter's model of its own gyros: 0.1 deg/s/√Hz, " + _S_MT0100P
       + " §4.4)"),
    _p("mtx", "ori", "filter_gyr_bias_random_walk", max(_GYR_RW), "rad/s/√s",
       "[derived] = the largest axis of mtx/gyr/bias_random_walk (the twin's in-run drift, a [stand-in])"),
    _p("mtx", "ori", "filter_gyr_bias_initial_sigma", MTX_GYR_TURN_ON_RAD_S / np.sqrt(3.0), "rad/s",
       "[derived] 1-sigma of mtx/gyr/turn_on_bias (uniform within ±0.5 deg/s: 0.5/√3 deg/s)"),
    _p("mtx", "ori", "filter_acc_noise_density", 0.002, "m/s^2/√Hz",
       "[derived] = mtx/acc/noise_density (0.002 m/s^2/√Hz Table 1 [unverified], SENSORS.md §4c)"),
    _p("mtx", "ori", "filter_acc_disturbance_density", MTX_ACC_DISTURBANCE_DENSITY, "m/s^2/√Hz",
       "[assumed] XKF-3's zero-mean movement acceleration (MT0100P rev. N §3.2.1) as white noise of this density "
       "in the inclination update; Xsens give no value. 0.15 m/s^2/√Hz is about 1 m/s^2 (0.1 g) per sample at "
       "100 Hz and gives an inclination correction time constant of about 9 s; "
       "limbkit.sim.mtx_onboard.sensitivity_table shows the static and dynamic errors at 0.05 and 0.5"),
    _p("mtx", "ori", "filter_mag_weight", 1.0, "1",
       "magnetometer weighting factor 1 ('the magnetometer data is considered equal to the accelerometer data "
       "and this should be the default value'), MTi and MTx User Manual and Technical Documentation, © 2005 "
       "revision, §2.2.1 'Sensor fusion algorithm settings' (the MTx's filter before XKF-3; rev. N names no "
       "weights) [assumed for XKF-3]: heading variance = inclination variance / weight^2"),
    _p("mtx", "ori", "filter_warmup", MTX_FILTER_WARMUP_S, "s",
       "[assumed] how long the filter runs with the MTx at rest in its first pose before the recording starts: "
       "0, the MTx enters measurement mode with the recording's first sample and converges during the rest "
       "every protocol starts with ('the orientation output may need some time to stabilize once the MTi is "
       "put into measurement mode', Xsens BASE article 'MT Initialization time'); nothing says how long MT "
       "Manager ran before each of the paper's recordings; limbkit.sim.mtx_onboard.sensitivity_table shows 30 "
       "and 300 s"),
    _p("mtx", "ori", "resolution", 0.05, "deg",
       "angular resolution 0.05° (1σ of zero-mean angular random walk), " + _S_MT0100P
       + " §4.2 (SENSORS.md §4a); added to the filter's output as white noise per sample and axis about G (the "
       "filter's own output noise from the sensor noise is smaller)", "fixed", "sample"),
)
# fmt: on
# fmt: on


def error_model_table():
    """The error model as a table: one row per parameter.

    Returns
    -------
    pandas.DataFrame
        Columns ``device, sensor, parameter, value, unit, source, draw, scope`` (see :class:`ErrorParameter`).
    """
    columns = ("device", "sensor", "parameter", "value", "unit", "source", "draw", "scope")
    rows = [{c: getattr(p, c) for c in columns} for p in ERROR_MODEL]
    return pd.DataFrame(rows, columns=list(columns))


def parameter(device: str, sensor: str, name: str) -> ErrorParameter:
    """The row ``(device, sensor, name)`` of :data:`ERROR_MODEL`; KeyError naming it when absent."""
    for p in ERROR_MODEL:
        if (p.device, p.sensor, p.parameter) == (device, sensor, name):
            return p
    raise KeyError(f"error model has no parameter {device}/{sensor}/{name}")


def parameter_value(device: str, sensor: str, name: str, default=None) -> Any:
    """The value of the row ``(device, sensor, name)``; ``default`` when absent (KeyError if no default)."""
    try:
        return parameter(device, sensor, name).value
    except KeyError:
        if default is None:
            raise
        return default


def check_device(device: str) -> None:
    """ValueError naming the known devices unless ``device`` is one of :data:`DEVICES`."""
    if device not in DEVICES:
        raise ValueError(f"unknown device {device!r}; known devices: {DEVICES}")


def sample_rate_hz(device: str, units_connected: int = 1, *, goniometer: bool = False) -> float:
    """Output rate of ``device`` with ``units_connected`` units of that kind streaming at once.

    PS Move: 60/N Hz; Wii Remote: 100 Hz for one, 50 Hz for two (the paper gives no figure beyond two: 100/N);
    phone 100 Hz; MTx 100 Hz, or 50 Hz in the goniometer test.
    """
    check_device(device)
    if units_connected < 1:
        raise ValueError(f"units_connected must be >= 1, got {units_connected}")
    if device == "psmove":
        return float(parameter_value("psmove", "device", "sample_rate_one_controller")) / units_connected
    if device == "wiimote":
        return float(parameter_value("wiimote", "device", "sample_rate_one_remote")) / units_connected
    if device == "phone":
        return float(parameter_value("phone", "device", "sample_rate"))
    return 50.0 if goniometer else float(parameter_value("mtx", "device", "sample_rate"))
