"""The steady state of the Kalman filter's correction: the gain a random-walk filter settles at, on the same axis as
the complementary filter's alpha (both are the fraction of the acc&mag innovation taken per sample).
"""

from __future__ import annotations

import numpy as np


def steady_state_kalman_gain(gyr_noise_rps, fs_hz: float, tilt_std_rad: float) -> np.ndarray:
    """Steady-state gain of the scalar random-walk Kalman filter with ``Q/R = (sigma_w dt / sigma_t)^2``.

    The fixed point of the Riccati recursion: ``K = M / (M + R)`` with ``M = (Q + sqrt(Q^2 + 4 Q R)) / 2``, about
    ``sqrt(Q/R)`` for ``Q << R``.

    Parameters
    ----------
    gyr_noise_rps : float or array_like
        Gyro noise sigma_w (rad/s), the process noise.
    fs_hz : float
        Sample rate (Hz).
    tilt_std_rad : float
        Measurement noise sigma_t of the acc&mag tilt (rad).

    Returns
    -------
    numpy.ndarray
        The gain, shaped like ``gyr_noise_rps``.
    """
    ratio = (np.asarray(gyr_noise_rps) / fs_hz / tilt_std_rad) ** 2
    m = 0.5 * (ratio + np.sqrt(ratio**2 + 4.0 * ratio))
    return m / (m + 1.0)
