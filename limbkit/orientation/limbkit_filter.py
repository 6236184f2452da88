"""limbkit's own orientation filters: the paper's complementary and Kalman structures plus what BROAD shows is missing.

Three estimators, each with the common signature ``f(gyr, acc, mag=None, *, fs_hz, **params) -> (N, 4)``
(``R_GS``, NWU, scalar-first; bad samples as in :mod:`limbkit.orientation._inputs`), a readable per-sample
reference (``*_reference``) and a compiled twin with the batch axis of :mod:`limbkit.orientation.fast` (the
registered one). Their defaults were searched by :mod:`limbkit.benchmark` on the 20 BROAD trials kept beside the
repository and checked by cross-validation over BROAD's motion types (``reports/results/broad_cross_validation.json``):
a default changes only where another value of its grid lowers the out-of-fold error of the search by more than
0.1 deg under every fold definition (``defaults_check`` there, :func:`limbkit.benchmark.defaults_check`). Scores
on those 20 trials are in-sample; the notebook ``09_broad_benchmark`` shows the out-of-fold ones beside them, the
search and the effect of every addition.

What BROAD shows is missing from the paper's filters, and what was added (each addition kept only because it
lowers the mean total RMSE over the trials; the notebook has the ablation):

1. **Gyroscope bias.** Integrated alone, BROAD's gyroscope drifts by about 0.5 deg/s. Every trial starts at rest,
   and several pause; a *rest detector* estimates the bias there: rest when ``|w - b| < rest_gyr_rps`` and
   ``|a - LP(a)| < rest_acc_mps2`` (LP: first order, 0.5 s) have held for ``rest_time_s``; at rest
   ``b <- b + dt / (rest_bias_tau_s + dt) (w - b)``. Optionally (``bias_tau_s > 0``) the bias also follows the
   corrections during motion: a correction by the small rotation ``phi`` (global frame) is a rate error
   ``r = R^T phi / dt`` (sensor frame), and ``b <- b - dt / bias_tau_s r`` (integral feedback, as Mahony's).
2. **Inclination from low-passed gravity in a quasi-inertial frame.** The paper blends the instantaneous
   accelerometer, so every linear acceleration tilts the estimate (the tilt follows ``a_lin / g`` through a
   first-order low-pass). Instead the estimate is kept as ``q = c * s``: ``s`` integrates the bias-corrected
   gyroscope alone (its frame ``I`` is the global frame of the start, drifting only by the residual bias), ``c``
   carries all corrections. The specific force expressed in ``I``, ``s a``, is constant apart from linear
   accelerations, whose integral (a velocity) is bounded; a second-order Butterworth low-pass of it (cutoff
   ``1 / (2 pi tau_acc_s)``) therefore keeps gravity and attenuates motion by 40 dB per decade instead of
   20. ``c`` is then turned, every sample, by the shortest arc that brings ``c LP(s a)`` to the vertical. (The
   same idea drives VQF, Laidig & Seel 2023, whose implementation is not used here.) With
   ``inertial_lowpass=False`` the tilt is the paper's blend: the fraction ``alpha = dt / (tau_acc_s + dt)`` of
   the shortest arc of the instantaneous accelerometer.
3. **Separate inclination and heading time constants**: heading is corrected by ``dt / (tau_mag_s + dt)`` of the
   angle from north to the field's horizontal part, measured with the tilt fully corrected, about the vertical
   only, so a magnetic error never tilts the estimate.
4. **Magnetic disturbance gating.** The field's norm and dip (its angle below the horizontal, heading-free) are
   compared with references learned from the undisturbed field (initialised from the first sample, adapted by
   ``dt / mag_ref_tau_s`` while accepted); a sample deviating by more than ``mag_norm_tol`` (fraction of the
   norm) or ``mag_dip_tol_rad`` is not used for heading. After ``mag_reject_timeout_s`` of continuous rejection
   the current field becomes the reference (the environment has changed for good).
5. **Accelerometer gating** (``acc_gate_mps2 > 0``): a sample whose norm differs from g by more than the gate
   corrects nothing (and does not enter the low-pass).

``complementary_bias`` is the same filter in the paper's structure (``inertial_lowpass=False``) with additions 1,
3, 4 and 5; ``kalman_bias`` is the paper's quaternion Kalman filter (eq. 9-14) with a gyroscope-bias state, the
rest detector as a zero-rate measurement, the gates, and optionally the low-passed gravity of point 2 as its
accelerometer measurement; see :func:`kalman_bias_reference`.
"""

from __future__ import annotations

import math

import numpy as np

from limbkit import frames
from limbkit.orientation import fast as _fast
from limbkit.orientation import reference as _reference

# --- tuned defaults (trial-agnostic search on the 20 BROAD trials, see the module docstring) -------------------

