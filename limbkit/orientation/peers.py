"""Peer orientation filters adapted to limbkit's signature and frame, for side-by-side comparison.

Each adapter has the estimator signature ``f(gyr, acc, mag=None, *, fs_hz, **params) -> (N, 4)`` and
returns ``R_GS`` in NWU, scalar-first, with ``q[0]`` the initial orientation. Inputs go through the same
:func:`limbkit.orientation._inputs.prepare_inputs` as limbkit's own filters (gyroscope gaps bridged;
unusable accelerometer or magnetometer samples passed to the library as zeros, which every one of them
treats as "no measurement"). Every adapter starts from the same default orientation as limbkit's filters
(the acc&mag estimate of the first usable sample, :func:`limbkit.orientation.reference.initial_orientation`)
unless ``q0`` is given; the defaults of the other parameters are each library's own recommended values.

Frames and units, as read from each library's code and checked by the tests physically (a static sensor
in a known orientation gives the same quaternion from every estimator):

* ``ahrs`` Madgwick: its gravity reference is ``[0, 0, 1]`` and its field reference ``[bx, 0, bz]``: the
  Earth frame is x to magnetic north, z up, i.e. NWU, used as is. Its batch mode (constructor with data)
  starts magnetometer runs from an NED e-compass estimate and ignores ``q0``, so the adapter loops over
  ``updateIMU``/``updateMARG`` itself.
* ``ahrs`` Mahony: gravity ``[0, 0, 1]`` but field reference ``[0, by, bz]`` (north on y): ENU; the adapter
  converts ``q0`` to ENU and the result back to NWU.
* Both ``ahrs`` filters return the prediction unchanged, without any correction, for a sample whose
  gyroscope reads exactly zero: a perfectly still simulated sensor is never corrected by them.
* Madgwick, Mahony and Fusion compute their correction from the *previous* estimate and the *current*
  measurement (explicit Euler on ``q_dot(q[t-1], gyr[t], acc[t], mag[t])``, as their own batch modes do).
  During a rotation they therefore pull towards an orientation one sample old: on noise-free data an error
  of up to about ``|w| / fs_hz`` (0.9 deg at 1.6 rad/s and 100 Hz), smaller at high rates. VQF and
  limbkit's filters propagate first and correct the propagated estimate, and follow exactly. The adapters
  keep each library's own usage rather than re-pairing its inputs.
* ``vqf``: ENU, converted both ways; the initial orientation is set through the filter state
  (``gyrQuat``). ``vqf_6d`` uses the magnetometer, when given, only for the default initial heading.
* ``imufusion``: configured with its NWU convention; it wants the gyroscope in deg/s and the
  accelerometer in g, which the adapter converts. Its startup phase (a gain ramped down from 10 over the
  first 3 s, rejections off) is kept: skipped, a start more than the rejection threshold away from the
  truth would never be corrected.
"""

from __future__ import annotations

import numpy as np

from limbkit import frames
from limbkit.orientation._inputs import as_initial_quaternion, check_fs_hz, prepare_inputs
from limbkit.orientation.reference import initial_orientation


def _start(gyr, acc, mag, fs_hz, q0):
    prepared = prepare_inputs(gyr, acc, mag)
    fs_hz = check_fs_hz(fs_hz)
    q_start = initial_orientation(prepared) if q0 is None else as_initial_quaternion(q0)
    return prepared, fs_hz, q_start


def _ahrs_loop(filter_object, prepared, q_start, use_mag: bool) -> np.ndarray:
    out = np.empty((prepared.n_samples, 4))
    out[0] = q_start
    for k in range(1, prepared.n_samples):
        if use_mag:
            out[k] = filter_object.updateMARG(out[k - 1], prepared.gyr_rps[k], prepared.acc_mps2[k], prepared.mag[k])
        else:
            out[k] = filter_object.updateIMU(out[k - 1], prepared.gyr_rps[k], prepared.acc_mps2[k])
    return out


def madgwick(gyr, acc, mag=None, *, fs_hz, gain=None, q0=None) -> np.ndarray:
    """Madgwick's gradient-descent filter from ``ahrs`` (``ahrs.filters.Madgwick``).

    Parameters
    ----------
    gain : float or None
        The filter's beta; None uses ``ahrs``' recommended 0.033 without and 0.041 with a magnetometer.
    q0 : (4,) array_like or None
        Initial orientation (NWU); default the acc&mag estimate of the first usable sample.
    """
    from ahrs.filters import Madgwick  # optional peer library, needed only here

    prepared, fs_hz, q_start = _start(gyr, acc, mag, fs_hz, q0)
    use_mag = prepared.mag is not None
    if gain is None:
        gain = 0.041 if use_mag else 0.033
    filter_object = Madgwick(frequency=fs_hz, gain=float(gain))
    return _ahrs_loop(filter_object, prepared, q_start, use_mag)


