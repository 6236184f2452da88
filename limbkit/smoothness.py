"""Movement smoothness: spectral arc length (SPARC) and (log) dimensionless jerk.

Both measures follow Balasubramanian, Melendez-Calderon, Roby-Brami and Burdet, "On the analysis of movement
smoothness", J NeuroEng Rehabil 12:112, 2015 (SPARC first in Balasubramanian et al., IEEE Trans Biomed Eng 59(8),
2012), re-derived here from the paper's definitions:

SPARC
    ``-integral_0^wc sqrt((1/wc)^2 + (dV(w)/dw)^2) dw`` with ``V(w)`` the Fourier magnitude spectrum of the speed
    profile normalised by its value at zero frequency and ``wc`` the adaptive cut-off: the highest frequency below
    ``max_cutoff_hz`` at which ``V`` is still at or above ``amplitude_threshold``. The spectrum is computed with a
    zero-padded FFT (``2 ** (ceil(log2 N) + pad_level)`` points) and the integral is the length of the polyline
    through the spectral samples, with frequency scaled by ``1 / wc``.

Dimensionless jerk
    ``-(T^3 / v_peak^2) * integral |d^2 v / dt^2|^2 dt`` for a velocity (or speed) profile ``v`` of duration ``T``;
    the log dimensionless jerk is ``-ln |DLJ|``. Discretised with the second difference divided by ``dt^2``, the
    integral by the rectangle rule and ``T = N / fs`` (the window the ``N`` samples span).

With these discretisations the functions reproduce the values published with the authors' reference code
(``siva82kb/smoothness``, ``python/smoothness.py`` docstrings) for the Gaussian speed profile
``exp(-5 t^2)``, ``t = -1 .. 0.99 s`` at 100 Hz: SPARC -1.41403, DLJ -335.74684, LDLJ -5.81636. For a minimum-jerk
speed profile the continuous DLJ is exactly ``-720 / 1.875^2 = -204.8`` (LDLJ ``-ln 204.8 = -5.3221``), which the
discrete form approaches as the sampling rate grows.

Both are negative; values closer to zero mean a smoother movement. Both are meant for one discrete movement
(a segmented transfer, not a whole recording); segment first (:mod:`limbkit.tasks`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class SparcSpectrum:
    """SPARC with the spectrum it was computed from (for plots and checks).

    Attributes
    ----------
    value : float
        The SPARC (dimensionless, negative).
    freq_hz : ndarray
        Frequencies of the zero-padded spectrum from 0 up to ``max_cutoff_hz``.
    magnitude : ndarray
        Normalised magnitude at ``freq_hz`` (1 at 0 Hz for a speed profile).
    cutoff_hz : float
        The adaptive cut-off frequency ``wc`` actually used.
    """

    value: float
    freq_hz: np.ndarray
    magnitude: np.ndarray
    cutoff_hz: float


def _profile(values, name: str, *, min_samples: int) -> np.ndarray:
    """A finite 1-D speed profile or (N, d) velocity profile as float array."""
    profile = np.asarray(values, dtype=float)
    if profile.ndim not in (1, 2) or profile.shape[0] < min_samples:
        raise ValueError(
            f"{name} must be a (N,) speed or (N, d) velocity profile with N >= {min_samples}, got shape {profile.shape}"
        )
    if not np.all(np.isfinite(profile)):
        bad = int(np.flatnonzero(~np.all(np.isfinite(profile.reshape(len(profile), -1)), axis=1))[0])
        raise ValueError(f"{name} holds a non-finite value at sample {bad}; segment or fill gaps first")
    return profile


def _positive_rate(fs_hz: float) -> float:
    fs_hz = float(fs_hz)
    if not np.isfinite(fs_hz) or fs_hz <= 0:
        raise ValueError(f"fs_hz must be a positive sampling rate, got {fs_hz}")
    return fs_hz


def sparc_spectrum(
    speed, fs_hz: float, *, pad_level: int = 4, max_cutoff_hz: float = 10.0, amplitude_threshold: float = 0.05
) -> SparcSpectrum:
    """Spectral arc length of a speed profile, with the spectrum (Balasubramanian et al. 2015, SPARC).

    Parameters
    ----------
    speed : (N,) array_like
        Speed profile of one movement (m/s or any unit: the measure is dimensionless), evenly sampled.
    fs_hz : float
        Sampling rate.
    pad_level : int
        Zero padding: the FFT has ``2 ** (ceil(log2 N) + pad_level)`` points (4 in the paper's code).
    max_cutoff_hz : float
        Upper bound of the adaptive cut-off (10 Hz: above the bandwidth of voluntary movement).
    amplitude_threshold : float
        ``V_bar`` of the paper: the spectrum is followed up to the last frequency where the normalised
        magnitude is still at or above it (0.05).

    Returns
    -------
    SparcSpectrum

    Raises
    ------
    ValueError
        For fewer than 3 samples, non-finite values, a profile that is zero everywhere, or bad parameters.
    """
    profile = _profile(speed, "speed", min_samples=3)
    if profile.ndim != 1:
        raise ValueError(f"speed must be a 1-D speed profile (take the norm of a velocity), got shape {profile.shape}")
    fs_hz = _positive_rate(fs_hz)
    if max_cutoff_hz <= 0 or not 0 < amplitude_threshold < 1 or int(pad_level) != pad_level or pad_level < 0:
        raise ValueError("need max_cutoff_hz > 0, 0 < amplitude_threshold < 1 and an integer pad_level >= 0")
    n_fft = int(2 ** (int(np.ceil(np.log2(len(profile)))) + int(pad_level)))
    magnitude = np.abs(np.fft.rfft(profile, n_fft))
    peak = magnitude.max()
    if peak == 0:
        raise ValueError("speed is zero everywhere: a movement without motion has no smoothness")
    # Normalised by the largest magnitude, which for a non-negative speed profile is the one at 0 Hz.
    magnitude = magnitude / peak
    freq_hz = np.arange(len(magnitude)) * fs_hz / n_fft
    in_band = freq_hz <= max_cutoff_hz
    freq_hz, magnitude = freq_hz[in_band], magnitude[in_band]
    above = np.flatnonzero(magnitude >= amplitude_threshold)
    if len(above) == 0:
        raise ValueError(
            f"no part of the speed spectrum below {max_cutoff_hz:g} Hz reaches amplitude_threshold; "
            "this is not the speed profile of a movement (or max_cutoff_hz is too low)"
        )
    first, last = int(above[0]), int(above[-1])
    if last == first:
        raise ValueError(
            "the speed spectrum drops below amplitude_threshold within one frequency bin; the profile "
            "is too short for SPARC at this sampling rate"
        )
    f_sel = freq_hz[first : last + 1]
    m_sel = magnitude[first : last + 1]
    span_hz = f_sel[-1] - f_sel[0]
    arc = np.sum(np.sqrt((np.diff(f_sel) / span_hz) ** 2 + np.diff(m_sel) ** 2))
    return SparcSpectrum(value=float(-arc), freq_hz=freq_hz, magnitude=magnitude, cutoff_hz=float(f_sel[-1]))


def sparc(
    speed, fs_hz: float, *, pad_level: int = 4, max_cutoff_hz: float = 10.0, amplitude_threshold: float = 0.05
) -> float:
    """Spectral arc length (SPARC) of a speed profile; see :func:`sparc_spectrum` for the parameters.

    Examples
    --------
    >>> t = np.arange(-1, 1, 0.01)
    >>> round(sparc(np.exp(-5 * t ** 2), fs_hz=100.0), 5)
    -1.41403
    """
    return sparc_spectrum(
        speed, fs_hz, pad_level=pad_level, max_cutoff_hz=max_cutoff_hz, amplitude_threshold=amplitude_threshold
    ).value


def dimensionless_jerk(velocity, fs_hz: float) -> float:
    """Dimensionless jerk ``-(T^3 / v_peak^2) * integral |d^2 v/dt^2|^2 dt`` (Balasubramanian et al. 2015).

    Parameters
    ----------
    velocity : (N,) or (N, d) array_like
        Speed profile, or velocity vectors (the jerk is then the second derivative of the vector and
        ``v_peak`` the largest vector norm), of one movement, evenly sampled.
    fs_hz : float
        Sampling rate.

    Returns
    -------
    float
        Negative; closer to zero is smoother.

    Examples
    --------
    >>> t = np.arange(-1, 1, 0.01)
    >>> round(dimensionless_jerk(np.exp(-5 * t ** 2), fs_hz=100.0), 5)
    -335.74684
    """
    profile = _profile(velocity, "velocity", min_samples=3)
    fs_hz = _positive_rate(fs_hz)
    vectors = profile.reshape(len(profile), -1)
    dt_s = 1.0 / fs_hz
    peak = np.max(np.linalg.norm(vectors, axis=1))
    if peak == 0:
        raise ValueError("velocity is zero everywhere: a movement without motion has no smoothness")
    jerk = np.diff(vectors, n=2, axis=0) / dt_s**2
    duration_s = len(vectors) * dt_s
    return float(-(duration_s**3 / peak**2) * np.sum(jerk**2) * dt_s)


def log_dimensionless_jerk(velocity, fs_hz: float) -> float:
    """Log dimensionless jerk ``-ln |DLJ|`` (Balasubramanian et al. 2015); see :func:`dimensionless_jerk`.

    Examples
    --------
    >>> t = np.arange(-1, 1, 0.01)
    >>> round(log_dimensionless_jerk(np.exp(-5 * t ** 2), fs_hz=100.0), 5)
    -5.81636
    """
    return float(-np.log(abs(dimensionless_jerk(velocity, fs_hz))))


def speed_from_positions(position_m, fs_hz: float) -> np.ndarray:
    """Speed (m/s) of a sampled trajectory: norm of the central-difference velocity (one-sided at the ends).

    Parameters
    ----------
    position_m : (N, d) array_like
        Positions, N >= 2.
    fs_hz : float
        Sampling rate.
    """
    position = np.asarray(position_m, dtype=float)
    if position.ndim == 1:
        position = position[:, None]
    if position.ndim != 2 or len(position) < 2:
        raise ValueError(f"position_m must be (N, d) with N >= 2, got shape {np.shape(position_m)}")
    velocity = np.gradient(position, 1.0 / _positive_rate(fs_hz), axis=0)
    return np.linalg.norm(velocity, axis=1)