LIMBKIT_DEFAULTS = {
    "tau_acc_s": 2.0,
    "tau_mag_s": 10.0,
    "inertial_lowpass": True,
    "bias_tau_s": 0.0,
    "rest_gyr_rps": float(np.deg2rad(4.0)),
    "rest_acc_mps2": 1.0,
    "rest_time_s": 0.2,
    "rest_bias_tau_s": 1.0,
    "acc_gate_mps2": 0.0,
    "mag_norm_tol": 0.05,
    "mag_dip_tol_rad": float(np.deg2rad(3.0)),
    "mag_reject_timeout_s": 20.0,
    "mag_ref_tau_s": 10.0,
}
"""Defaults of :func:`limbkit_fast` (the registered ``"limbkit"`` estimator). Searched in stages on the 20 BROAD
trials (time constants and magnetic tolerances, then timeout and reference adaptation, then the rest detector,
then bias feedback and accelerometer gating); the rest threshold is the more cautious of two values within
0.04 deg of each other (4 deg/s rather than 10 deg/s, so that slow movements are not taken for rest). Bias
feedback during motion and accelerometer gating did not help on top of the rest estimate and the low-pass and
are off. Cross-validated (:func:`limbkit.benchmark.defaults_check`, grid of the time constants, magnetic
tolerances, rejection timeout and reference adaptation): no other value lowers the out-of-fold error by more than
0.1 deg under every fold definition, so they stay. A 5 s timeout is the in-sample best on the 20 trials (0.035 deg
better, all of it on the attached-magnet trials, whose disturbance never ends) but not out of fold (5 folds:
0.22 deg worse), and 20 s rides through a disturbance of 10 s."""

COMPLEMENTARY_BIAS_DEFAULTS = {
    **LIMBKIT_DEFAULTS,
    "inertial_lowpass": False,
    "tau_acc_s": 4.0,
    "tau_mag_s": 40.0,
    "bias_tau_s": 300.0,
    "acc_gate_mps2": 0.5,
    "mag_dip_tol_rad": float(np.deg2rad(10.0)),
    "mag_reject_timeout_s": 600.0,
}
"""Defaults of :func:`complementary_bias_fast`: the paper's blend with bias estimation and the gates (the TAGP of
the search in :mod:`limbkit.benchmark`; the rest detector and magnetic gate as in :data:`LIMBKIT_DEFAULTS`). The
cross-validation leaves them (no other value of the grid is better out of fold by 0.1 deg under every fold
definition)."""

KALMAN_BIAS_DEFAULTS = {
    "gyr_noise_rps": 0.01,
    "acc_noise_mps2": 1.0,
    "mag_noise": 0.1,
    "bias_noise_rps": 1e-6,
    "initial_std_rad": 0.1,
    "initial_bias_std_rps": 0.01,
    "tau_acc_s": 1.0,
    "rest_gyr_rps": float(np.deg2rad(6.0)),
    "rest_acc_mps2": 0.5,
    "rest_time_s": 0.5,
    "rest_noise_rps": 0.001,
    "acc_gate_mps2": 0.0,
    "mag_norm_tol": 0.05,
    "mag_dip_tol_rad": float(np.deg2rad(10.0)),
    "mag_reject_timeout_s": 5.0,
    "mag_ref_tau_s": 10.0,
}
"""Defaults of :func:`kalman_bias_fast`. Noise levels and low-pass from the search on the 20 BROAD trials. The
cross-validation (:func:`limbkit.benchmark.defaults_check`) changed one: the magnetic rejection timeout, 600 s
before, is 5 s (out-of-fold error about 0.2-0.3 deg lower under each fold definition, the attached-magnet trials
most: a disturbance that never ends is taken as the new field after 5 s, and so is any disturbance longer than
that). A 3 deg dip tolerance is better in-sample but worse out of fold, and stays at 10 deg."""

REST_FILTER_TAU_S = 0.5
"""Time constant of the low-pass the rest detector compares the accelerometer with (s)."""

_KERNELS = None


def _kernels():
    global _KERNELS
    if _KERNELS is None:
        # numba compiles (or loads from its cache) on first use, so importing limbkit.orientation stays light
        from limbkit.orientation import _kernels_limbkit

        _KERNELS = _kernels_limbkit
    return _KERNELS


# --- parameter checks -----------------------------------------------------------------------------------------