def mahony(gyr, acc, mag=None, *, fs_hz, k_p=1.0, k_i=0.3, q0=None) -> np.ndarray:
    """Mahony's explicit complementary filter from ``ahrs`` (``ahrs.filters.Mahony``), ENU converted to NWU.

    Parameters
    ----------
    k_p, k_i : float
        Proportional and integral gains (``ahrs``' defaults 1.0 and 0.3).
    q0 : (4,) array_like or None
        Initial orientation (NWU); default the acc&mag estimate of the first usable sample.
    """
    from ahrs.filters import Mahony  # optional peer library, needed only here

    prepared, fs_hz, q_start = _start(gyr, acc, mag, fs_hz, q0)
    use_mag = prepared.mag is not None
    filter_object = Mahony(frequency=fs_hz, k_P=float(k_p), k_I=float(k_i))
    q_enu = _ahrs_loop(filter_object, prepared, frames.quat_enu_from_nwu(q_start), use_mag)
    return frames.quat_nwu_from_enu(q_enu)


def _vqf(gyr, acc, mag, fs_hz, q0, use_mag: bool, vqf_params: dict) -> np.ndarray:
    from vqf import VQF  # optional peer library, needed only here

    prepared, fs_hz, q_start = _start(gyr, acc, mag, fs_hz, q0)
    filter_object = VQF(1.0 / fs_hz, **vqf_params)
    state = filter_object.state
    state["gyrQuat"] = frames.quat_enu_from_nwu(q_start)
    filter_object.state = state
    # VQF integrates every sample it is given; limbkit's q[0] is the initial orientation, so sample 0
    # only reports it and VQF starts with sample 1.
    g, a = prepared.gyr_rps[1:], prepared.acc_mps2[1:]
    if use_mag:
        if prepared.mag is None:
            raise ValueError("vqf_9d needs a magnetometer (mag is None); use vqf_6d without one")
        result = filter_object.updateBatch(g, a, np.ascontiguousarray(prepared.mag[1:]))
        q_enu = result["quat9D"]
    else:
        q_enu = filter_object.updateBatch(g, a)["quat6D"]
    return np.concatenate([q_start[None], frames.quat_nwu_from_enu(q_enu)])


def vqf_9d(gyr, acc, mag, *, fs_hz, q0=None, **vqf_params) -> np.ndarray:
    """VQF (Laidig & Seel 2023) with magnetometer, from the ``vqf`` package (C++), ENU converted to NWU.

    ``vqf_params`` are passed to ``vqf.VQF`` (e.g. ``tauAcc``, ``tauMag``); its defaults are the
    recommended ones.
    """
    return _vqf(gyr, acc, mag, fs_hz, q0, True, vqf_params)


def vqf_6d(gyr, acc, mag=None, *, fs_hz, q0=None, **vqf_params) -> np.ndarray:
    """VQF without magnetometer (the magnetometer, when given, sets only the default initial heading)."""
    return _vqf(gyr, acc, mag, fs_hz, q0, False, vqf_params)


def imufusion_ahrs(
    gyr,
    acc,
    mag=None,
    *,
    fs_hz,
    gain=0.5,
    gyroscope_range_dps=2000.0,
    acceleration_rejection_deg=10.0,
    magnetic_rejection_deg=10.0,
    rejection_timeout_s=5.0,
    q0=None,
) -> np.ndarray:
    """The Fusion AHRS of x-io Technologies (``imufusion``), NWU convention.

    Parameters
    ----------
    gain : float
        Complementary gain (Fusion's default 0.5).
    gyroscope_range_dps : float
        Gyroscope range for the overrange detection, deg/s.
    acceleration_rejection_deg, magnetic_rejection_deg : float
        Error thresholds beyond which a measurement is rejected, deg (the values of Fusion's examples).
    rejection_timeout_s : float
        Time after which a rejected measurement is used again, s.
    q0 : (4,) array_like or None
        Initial orientation (NWU); default the acc&mag estimate of the first usable sample.
    """
    import imufusion  # optional peer library, needed only here

    prepared, fs_hz, q_start = _start(gyr, acc, mag, fs_hz, q0)
    settings = imufusion.AhrsSettings(
        fs_hz,
        imufusion.CONVENTION_NWU,
        float(gain),
        float(gyroscope_range_dps),
        float(acceleration_rejection_deg),
        float(magnetic_rejection_deg),
        int(round(rejection_timeout_s * fs_hz)),
    )
    filter_object = imufusion.Ahrs()
    filter_object.set_settings(settings)
    filter_object.set_sample_period(1.0 / fs_hz)
    filter_object.set_quaternion(q_start)
    gyr_dps = np.rad2deg(prepared.gyr_rps)
    acc_g = prepared.acc_mps2 / frames.GRAVITY_MPS2
    out = np.empty((prepared.n_samples, 4))
    out[0] = q_start
    if prepared.mag is None:
        for k in range(1, prepared.n_samples):
            filter_object.update_no_magnetometer(gyr_dps[k], acc_g[k])
            out[k] = filter_object.get_quaternion()
    else:
        mag_clean = prepared.mag
        for k in range(1, prepared.n_samples):
            filter_object.update(gyr_dps[k], acc_g[k], mag_clean[k])
            out[k] = filter_object.get_quaternion()
    return out
