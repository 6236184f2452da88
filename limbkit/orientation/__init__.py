"""Orientation estimation (paper Sec. III.B.1): the paper's four estimators, compiled twins, peer filters.

Every estimator shares one signature, ``f(gyr, acc, mag=None, *, fs_hz, **params) -> (N, 4)``: sensor-frame
``gyr`` (rad/s), ``acc`` (m/s^2, specific force) and optional ``mag`` (any unit), sampled at ``fs_hz``, in;
the orientation ``R_GS`` (sensor to the North-West-Up global frame) as scalar-first quaternions out, with
``q[0]`` the initial orientation (by default the acc&mag estimate of the first usable sample). The
defaults of every function are its recommended parameters, so that notebooks and benchmarks can loop over
:data:`ESTIMATORS`.

* The paper's estimators, readable reference implementations (:mod:`.reference`): :func:`acc_mag`
  (eq. 1-3), :func:`gyro` (eq. 4-5, exact exponential or the paper's small-angle step), :func:`complementary`
  (eq. 8, Euler-angle blend) and its singularity-free quaternion form :func:`complementary_quaternion`,
  and :func:`kalman` (eq. 9-14 on ``filterpy``).
* Their compiled twins (:mod:`.fast`, numba; equal to the references to 1e-9, several million samples per
  second, optional batch axis for parameter sweeps): :func:`gyro_fast`, :func:`complementary_fast`,
  :func:`complementary_quaternion_fast`, :func:`kalman_fast`.
* Peer filters adapted to the same signature and frame (:mod:`.peers`): :func:`madgwick` and
  :func:`mahony` (``ahrs``), :func:`vqf_6d` and :func:`vqf_9d` (``vqf``), :func:`imufusion_ahrs`.
* Input handling (:mod:`._inputs`): the bad-sample policy, :func:`prepare_inputs`, and
  :func:`check_sampling` for a time vector against ``fs_hz``.

Importing this package loads numpy and scipy only; numba, filterpy and the peer libraries are imported by
the functions that need them.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from limbkit.orientation._inputs import (
    InputQualityWarning,
    PreparedInputs,
    SamplingCheck,
    as_vector_series,
    check_sampling,
    prepare_inputs,
)
from limbkit.orientation.fast import (
    complementary_fast,
    complementary_quaternion_fast,
    gyro_fast,
    gyro_small_angle_fast,
    kalman_fast,
)
from limbkit.orientation.limbkit_filter import (
    complementary_bias_fast,
    complementary_bias_reference,
    kalman_bias_fast,
    kalman_bias_reference,
    limbkit_fast,
    limbkit_reference,
)
from limbkit.orientation.peers import imufusion_ahrs, madgwick, mahony, vqf_6d, vqf_9d
from limbkit.orientation.reference import (
    COMPLEMENTARY_TIME_CONSTANT_S,
    KALMAN_ACC_NOISE_MPS2,
    KALMAN_GYR_NOISE_RPS,
    KALMAN_INITIAL_STD_RAD,
    KALMAN_MAG_NOISE,
    PITCH_LIMIT_RAD,
    acc_mag,
    acc_mag_angles,
    acc_tilt_angles_as_printed,
    complementary,
    complementary_alpha,
    complementary_quaternion,
    gyro,
    gyro_small_angle,
    initial_orientation,
    kalman,
)
from limbkit.orientation.steady_state import steady_state_kalman_gain

Estimator = Callable[..., np.ndarray]
"""The common signature ``f(gyr, acc, mag=None, *, fs_hz, **params) -> (N, 4)`` quaternions R_GS."""

ESTIMATORS: dict[str, Estimator] = {
    # The paper's four (compiled twins where a filter has state; acc_mag is vectorised NumPy already).
    "acc_mag": acc_mag,
    "gyro": gyro_fast,
    "complementary": complementary_fast,
    "kalman": kalman_fast,
    # limbkit's variants.
    "gyro_small_angle": gyro_small_angle_fast,
    "complementary_quaternion": complementary_quaternion_fast,
    # limbkit's own filters (limbkit_filter.py): the paper's structures plus bias, gating, low-passed gravity.
    "complementary_bias": complementary_bias_fast,
    "kalman_bias": kalman_bias_fast,
    "limbkit": limbkit_fast,
    # Peers.
    "madgwick": madgwick,
    "mahony": mahony,
    "vqf_6d": vqf_6d,
    "vqf_9d": vqf_9d,
    "imufusion": imufusion_ahrs,
}
"""Short name -> estimator, every one with the common signature and its recommended defaults."""

REFERENCE_ESTIMATORS: dict[str, Estimator] = {
    "acc_mag": acc_mag,
    "gyro": gyro,
    "complementary": complementary,
    "kalman": kalman,
    "gyro_small_angle": gyro_small_angle,
    "complementary_quaternion": complementary_quaternion,
    "complementary_bias": complementary_bias_reference,
    "kalman_bias": kalman_bias_reference,
    "limbkit": limbkit_reference,
}
"""The readable reference implementations behind the limbkit entries of :data:`ESTIMATORS` (slow)."""

PAPER_ESTIMATORS = ("acc_mag", "gyro", "complementary", "kalman")
"""The four estimators the paper compares (Fig. 5), as keys of :data:`ESTIMATORS`."""

NEEDS_MAGNETOMETER = frozenset({"vqf_9d"})
"""Estimators that raise without a magnetometer (the others fall back to roll and pitch plus relative yaw)."""

__all__ = [
    "ESTIMATORS",
    "REFERENCE_ESTIMATORS",
    "PAPER_ESTIMATORS",
    "NEEDS_MAGNETOMETER",
    "InputQualityWarning",
    "as_vector_series",
    "PreparedInputs",
    "SamplingCheck",
    "check_sampling",
    "prepare_inputs",
    "initial_orientation",
    "acc_mag",
    "acc_mag_angles",
    "acc_tilt_angles_as_printed",
    "gyro",
    "gyro_small_angle",
    "complementary",
    "complementary_quaternion",
    "kalman",
    "steady_state_kalman_gain",
    "gyro_fast",
    "gyro_small_angle_fast",
    "complementary_fast",
    "complementary_quaternion_fast",
    "kalman_fast",
    "madgwick",
    "mahony",
    "vqf_6d",
    "vqf_9d",
    "imufusion_ahrs",
    "limbkit_fast",
    "limbkit_reference",
    "complementary_bias_fast",
    "complementary_bias_reference",
    "kalman_bias_fast",
    "kalman_bias_reference",
    "COMPLEMENTARY_TIME_CONSTANT_S",
    "complementary_alpha",
    "PITCH_LIMIT_RAD",
    "KALMAN_GYR_NOISE_RPS",
    "KALMAN_ACC_NOISE_MPS2",
    "KALMAN_MAG_NOISE",
    "KALMAN_INITIAL_STD_RAD",
]