# name -> (lowest allowed, whether the lowest is allowed itself); None: any finite value.
_LIMITS = {
    "tau_acc_s": (0.0, False),
    "tau_mag_s": (0.0, False),
    "inertial_lowpass": None,
    "bias_tau_s": (0.0, True),
    "rest_gyr_rps": (0.0, True),
    "rest_acc_mps2": (0.0, True),
    "rest_time_s": (0.0, True),
    "rest_bias_tau_s": (0.0, True),
    "acc_gate_mps2": (0.0, True),
    "mag_norm_tol": (0.0, True),
    "mag_dip_tol_rad": (0.0, True),
    "mag_reject_timeout_s": (0.0, False),
    "mag_ref_tau_s": (0.0, False),
    "gyr_noise_rps": (0.0, False),
    "acc_noise_mps2": (0.0, False),
    "mag_noise": (0.0, False),
    "bias_noise_rps": (0.0, True),
    "initial_std_rad": (0.0, False),
    "initial_bias_std_rps": (0.0, False),
    "rest_noise_rps": (0.0, False),
}
# Parameters whose 0 means "off" and where the Kalman filter allows 0 for the low-pass.
_KALMAN_ZERO_ALLOWED = {"tau_acc_s"}


def _checked(name: str, value, *, zero_allowed: bool = False) -> np.ndarray:
    array = np.atleast_1d(np.asarray(value, dtype=float))
    if array.ndim != 1 or len(array) == 0:
        raise ValueError(f"{name} must be a number or a 1-D array of numbers (a batch), got shape {array.shape}")
    if not np.isfinite(array).all():
        raise ValueError(f"{name} must be finite, got {value!r}")
    limit = _LIMITS[name]
    if limit is not None:
        low, inclusive = limit
        inclusive = inclusive or zero_allowed
        bad = array < low if inclusive else array <= low
        if bad.any():
            relation = ">=" if inclusive else ">"
            raise ValueError(f"{name} must be {relation} {low}, got {value!r}")
    return array


def _scalar_parameters(params: dict) -> dict:
    """Each parameter as a float (reference implementations take no batch axis)."""
    scalars = {}
    for name, value in params.items():
        array = np.asarray(value, dtype=float)
        if array.ndim != 0:
            raise ValueError(f"{name}: the reference implementation takes one value, got shape {array.shape}")
        scalars[name] = float(array)
    return scalars


def _parameter_matrix(params: dict, columns: tuple, zero_allowed=frozenset()) -> tuple[np.ndarray, dict]:
    arrays = {name: _checked(name, params[name], zero_allowed=name in zero_allowed) for name in columns}
    sizes = {len(a) for a in arrays.values()} - {1}
    if len(sizes) > 1:
        raise ValueError(f"parameter batch sizes disagree: { {n: len(a) for n, a in arrays.items()} }")
    size = sizes.pop() if sizes else 1
    matrix = np.empty((size, len(columns)))
    for j, name in enumerate(columns):
        matrix[:, j] = arrays[name]
    return np.ascontiguousarray(matrix), arrays


# --- the limbkit filter: compiled --------------------------------------------------------------------------------


def _run_limbkit(gyr, acc, mag, fs_hz, q0, params: dict) -> np.ndarray:
    kernels = _kernels()
    batch = _fast.InputBatch(gyr, acc, mag, q0, need_acc=True)
    dt = 1.0 / _fast.batch_parameter(fs_hz, "fs_hz", positive=True)
    matrix, _ = _parameter_matrix(params, kernels.LIMBKIT_COLUMNS)
    size = _fast.common_batch_size(batch, {"fs_hz": dt, "params": matrix[:, 0]})
    out = np.empty((size, batch.n_samples, 4))
    kernels.limbkit_batch(
        batch.gyr, batch.acc, batch.acc_valid, batch.mag, batch.mag_valid, batch.use_mag, dt, matrix, batch.q_init, out
    )
    return _fast.batch_result(out, batch, {"fs_hz": fs_hz, **params})


def limbkit_fast(
    gyr,
    acc,
    mag=None,
    *,
    fs_hz,
    tau_acc_s=LIMBKIT_DEFAULTS["tau_acc_s"],
    tau_mag_s=LIMBKIT_DEFAULTS["tau_mag_s"],
    inertial_lowpass=LIMBKIT_DEFAULTS["inertial_lowpass"],
    bias_tau_s=LIMBKIT_DEFAULTS["bias_tau_s"],
    rest_gyr_rps=LIMBKIT_DEFAULTS["rest_gyr_rps"],
    rest_acc_mps2=LIMBKIT_DEFAULTS["rest_acc_mps2"],
    rest_time_s=LIMBKIT_DEFAULTS["rest_time_s"],
    rest_bias_tau_s=LIMBKIT_DEFAULTS["rest_bias_tau_s"],
    acc_gate_mps2=LIMBKIT_DEFAULTS["acc_gate_mps2"],
    mag_norm_tol=LIMBKIT_DEFAULTS["mag_norm_tol"],
    mag_dip_tol_rad=LIMBKIT_DEFAULTS["mag_dip_tol_rad"],
    mag_reject_timeout_s=LIMBKIT_DEFAULTS["mag_reject_timeout_s"],
    mag_ref_tau_s=LIMBKIT_DEFAULTS["mag_ref_tau_s"],
    q0=None,
) -> np.ndarray:
    """The limbkit filter (module docstring), compiled, with the batch axis of :mod:`limbkit.orientation.fast`.

    Parameters
    ----------
    gyr, acc, mag : (N, 3) or (B, N, 3) array_like
        rad/s, m/s^2 (specific force), any unit. Without ``mag`` the heading is integrated (6D).
    fs_hz : float or (B,) array
        Sampling rate.
    tau_acc_s : float
        Inclination time constant: cutoff ``1 / (2 pi tau_acc_s)`` of the gravity low-pass, or the blend's
        ``alpha = dt / (tau_acc_s + dt)`` when ``inertial_lowpass`` is False.
    tau_mag_s : float
        Heading time constant, ``dt / (tau_mag_s + dt)`` of the heading error per sample.
    inertial_lowpass : bool
        Inclination from the low-passed specific force in the strapdown frame (True) or the paper's blend.
    bias_tau_s : float
        Time constant of the bias feedback from the corrections during motion; 0 turns it off.
    rest_gyr_rps, rest_acc_mps2, rest_time_s : float
        Rest detector: rate and accelerometer-deviation thresholds and the time they must hold; ``rest_time_s =
        0`` turns rest detection (and the bias estimate at rest) off.
    rest_bias_tau_s : float
        Time constant of the bias estimate at rest.
    acc_gate_mps2 : float
        Skip accelerometer samples whose norm is farther than this from g; 0 turns the gate off.
    mag_norm_tol, mag_dip_tol_rad : float
        Magnetic disturbance tolerances on the field's norm (fraction) and dip; ``mag_norm_tol = 0`` accepts every
        sample.
    mag_reject_timeout_s : float
        After this long rejected, the current field becomes the reference.
    mag_ref_tau_s : float
        Adaptation time constant of the field references.
    q0 : (4,) or (B, 4) array_like or None
        Initial orientation; default the acc&mag estimate of the first usable sample.

    Returns
    -------
    (N, 4) or (B, N, 4) ndarray
        ``R_GS`` quaternions.
    """
    params = dict(
        tau_acc_s=tau_acc_s,
        tau_mag_s=tau_mag_s,
        inertial_lowpass=np.asarray(inertial_lowpass, dtype=float),
        bias_tau_s=bias_tau_s,
        rest_gyr_rps=rest_gyr_rps,
        rest_acc_mps2=rest_acc_mps2,
        rest_time_s=rest_time_s,
        rest_bias_tau_s=rest_bias_tau_s,
        acc_gate_mps2=acc_gate_mps2,
        mag_norm_tol=mag_norm_tol,
        mag_dip_tol_rad=mag_dip_tol_rad,
        mag_reject_timeout_s=mag_reject_timeout_s,
        mag_ref_tau_s=mag_ref_tau_s,
    )
    return _run_limbkit(gyr, acc, mag, fs_hz, q0, params)


def complementary_bias_fast(gyr, acc, mag=None, *, fs_hz, q0=None, **params) -> np.ndarray:
    """The paper's complementary blend with bias estimation and the gates: :func:`limbkit_fast` with
    ``inertial_lowpass=False`` and :data:`COMPLEMENTARY_BIAS_DEFAULTS` (any parameter may be overridden).
    """
    unknown = set(params) - set(COMPLEMENTARY_BIAS_DEFAULTS)
    if unknown:
        raise TypeError(f"complementary_bias_fast() got unexpected parameter(s) {sorted(unknown)}")
    merged = {**COMPLEMENTARY_BIAS_DEFAULTS, **params}
    merged["inertial_lowpass"] = np.asarray(merged["inertial_lowpass"], dtype=float)
    return _run_limbkit(gyr, acc, mag, fs_hz, q0, merged)


# --- the limbkit filter: readable reference ----------------------------------------------------------------------


def _butterworth_coefficients(tau_s: float, dt: float) -> tuple[float, ...]:
    """Second-order Butterworth low-pass, cutoff ``fc = 1 / (2 pi tau_s)``, bilinear transform with
    ``K = tan(pi fc dt)``: ``b = K^2 [1, 2, 1] / n``, ``a1 = 2 (K^2 - 1) / n``, ``a2 = (1 - sqrt2 K + K^2) / n``,
    ``n = 1 + sqrt2 K + K^2``.
    """
    k = math.tan(0.5 * dt / tau_s)
    norm = 1.0 / (1.0 + math.sqrt(2.0) * k + k * k)
    b0 = k * k * norm
    return b0, 2.0 * b0, b0, 2.0 * (k * k - 1.0) * norm, (1.0 - math.sqrt(2.0) * k + k * k) * norm


class _Biquad:
    """The low-pass on three axes, direct form I, started in the steady state of its first input."""

    def __init__(self, coefficients, first):
        self.b0, self.b1, self.b2, self.a1, self.a2 = coefficients
        first = np.asarray(first, dtype=float)
        self.x1, self.x2, self.y1, self.y2 = first.copy(), first.copy(), first.copy(), first.copy()

    def step(self, x: np.ndarray) -> np.ndarray:
        y = self.b0 * x + self.b1 * self.x1 + self.b2 * self.x2 - self.a1 * self.y1 - self.a2 * self.y2
        self.x2, self.x1 = self.x1, x.copy()
        self.y2, self.y1 = self.y1, y
        return y


class _RestDetector:
    def __init__(self, acc0, rest_gyr, rest_acc, rest_time):
        self.lowpass = np.array(acc0, dtype=float)
        self.time_at_rest = 0.0
        self.rest_gyr, self.rest_acc, self.rest_time = rest_gyr, rest_acc, rest_time

    def update(self, acc, rate, dt) -> bool:
        self.lowpass = self.lowpass + dt / REST_FILTER_TAU_S * (acc - self.lowpass)
        if self.rest_time <= 0.0:
            return False
        still = np.linalg.norm(rate) < self.rest_gyr and np.linalg.norm(acc - self.lowpass) < self.rest_acc
        self.time_at_rest = self.time_at_rest + dt if still else 0.0
        return self.time_at_rest >= self.rest_time


class _MagGate:
    def __init__(self, norm_tol, dip_tol, timeout_s, ref_tau_s):
        self.norm_ref, self.dip_ref, self.rejected_s = None, 0.0, 0.0
        self.norm_tol, self.dip_tol, self.timeout_s, self.ref_tau_s = norm_tol, dip_tol, timeout_s, ref_tau_s

    def accept(self, norm, dip, dt) -> bool:
        if self.norm_ref is None:
            self.norm_ref, self.dip_ref, self.rejected_s = norm, dip, 0.0
        ok = self.norm_tol <= 0.0 or (
            abs(norm / self.norm_ref - 1.0) <= self.norm_tol and abs(dip - self.dip_ref) <= self.dip_tol
        )
        if ok:
            self.rejected_s = 0.0
            self.norm_ref += dt / self.ref_tau_s * (norm - self.norm_ref)
            self.dip_ref += dt / self.ref_tau_s * (dip - self.dip_ref)
            return True
        self.rejected_s += dt
        if self.rejected_s > self.timeout_s:
            self.norm_ref, self.dip_ref, self.rejected_s = norm, dip, 0.0
            return True
        return False


def _arc_to_vertical(v: np.ndarray) -> tuple[np.ndarray, float]:
    """Horizontal unit axis and angle of the shortest rotation taking direction ``v`` to +z."""
    horizontal = math.hypot(v[0], v[1])
    if horizontal > 0.0:
        return np.array([v[1] / horizontal, -v[0] / horizontal, 0.0]), math.atan2(horizontal, v[2])
    return np.array([1.0, 0.0, 0.0]), (math.pi if v[2] < 0.0 else 0.0)


def _axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    return np.concatenate([[math.cos(0.5 * angle)], math.sin(0.5 * angle) * axis])


def _unit(q: np.ndarray) -> np.ndarray:
    return q / math.sqrt(float(q @ q))


def _heading_dip_norm(q: np.ndarray, m: np.ndarray) -> tuple[float, float, float]:
    h = frames.rotate_to_global(q, m)
    norm = float(np.linalg.norm(m))
    dip = math.asin(max(-1.0, min(1.0, h[2] / norm)))
    heading = 0.0 if (h[0] == 0.0 and h[1] == 0.0) else math.atan2(h[1], h[0])
    return heading, dip, norm


def limbkit_reference(gyr, acc, mag=None, *, fs_hz, q0=None, **params) -> np.ndarray:
    """Readable per-sample implementation of the limbkit filter (slow; the tests hold :func:`limbkit_fast` to it).

    Parameters are those of :func:`limbkit_fast` (scalars only, no batch axis), defaults
    :data:`LIMBKIT_DEFAULTS`. Each sample ``k >= 1``:

    1. ``w = gyr[k] - b``; ``s <- s * exp(w dt / 2)`` (strapdown, body rate on the right).
    2. Rest detector on ``(acc[k], w)``; at rest ``b <- b + dt / (rest_bias_tau_s + dt) (gyr[k] - b)``.
    3. Unless gated (unusable sample, or ``| |a| - g | > acc_gate_mps2``): with ``inertial_lowpass``,
       ``f = LP(s acc[k])`` and ``c <- arc(c f -> z) * c`` (full shortest arc); otherwise ``v = (c s) acc[k] /
       |acc[k]|`` and ``c <- arc(v -> z)^alpha * c``. With ``bias_tau_s > 0`` and not at rest, the bias takes the
       correction's rate (point 1 of the module docstring).
    4. With a usable magnetometer sample: the heading error ``h`` and dip of the field under ``c s`` (with the
       tilt fully corrected); if the magnetic gate accepts, ``c <- Rz(-dt / (tau_mag_s + dt) h) * c`` (and the
       bias feedback as in 3).
    5. ``q[k] = c s``, normalised.
    """
    merged = {**LIMBKIT_DEFAULTS, **params}
    unknown = set(merged) - set(LIMBKIT_DEFAULTS)
    if unknown:
        raise TypeError(f"limbkit_reference() got unexpected parameter(s) {sorted(unknown)}")
    for name in LIMBKIT_DEFAULTS:
        _checked(name, merged[name])
    p = _scalar_parameters(merged)
    prepared, dt, q_start = _reference.prepared_period_and_start(gyr, acc, mag, fs_hz, q0)
    use_mag = prepared.mag is not None
    inertial = p["inertial_lowpass"] > 0.5
    alpha_acc = dt / (p["tau_acc_s"] + dt)
    alpha_mag = dt / (p["tau_mag_s"] + dt)
    s = q_start.copy()
    c = np.array([1.0, 0.0, 0.0, 0.0])
    b = np.zeros(3)
    lowpass = None
    coefficients = _butterworth_coefficients(p["tau_acc_s"], dt)
    if prepared.acc_valid[0]:
        lowpass = _Biquad(coefficients, frames.rotate_to_global(s, prepared.acc_mps2[0]))
    rest = _RestDetector(prepared.acc_mps2[0], p["rest_gyr_rps"], p["rest_acc_mps2"], p["rest_time_s"])
    gate = _MagGate(p["mag_norm_tol"], p["mag_dip_tol_rad"], p["mag_reject_timeout_s"], p["mag_ref_tau_s"])
    out = np.empty((prepared.n_samples, 4))
    out[0] = s

    def bias_feedback(correction_global: np.ndarray, at_rest: bool):
        nonlocal b
        if p["bias_tau_s"] > 0.0 and not at_rest:
            rate_sensor = frames.rotate_to_sensor(frames.quat_multiply(c, s), correction_global / dt)
            b = b - dt / p["bias_tau_s"] * rate_sensor

    for k in range(1, prepared.n_samples):
        w = prepared.gyr_rps[k] - b
        s = _unit(frames.quat_multiply(s, _reference.rotvec_to_quat(w * dt)))
        a = prepared.acc_mps2[k]
        at_rest = rest.update(a, w, dt) if prepared.acc_valid[k] else False
        if at_rest:
            b = b + dt / (p["rest_bias_tau_s"] + dt) * (prepared.gyr_rps[k] - b)
        gated = p["acc_gate_mps2"] > 0.0 and abs(np.linalg.norm(a) - frames.GRAVITY_MPS2) > p["acc_gate_mps2"]
        full_axis, full_angle, applied = np.array([1.0, 0.0, 0.0]), 0.0, 0.0
        corrected = False
        if prepared.acc_valid[k] and not gated:
            if inertial:
                a_inertial = frames.rotate_to_global(s, a)
                if lowpass is None:
                    lowpass = _Biquad(coefficients, a_inertial)
                f = lowpass.step(a_inertial)
                full_axis, full_angle = _arc_to_vertical(frames.rotate_to_global(c, f))
                applied = full_angle
            else:
                v = frames.rotate_to_global(frames.quat_multiply(c, s), a / np.linalg.norm(a))
                full_axis, full_angle = _arc_to_vertical(v)
                applied = alpha_acc * full_angle
            corrected = True
            c = _unit(frames.quat_multiply(_axis_angle(full_axis, applied), c))
            bias_feedback(full_axis * applied, at_rest)
        if use_mag and prepared.mag_valid[k]:
            q = frames.quat_multiply(c, s)
            if corrected and not inertial:
                q = frames.quat_multiply(_axis_angle(full_axis, full_angle - applied), q)
            heading, dip, norm = _heading_dip_norm(q, prepared.mag[k])
            if gate.accept(norm, dip, dt):
                angle = -alpha_mag * heading
                c = _unit(frames.quat_multiply(_axis_angle(np.array([0.0, 0.0, 1.0]), angle), c))
                bias_feedback(np.array([0.0, 0.0, angle]), at_rest)
        out[k] = _unit(frames.quat_multiply(c, s))
    return out


def complementary_bias_reference(gyr, acc, mag=None, *, fs_hz, q0=None, **params) -> np.ndarray:
    """:func:`limbkit_reference` with :data:`COMPLEMENTARY_BIAS_DEFAULTS` (the readable twin of
    :func:`complementary_bias_fast`).
    """
    return limbkit_reference(gyr, acc, mag, fs_hz=fs_hz, q0=q0, **{**COMPLEMENTARY_BIAS_DEFAULTS, **params})


# --- the Kalman filter with a bias state -----------------------------------------------------------------------


def kalman_bias_fast(gyr, acc, mag=None, *, fs_hz, q0=None, **params) -> np.ndarray:
    """Compiled :func:`kalman_bias_reference`, with the batch axis (parameters: :data:`KALMAN_BIAS_DEFAULTS`)."""
    unknown = set(params) - set(KALMAN_BIAS_DEFAULTS)
    if unknown:
        raise TypeError(f"kalman_bias_fast() got unexpected parameter(s) {sorted(unknown)}")
    merged = {**KALMAN_BIAS_DEFAULTS, **params}
    kernels = _kernels()
    batch = _fast.InputBatch(gyr, acc, mag, q0, need_acc=True)
    dt = 1.0 / _fast.batch_parameter(fs_hz, "fs_hz", positive=True)
    matrix, _ = _parameter_matrix(merged, kernels.KALMAN_BIAS_COLUMNS, _KALMAN_ZERO_ALLOWED)
    size = _fast.common_batch_size(batch, {"fs_hz": dt, "params": matrix[:, 0]})
    out = np.empty((size, batch.n_samples, 4))
    kernels.kalman_bias_batch(
        batch.gyr,
        batch.acc,
        batch.acc_valid,
        batch.mag,
        batch.mag_valid,
        batch.use_mag,
        dt,
        matrix,
        _reference.HEADING_STD_WITHOUT_MAG_RAD,
        batch.q_init,
        out,
    )
    return _fast.batch_result(out, batch, {"fs_hz": fs_hz, **merged})


def _xi(q: np.ndarray) -> np.ndarray:
    """``Xi(q)`` (4 x 3) with ``Xi(q) v = q * [0, v]``."""
    w, x, y, z = q
    return np.array([[-x, -y, -z], [w, -z, y], [z, w, -x], [-y, x, w]])


def kalman_bias_reference(gyr, acc, mag=None, *, fs_hz, q0=None, **params) -> np.ndarray:
    """The paper's quaternion Kalman filter (eq. 9-14) with a gyroscope-bias state; readable, per sample.

    State ``x = [q, b]`` (``R_GS`` and the gyroscope bias, rad/s).

    * Prediction: ``q^- = q * exp((w - b) dt / 2)``, ``b^- = b``; ``P^- = F P F^T + Q`` with the Jacobian
      ``F = [[I + dt/2 Omega(w - b), -dt/2 Xi(q)], [0, I]]`` (eq. 9 with its ``dt/2``; ``Xi(q) v = q * [0, v]``),
      ``Q = diag((dt/2 gyr_noise_rps)^2 (I - q q^T), bias_noise_rps^2 dt I)``.
    * Rest (the detector of :func:`limbkit_reference`): a zero-rate measurement ``z = gyr[k]`` of ``b``
      (``H = [0 I]``, standard deviation ``rest_noise_rps``), one axis at a time.
    * Accelerometer (unless unusable or gated by ``acc_gate_mps2``): the measured gravity is ``acc[k]`` or, with
      ``tau_acc_s > 0``, the low-passed specific force of the strapdown frame brought back to the sensor frame
      (point 2 of the module docstring). With a magnetometer sample the magnetic gate accepts, ``z`` is the
      eq. (11) quaternion of the eq. (1)-(3) angles of that gravity and the field; otherwise the prediction tilted
      onto the measured gravity (heading uninformative). ``H = [I 0]``, R as in the paper's filter
      (:func:`limbkit.orientation.reference.kalman_measurement_covariance`); the update is eq. (12)-(14)
      (``P = (I - K H) P^-`` symmetrised) and ``q`` is renormalised.
    """
    merged = {**KALMAN_BIAS_DEFAULTS, **params}
    unknown = set(merged) - set(KALMAN_BIAS_DEFAULTS)
    if unknown:
        raise TypeError(f"kalman_bias_reference() got unexpected parameter(s) {sorted(unknown)}")
    for name in KALMAN_BIAS_DEFAULTS:
        _checked(name, merged[name], zero_allowed=name in _KALMAN_ZERO_ALLOWED)
    p = _scalar_parameters(merged)
    prepared, dt, q_start = _reference.prepared_period_and_start(gyr, acc, mag, fs_hz, q0)
    use_mag = prepared.mag is not None
    tilt_std = p["acc_noise_mps2"] / frames.GRAVITY_MPS2
    x = np.concatenate([q_start, np.zeros(3)])
    P = np.diag([(0.5 * p["initial_std_rad"]) ** 2] * 4 + [p["initial_bias_std_rps"] ** 2] * 3)
    prefilter = p["tau_acc_s"] > 0.0
    s = q_start.copy()
    coefficients = _butterworth_coefficients(p["tau_acc_s"] if prefilter else 1.0, dt)
    lowpass = (
        _Biquad(coefficients, frames.rotate_to_global(s, prepared.acc_mps2[0]))
        if prefilter and prepared.acc_valid[0]
        else None
    )
    rest = _RestDetector(prepared.acc_mps2[0], p["rest_gyr_rps"], p["rest_acc_mps2"], p["rest_time_s"])
    gate = _MagGate(p["mag_norm_tol"], p["mag_dip_tol_rad"], p["mag_reject_timeout_s"], p["mag_ref_tau_s"])
    H = np.hstack([np.eye(4), np.zeros((4, 3))])
    out = np.empty((prepared.n_samples, 4))
    out[0] = q_start
    for k in range(1, prepared.n_samples):
        q, b = x[:4].copy(), x[4:].copy()
        w = prepared.gyr_rps[k] - b
        F = np.eye(7)
        F[:4, :4] += 0.5 * dt * _reference.omega_matrix(w)
        F[:4, 4:] = -0.5 * dt * _xi(q)
        step = _reference.rotvec_to_quat(w * dt)
        x[:4] = _unit(frames.quat_multiply(q, step))
        Q = np.zeros((7, 7))
        Q[:4, :4] = (0.5 * dt * p["gyr_noise_rps"]) ** 2 * (np.eye(4) - np.outer(q, q))
        Q[4:, 4:] = p["bias_noise_rps"] ** 2 * dt * np.eye(3)
        P = F @ P @ F.T + Q
        if prefilter:
            s = _unit(frames.quat_multiply(s, step))
        a = prepared.acc_mps2[k]
        at_rest = rest.update(a, w, dt) if prepared.acc_valid[k] else False
        if at_rest:
            for axis in range(3):
                index = 4 + axis
                gain = P[:, index] / (P[index, index] + p["rest_noise_rps"] ** 2)
                x = x + gain * (prepared.gyr_rps[k, axis] - x[index])
                P = P - np.outer(gain, P[index])
                P = 0.5 * (P + P.T)
            x[:4] = _unit(x[:4])
        gated = p["acc_gate_mps2"] > 0.0 and abs(np.linalg.norm(a) - frames.GRAVITY_MPS2) > p["acc_gate_mps2"]
        if prepared.acc_valid[k] and not gated:
            gravity = a
            if prefilter:
                a_inertial = frames.rotate_to_global(s, a)
                if lowpass is None:
                    lowpass = _Biquad(coefficients, a_inertial)
                gravity = frames.rotate_to_sensor(s, lowpass.step(a_inertial))
            prior = x[:4].copy()
            heading_std = _reference.HEADING_STD_WITHOUT_MAG_RAD
            use_field = False
            if use_mag and prepared.mag_valid[k]:
                _, dip, norm = _heading_dip_norm(prior, prepared.mag[k])
                use_field = gate.accept(norm, dip, dt)
            if use_field:
                angles, fraction = _reference.acc_mag_parts(gravity[None], prepared.mag[k][None])
                z = frames.euler_zyx_to_quat(*angles[0])
                if p["mag_noise"] < _reference.HEADING_STD_WITHOUT_MAG_RAD * fraction[0]:
                    heading_std = p["mag_noise"] / fraction[0]
            else:
                axis, angle = _arc_to_vertical(frames.rotate_to_global(prior, gravity / np.linalg.norm(gravity)))
                z = frames.quat_multiply(_axis_angle(axis, angle), prior)
            z = frames.quat_align_sign(z, x[:4])
            R = _reference.kalman_measurement_covariance(z, tilt_std, heading_std)
            K = P @ H.T @ np.linalg.inv(H @ P @ H.T + R)
            x = x + K @ (z - x[:4])
            P = P - K @ H @ P
            P = 0.5 * (P + P.T)
        x[:4] = _unit(x[:4])
        out[k] = x[:4]
    return out


__all__ = [
    "LIMBKIT_DEFAULTS",
    "COMPLEMENTARY_BIAS_DEFAULTS",
    "KALMAN_BIAS_DEFAULTS",
    "limbkit_fast",
    "limbkit_reference",
    "complementary_bias_fast",
    "complementary_bias_reference",
    "kalman_bias_fast",
    "kalman_bias_reference",
]
