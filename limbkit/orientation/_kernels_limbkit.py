"""Compiled (numba) kernels of limbkit's own filters: ``limbkit`` (with its ``complementary_bias`` form) and
``kalman_bias``. The readable per-sample twins, with the equations, are in :mod:`.limbkit_filter`; the tests hold
the two to 1e-9.

Conventions as in :mod:`._kernels`: data arrays ``(B_data, N, 3)``, one parameter row per batch element, size-1
axes shared; scalar-first quaternions as 4-tuples; ``fastmath`` off so that the arithmetic is the reference's (for
``kalman_bias`` the same operations regrouped for speed, equal to the reference to rounding: see the kernel).
The parameters come as one ``(B_param, N_PARAMETERS)`` matrix whose columns are the ``*_COLUMNS`` tuples below
(the wrappers in :mod:`.limbkit_filter` build it), to keep the kernel signatures short.

This module imports numba; it is imported on the first call of one of these filters.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from limbkit.frames import GRAVITY_MPS2  # a compile-time constant for numba
from limbkit.orientation._kernels import (
    acc_mag_quaternion,
    gyro_step_exponential,
    quat_mul,
    quat_normalized,
    rotate_to_global,
    shortest_arc_to_vertical,
)

REST_FILTER_TAU_S = 0.5
"""Time constant of the first-order low-pass of the accelerometer that the rest detector compares against."""

LIMBKIT_COLUMNS = (
    "tau_acc_s",
    "tau_mag_s",
    "inertial_lowpass",
    "bias_tau_s",
    "rest_gyr_rps",
    "rest_acc_mps2",
    "rest_time_s",
    "rest_bias_tau_s",
    "acc_gate_mps2",
    "mag_norm_tol",
    "mag_dip_tol_rad",
    "mag_reject_timeout_s",
    "mag_ref_tau_s",
)
"""Column order of the parameter matrix of :func:`limbkit_batch`."""

KALMAN_BIAS_COLUMNS = (
    "gyr_noise_rps",
    "acc_noise_mps2",
    "mag_noise",
    "bias_noise_rps",
    "initial_std_rad",
    "initial_bias_std_rps",
    "tau_acc_s",
    "rest_gyr_rps",
    "rest_acc_mps2",
    "rest_time_s",
    "rest_noise_rps",
    "acc_gate_mps2",
    "mag_norm_tol",
    "mag_dip_tol_rad",
    "mag_reject_timeout_s",
    "mag_ref_tau_s",
)
"""Column order of the parameter matrix of :func:`kalman_bias_batch`."""


# --- building blocks ------------------------------------------------------------------------------------------


@njit(cache=True, error_model="numpy")
def butterworth_coefficients(tau_s, dt):
    """Second-order Butterworth low-pass, cutoff ``1 / (2 pi tau_s)``, by the bilinear transform.

    Returns ``(b0, b1, b2, a1, a2)``.
    """
    k = math.tan(0.5 * dt / tau_s)  # tan(pi fc dt) with fc = 1 / (2 pi tau)
    norm = 1.0 / (1.0 + math.sqrt(2.0) * k + k * k)
    b0 = k * k * norm
    return b0, 2.0 * b0, b0, 2.0 * (k * k - 1.0) * norm, (1.0 - math.sqrt(2.0) * k + k * k) * norm


@njit(cache=True, error_model="numpy")
def biquad_step(x, state, coefficients):
    """One step of the filter on the 3 axes of ``x``; ``state`` is ``(3, 4)``: x[k-1], x[k-2], y[k-1], y[k-2]."""
    b0, b1, b2, a1, a2 = coefficients
    for i in range(3):
        y = b0 * x[i] + b1 * state[i, 0] + b2 * state[i, 1] - a1 * state[i, 2] - a2 * state[i, 3]
        state[i, 1] = state[i, 0]
        state[i, 0] = x[i]
        state[i, 3] = state[i, 2]
        state[i, 2] = y


@njit(cache=True, error_model="numpy")
def biquad_reset(state, vx, vy, vz):
    """The filter's steady state for a constant input ``v``."""
    for i, v in enumerate((vx, vy, vz)):
        for j in range(4):
            state[i, j] = v


@njit(cache=True, error_model="numpy")
def rest_update(rest, ax, ay, az, wx, wy, wz, dt, rest_gyr, rest_acc, rest_time):
    """Rest detector. ``rest = [lp_x, lp_y, lp_z, time at rest]`` is updated in place; True once at rest long enough.

    At rest: ``|w - b| < rest_gyr`` and ``|a - LP(a)| < rest_acc``, continuously for ``rest_time`` s; LP is a
    first-order low-pass of time constant :data:`REST_FILTER_TAU_S`. ``rest_time <= 0`` disables detection.
    """
    c = dt / REST_FILTER_TAU_S
    rest[0] += c * (ax - rest[0])
    rest[1] += c * (ay - rest[1])
    rest[2] += c * (az - rest[2])
    if rest_time <= 0.0:
        return False
    deviation = math.sqrt((ax - rest[0]) ** 2 + (ay - rest[1]) ** 2 + (az - rest[2]) ** 2)
    if math.sqrt(wx * wx + wy * wy + wz * wz) < rest_gyr and deviation < rest_acc:
        rest[3] += dt
    else:
        rest[3] = 0.0
    return rest[3] >= rest_time


@njit(cache=True, error_model="numpy")
def mag_gate(gate, norm, dip, dt, norm_tol, dip_tol, timeout_s, ref_tau_s):
    """Magnetic disturbance test. ``gate = [reference norm, reference dip, time rejected]`` (norm < 0: unset).

    Accept when ``| |m| / norm_ref - 1 | <= norm_tol`` and ``|dip - dip_ref| <= dip_tol``; an accepted sample
    pulls the references by ``dt / ref_tau_s``. After ``timeout_s`` of continuous rejection the current field
    becomes the reference (a lasting change of the environment). ``norm_tol <= 0`` accepts everything.
    """
    if gate[0] < 0.0:
        gate[0] = norm
        gate[1] = dip
        gate[2] = 0.0
    accept = True
    if norm_tol > 0.0 and (abs(norm / gate[0] - 1.0) > norm_tol or abs(dip - gate[1]) > dip_tol):
        accept = False
    if accept:
        gate[2] = 0.0
        c = dt / ref_tau_s
        gate[0] += c * (norm - gate[0])
        gate[1] += c * (dip - gate[1])
        return True
    gate[2] += dt
    if gate[2] > timeout_s:
        gate[0] = norm
        gate[1] = dip
        gate[2] = 0.0
        return True
    return False


@njit(cache=True, error_model="numpy")
def field_heading_and_dip(q0, q1, q2, q3, mx, my, mz):
    """Heading of the field's horizontal part from north (rad, atan2 convention) and its dip, for orientation q."""
    hx, hy, hz = rotate_to_global(q0, q1, q2, q3, mx, my, mz)
    norm = math.sqrt(mx * mx + my * my + mz * mz)
    dip = math.asin(max(-1.0, min(1.0, hz / norm)))
    heading = 0.0 if (hx == 0.0 and hy == 0.0) else math.atan2(hy, hx)
    return heading, dip, norm


@njit(cache=True, error_model="numpy")
def field_dip_and_norm(q0, q1, q2, q3, mx, my, mz):
    """The dip and norm of :func:`field_heading_and_dip` (the same arithmetic), without the heading."""
    hz = 2.0 * (q1 * q3 - q0 * q2) * mx + 2.0 * (q2 * q3 + q0 * q1) * my + (1.0 - 2.0 * (q1 * q1 + q2 * q2)) * mz
    norm = math.sqrt(mx * mx + my * my + mz * mz)
    return math.asin(max(-1.0, min(1.0, hz / norm))), norm


@njit(cache=True, error_model="numpy")
def quat_unit(q0, q1, q2, q3):
    """``q / |q|`` by one division (the reciprocal) and four products: :func:`quat_normalized` to rounding."""
    r = 1.0 / math.sqrt(q0 * q0 + q1 * q1 + q2 * q2 + q3 * q3)
    return q0 * r, q1 * r, q2 * r, q3 * r


@njit(cache=True, error_model="numpy")
def spd_inverse_4x4_ldl(s, inverse):
    """Inverse of a symmetric positive definite 4x4 matrix by S = L D L^T (L unit lower triangular): the same as
    :func:`limbkit.orientation._kernels.spd_inverse_4x4` to rounding, with four divisions and no square root."""
    d0 = s[0, 0]
    i0 = 1.0 / d0
    l10, l20, l30 = s[1, 0] * i0, s[2, 0] * i0, s[3, 0] * i0
    d1 = s[1, 1] - l10 * l10 * d0
    i1 = 1.0 / d1
    l21 = (s[2, 1] - l20 * l10 * d0) * i1
    l31 = (s[3, 1] - l30 * l10 * d0) * i1
    d2 = s[2, 2] - l20 * l20 * d0 - l21 * l21 * d1
    i2 = 1.0 / d2
    l32 = (s[3, 2] - l30 * l20 * d0 - l31 * l21 * d1) * i2
    d3 = s[3, 3] - l30 * l30 * d0 - l31 * l31 * d1 - l32 * l32 * d2
    i3 = 1.0 / d3
    # M = L^-1 (unit lower triangular); S^-1 = M^T D^-1 M.
    m10 = -l10
    m21 = -l21
    m20 = -(l20 + l21 * m10)
    m32 = -l32
    m31 = -(l31 + l32 * m21)
    m30 = -(l30 + l31 * m10 + l32 * m20)
    inverse[0, 0] = i0 + m10 * m10 * i1 + m20 * m20 * i2 + m30 * m30 * i3
    inverse[0, 1] = m10 * i1 + m20 * m21 * i2 + m30 * m31 * i3
    inverse[0, 2] = m20 * i2 + m30 * m32 * i3
    inverse[0, 3] = m30 * i3
    inverse[1, 1] = i1 + m21 * m21 * i2 + m31 * m31 * i3
    inverse[1, 2] = m21 * i2 + m31 * m32 * i3
    inverse[1, 3] = m31 * i3
    inverse[2, 2] = i2 + m32 * m32 * i3
    inverse[2, 3] = m32 * i3
    inverse[3, 3] = i3
    for i in range(4):
        for j in range(i):
            inverse[i, j] = inverse[j, i]


# --- the limbkit filter -----------------------------------------------------------------------------------------


@njit(cache=True, error_model="numpy")
def limbkit_batch(gyr, acc, acc_valid, mag, mag_valid, use_mag, dt, params, q_init, out):
    """The limbkit filter (see :func:`limbkit.orientation.limbkit_filter.limbkit_reference` for the equations)."""
    n_batch, n_samples = out.shape[0], out.shape[1]
    lowpass = np.empty((3, 4))
    x_inertial = np.empty(3)
    rest = np.empty(4)
    gate = np.empty(3)
    for b in range(n_batch):
        d = b if gyr.shape[0] > 1 else 0
        g, a, av, m, mv = gyr[d], acc[d], acc_valid[d], mag[d], mag_valid[d]
        qi = q_init[b if q_init.shape[0] > 1 else 0]
        dt_b = dt[b if dt.shape[0] > 1 else 0]
        p = params[b if params.shape[0] > 1 else 0]
        tau_acc, tau_mag, inertial, bias_tau = p[0], p[1], p[2] > 0.5, p[3]
        rest_gyr, rest_acc, rest_time, rest_bias_tau = p[4], p[5], p[6], p[7]
        acc_gate, norm_tol, dip_tol, timeout_s, ref_tau = p[8], p[9], p[10], p[11], p[12]
        coefficients = butterworth_coefficients(tau_acc, dt_b)
        alpha_acc = dt_b / (tau_acc + dt_b)
        alpha_mag = dt_b / (tau_mag + dt_b)
        # q = c * s: s integrates the gyroscope from the initial orientation, c (identity at first) holds every
        # correction; s is "strapdown", its frame I is the estimated global frame of the start.
        s0, s1, s2, s3 = qi[0], qi[1], qi[2], qi[3]
        c0, c1, c2, c3 = 1.0, 0.0, 0.0, 0.0
        out[b, 0, 0], out[b, 0, 1], out[b, 0, 2], out[b, 0, 3] = s0, s1, s2, s3
        bx, by, bz = 0.0, 0.0, 0.0
        filter_ready = False
        rest[0], rest[1], rest[2], rest[3] = a[0, 0], a[0, 1], a[0, 2], 0.0
        gate[0], gate[1], gate[2] = -1.0, 0.0, 0.0
        if av[0]:
            ix, iy, iz = rotate_to_global(s0, s1, s2, s3, a[0, 0], a[0, 1], a[0, 2])
            biquad_reset(lowpass, ix, iy, iz)
            filter_ready = True
        for k in range(1, n_samples):
            wx, wy, wz = g[k, 0] - bx, g[k, 1] - by, g[k, 2] - bz
            d0, d1, d2, d3 = gyro_step_exponential(wx, wy, wz, dt_b)
            s0, s1, s2, s3 = quat_normalized(*quat_mul(s0, s1, s2, s3, d0, d1, d2, d3))
            ax, ay, az = a[k, 0], a[k, 1], a[k, 2]
            at_rest = False
            if av[k]:
                at_rest = rest_update(rest, ax, ay, az, wx, wy, wz, dt_b, rest_gyr, rest_acc, rest_time)
            if at_rest:
                cb = dt_b / (rest_bias_tau + dt_b)
                bx += cb * (g[k, 0] - bx)
                by += cb * (g[k, 1] - by)
                bz += cb * (g[k, 2] - bz)
            gated = acc_gate > 0.0 and abs(math.sqrt(ax * ax + ay * ay + az * az) - GRAVITY_MPS2) > acc_gate
            tilt_ex, tilt_ey, tilt_angle = 1.0, 0.0, 0.0
            full_ex, full_ey, full_angle = 1.0, 0.0, 0.0
            corrected = False
            if av[k] and not gated:
                if inertial:
                    ix, iy, iz = rotate_to_global(s0, s1, s2, s3, ax, ay, az)
                    if not filter_ready:
                        biquad_reset(lowpass, ix, iy, iz)
                        filter_ready = True
                    x_inertial[0], x_inertial[1], x_inertial[2] = ix, iy, iz
                    biquad_step(x_inertial, lowpass, coefficients)
                    ux, uy, uz = rotate_to_global(c0, c1, c2, c3, lowpass[0, 2], lowpass[1, 2], lowpass[2, 2])
                    full_ex, full_ey, full_angle = shortest_arc_to_vertical(ux, uy, uz)
                    tilt_ex, tilt_ey, tilt_angle = full_ex, full_ey, full_angle
                else:
                    q0, q1, q2, q3 = quat_mul(c0, c1, c2, c3, s0, s1, s2, s3)
                    norm_a = math.sqrt(ax * ax + ay * ay + az * az)
                    ux, uy, uz = rotate_to_global(q0, q1, q2, q3, ax / norm_a, ay / norm_a, az / norm_a)
                    full_ex, full_ey, full_angle = shortest_arc_to_vertical(ux, uy, uz)
                    tilt_ex, tilt_ey, tilt_angle = full_ex, full_ey, alpha_acc * full_angle
                corrected = True
                half = 0.5 * tilt_angle
                ch, sh = math.cos(half), math.sin(half)
                c0, c1, c2, c3 = quat_normalized(*quat_mul(ch, sh * tilt_ex, sh * tilt_ey, 0.0, c0, c1, c2, c3))
                if bias_tau > 0.0 and not at_rest:
                    q0, q1, q2, q3 = quat_mul(c0, c1, c2, c3, s0, s1, s2, s3)
                    rx, ry, rz = rotate_to_global(
                        q0, -q1, -q2, -q3, tilt_ex * tilt_angle / dt_b, tilt_ey * tilt_angle / dt_b, 0.0
                    )
                    cb = dt_b / bias_tau
                    bx -= cb * rx
                    by -= cb * ry
                    bz -= cb * rz
            if use_mag and mv[k]:
                q0, q1, q2, q3 = quat_mul(c0, c1, c2, c3, s0, s1, s2, s3)
                if corrected and not inertial:
                    # the heading is measured with the tilt fully corrected (the paper filter's blend)
                    half = 0.5 * (full_angle - tilt_angle)
                    ch, sh = math.cos(half), math.sin(half)
                    q0, q1, q2, q3 = quat_mul(ch, sh * full_ex, sh * full_ey, 0.0, q0, q1, q2, q3)
                heading, dip, norm_m = field_heading_and_dip(q0, q1, q2, q3, m[k, 0], m[k, 1], m[k, 2])
                if mag_gate(gate, norm_m, dip, dt_b, norm_tol, dip_tol, timeout_s, ref_tau):
                    angle = -alpha_mag * heading
                    half = 0.5 * angle
                    ch, sh = math.cos(half), math.sin(half)
                    c0, c1, c2, c3 = quat_normalized(*quat_mul(ch, 0.0, 0.0, sh, c0, c1, c2, c3))
                    if bias_tau > 0.0 and not at_rest:
                        q0, q1, q2, q3 = quat_mul(c0, c1, c2, c3, s0, s1, s2, s3)
                        rx, ry, rz = rotate_to_global(q0, -q1, -q2, -q3, 0.0, 0.0, angle / dt_b)
                        cb = dt_b / bias_tau
                        bx -= cb * rx
                        by -= cb * ry
                        bz -= cb * rz
            q0, q1, q2, q3 = quat_normalized(*quat_mul(c0, c1, c2, c3, s0, s1, s2, s3))
            out[b, k, 0], out[b, k, 1], out[b, k, 2], out[b, k, 3] = q0, q1, q2, q3


# --- the Kalman filter with a bias state ------------------------------------------------------------------------


@njit(cache=True, error_model="numpy")
def kalman_bias_batch(gyr, acc, acc_valid, mag, mag_valid, use_mag, dt, params, heading_std_without_mag, q_init, out):
    """The paper's quaternion Kalman filter with a gyroscope-bias state (see ``kalman_bias_reference``)."""
    n_batch, n_samples = out.shape[0], out.shape[1]
    P = np.empty((7, 7))
    F = np.empty((4, 7))  # the rows of the Jacobian that are not those of the identity (see below)
    T = np.empty((7, 7))
    x = np.empty(7)
    S = np.empty((4, 4))
    S_inv = np.empty((4, 4))
    K = np.empty((7, 4))
    C = np.empty((7, 4))
    gain = np.empty(7)
    column = np.empty(7)
    lowpass = np.empty((3, 4))
    x_inertial = np.empty(3)
    rest = np.empty(4)
    gate = np.empty(3)
    for b in range(n_batch):
        d = b if gyr.shape[0] > 1 else 0
        g, a, av, m, mv = gyr[d], acc[d], acc_valid[d], mag[d], mag_valid[d]
        qi = q_init[b if q_init.shape[0] > 1 else 0]
        dt_b = dt[b if dt.shape[0] > 1 else 0]
        p = params[b if params.shape[0] > 1 else 0]
        gyr_noise, acc_noise, mag_noise, bias_noise = p[0], p[1], p[2], p[3]
        initial_std, initial_bias_std, tau_acc = p[4], p[5], p[6]
        rest_gyr, rest_acc, rest_time, rest_noise = p[7], p[8], p[9], p[10]
        acc_gate, norm_tol, dip_tol, timeout_s, ref_tau = p[11], p[12], p[13], p[14], p[15]
        prefilter = tau_acc > 0.0
        coefficients = butterworth_coefficients(tau_acc if prefilter else 1.0, dt_b)
        tilt_var = (acc_noise / GRAVITY_MPS2) ** 2
        half_dt = 0.5 * dt_b
        q_scale = (half_dt * gyr_noise) ** 2
        bias_var_step = bias_noise * bias_noise * dt_b
        for i in range(7):
            for j in range(7):
                P[i, j] = 0.0
        for i in range(4):
            P[i, i] = (0.5 * initial_std) ** 2
            x[i] = qi[i]
            out[b, 0, i] = qi[i]
        for i in range(4, 7):
            P[i, i] = initial_bias_std * initial_bias_std
            x[i] = 0.0
        s0, s1, s2, s3 = qi[0], qi[1], qi[2], qi[3]
        filter_ready = False
        if prefilter and av[0]:
            ix, iy, iz = rotate_to_global(s0, s1, s2, s3, a[0, 0], a[0, 1], a[0, 2])
            biquad_reset(lowpass, ix, iy, iz)
            filter_ready = True
        rest[0], rest[1], rest[2], rest[3] = a[0, 0], a[0, 1], a[0, 2], 0.0
        gate[0], gate[1], gate[2] = -1.0, 0.0, 0.0
        for k in range(1, n_samples):
            wx, wy, wz = g[k, 0] - x[4], g[k, 1] - x[5], g[k, 2] - x[6]
            x0, x1, x2, x3 = x[0], x[1], x[2], x[3]
            # F = [[I + dt/2 Omega(w - b), -dt/2 Xi(q)], [0, I]], Xi(q) v = q * [0, v]. Only its first four rows
            # are stored (F[i] below is row i); the last three are those of the identity, so P <- F P F^T is
            # written out by blocks, and P is kept exactly symmetric (upper triangles computed, then mirrored)
            # instead of the reference's full products symmetrised afterwards. With the normalisations by one
            # reciprocal and S^-1 by L D L^T (no square roots) this is the reference's arithmetic but for rounding:
            # the output differs from it, and from this kernel before the rewrite, by 3e-13 at most over the BROAD
            # trials, at twice the speed.
            hx, hy, hz = half_dt * wx, half_dt * wy, half_dt * wz
            F[0, 0], F[0, 1], F[0, 2], F[0, 3] = 1.0, -hx, -hy, -hz
            F[1, 0], F[1, 1], F[1, 2], F[1, 3] = hx, 1.0, hz, -hy
            F[2, 0], F[2, 1], F[2, 2], F[2, 3] = hy, -hz, 1.0, hx
            F[3, 0], F[3, 1], F[3, 2], F[3, 3] = hz, hy, -hx, 1.0
            F[0, 4], F[0, 5], F[0, 6] = half_dt * x1, half_dt * x2, half_dt * x3
            F[1, 4], F[1, 5], F[1, 6] = -half_dt * x0, half_dt * x3, -half_dt * x2
            F[2, 4], F[2, 5], F[2, 6] = -half_dt * x3, -half_dt * x0, half_dt * x1
            F[3, 4], F[3, 5], F[3, 6] = half_dt * x2, -half_dt * x1, -half_dt * x0
            d0, d1, d2, d3 = gyro_step_exponential(wx, wy, wz, dt_b)
            x[0], x[1], x[2], x[3] = quat_unit(*quat_mul(x0, x1, x2, x3, d0, d1, d2, d3))
            # T = F P: rows 0-3 (rows 4-6 are those of P). Then P <- T F^T: columns 4-6 are those of T, P[4:, 4:]
            # stays, and the top-left block is symmetric.
            for i in range(4):
                f0, f1, f2, f3, f4, f5, f6 = F[i, 0], F[i, 1], F[i, 2], F[i, 3], F[i, 4], F[i, 5], F[i, 6]
                for j in range(7):
                    T[i, j] = (
                        f0 * P[0, j]
                        + f1 * P[1, j]
                        + f2 * P[2, j]
                        + f3 * P[3, j]
                        + f4 * P[4, j]
                        + f5 * P[5, j]
                        + f6 * P[6, j]
                    )
            for i in range(4):
                t0, t1, t2, t3, t4, t5, t6 = T[i, 0], T[i, 1], T[i, 2], T[i, 3], T[i, 4], T[i, 5], T[i, 6]
                for j in range(i, 4):
                    v = (
                        t0 * F[j, 0]
                        + t1 * F[j, 1]
                        + t2 * F[j, 2]
                        + t3 * F[j, 3]
                        + t4 * F[j, 4]
                        + t5 * F[j, 5]
                        + t6 * F[j, 6]
                    )
                    P[i, j] = v
                    P[j, i] = v
                P[i, 4], P[i, 5], P[i, 6] = t4, t5, t6
                P[4, i], P[5, i], P[6, i] = t4, t5, t6
            q_prev = (x0, x1, x2, x3)
            for i in range(4):
                for j in range(4):
                    P[i, j] += q_scale * ((1.0 if i == j else 0.0) - q_prev[i] * q_prev[j])
            for i in range(4, 7):
                P[i, i] += bias_var_step
            ax, ay, az = a[k, 0], a[k, 1], a[k, 2]
            fax, fay, faz = ax, ay, az
            if prefilter:
                s0, s1, s2, s3 = quat_unit(*quat_mul(s0, s1, s2, s3, d0, d1, d2, d3))
            at_rest = False
            if av[k]:
                at_rest = rest_update(rest, ax, ay, az, wx, wy, wz, dt_b, rest_gyr, rest_acc, rest_time)
            if at_rest:
                # zero angular rate update: z = gyr, H = [0 I], one axis at a time (R diagonal)
                for axis in range(3):
                    index = 4 + axis
                    inverse_s = 1.0 / (P[index, index] + rest_noise * rest_noise)
                    innovation = g[k, axis] - x[index]
                    for i in range(7):
                        column[i] = P[i, index]  # = P[index, i]: P is symmetric
                        gain[i] = column[i] * inverse_s
                        x[i] += gain[i] * innovation
                    # P <- P - gain P[index, :], in place from the copy of P[:, index]; the upper triangle, mirrored
                    for i in range(7):
                        for j in range(i, 7):
                            v = P[i, j] - gain[i] * column[j]
                            P[i, j] = v
                            P[j, i] = v
                x[0], x[1], x[2], x[3] = quat_unit(x[0], x[1], x[2], x[3])
            gated = acc_gate > 0.0 and abs(math.sqrt(ax * ax + ay * ay + az * az) - GRAVITY_MPS2) > acc_gate
            if av[k] and not gated:
                if prefilter:
                    ix, iy, iz = rotate_to_global(s0, s1, s2, s3, ax, ay, az)
                    if not filter_ready:
                        biquad_reset(lowpass, ix, iy, iz)
                        filter_ready = True
                    x_inertial[0], x_inertial[1], x_inertial[2] = ix, iy, iz
                    biquad_step(x_inertial, lowpass, coefficients)
                    fax, fay, faz = rotate_to_global(s0, -s1, -s2, -s3, lowpass[0, 2], lowpass[1, 2], lowpass[2, 2])
                p0, p1, p2, p3 = x[0], x[1], x[2], x[3]
                heading_std = heading_std_without_mag
                use_field = False
                if use_mag and mv[k]:
                    mx, my, mz = m[k, 0], m[k, 1], m[k, 2]
                    dip, norm_m = field_dip_and_norm(p0, p1, p2, p3, mx, my, mz)
                    use_field = mag_gate(gate, norm_m, dip, dt_b, norm_tol, dip_tol, timeout_s, ref_tau)
                if use_field:
                    z0, z1, z2, z3, fraction = acc_mag_quaternion(fax, fay, faz, mx, my, mz)
                    if mag_noise < heading_std_without_mag * fraction:
                        heading_std = mag_noise / fraction
                else:
                    norm_f = math.sqrt(fax * fax + fay * fay + faz * faz)
                    ux, uy, uz = rotate_to_global(p0, p1, p2, p3, fax / norm_f, fay / norm_f, faz / norm_f)
                    ex, ey, angle = shortest_arc_to_vertical(ux, uy, uz)
                    ch, sh = math.cos(0.5 * angle), math.sin(0.5 * angle)
                    z0, z1, z2, z3 = quat_mul(ch, sh * ex, sh * ey, 0.0, p0, p1, p2, p3)
                if z0 * x[0] + z1 * x[1] + z2 * x[2] + z3 * x[3] < 0.0:
                    z0, z1, z2, z3 = -z0, -z1, -z2, -z3
                h = (-z3, -z2, z1, z0)
                extra = 0.25 * (heading_std * heading_std - tilt_var)
                for i in range(4):
                    for j in range(4):
                        S[i, j] = P[i, j] + extra * h[i] * h[j] + (0.25 * tilt_var if i == j else 0.0)
                spd_inverse_4x4_ldl(S, S_inv)
                s00, s01, s02, s03 = S_inv[0, 0], S_inv[0, 1], S_inv[0, 2], S_inv[0, 3]
                s10, s11, s12, s13 = S_inv[1, 0], S_inv[1, 1], S_inv[1, 2], S_inv[1, 3]
                s20, s21, s22, s23 = S_inv[2, 0], S_inv[2, 1], S_inv[2, 2], S_inv[2, 3]
                s30, s31, s32, s33 = S_inv[3, 0], S_inv[3, 1], S_inv[3, 2], S_inv[3, 3]
                y0, y1, y2, y3 = z0 - x[0], z1 - x[1], z2 - x[2], z3 - x[3]
                for i in range(7):
                    c0, c1, c2, c3 = P[i, 0], P[i, 1], P[i, 2], P[i, 3]
                    C[i, 0], C[i, 1], C[i, 2], C[i, 3] = c0, c1, c2, c3
                    k0 = c0 * s00 + c1 * s10 + c2 * s20 + c3 * s30
                    k1 = c0 * s01 + c1 * s11 + c2 * s21 + c3 * s31
                    k2 = c0 * s02 + c1 * s12 + c2 * s22 + c3 * s32
                    k3 = c0 * s03 + c1 * s13 + c2 * s23 + c3 * s33
                    K[i, 0], K[i, 1], K[i, 2], K[i, 3] = k0, k1, k2, k3
                    x[i] += k0 * y0 + k1 * y1 + k2 * y2 + k3 * y3
                # P <- P - K H P = P - K P[:4, :], with P[:4, j] = P[j, :4] (P is symmetric): in place, from the
                # copy C of P[:, :4]; the upper triangle, mirrored
                for i in range(7):
                    k0, k1, k2, k3 = K[i, 0], K[i, 1], K[i, 2], K[i, 3]
                    for j in range(i, 7):
                        v = P[i, j] - (k0 * C[j, 0] + k1 * C[j, 1] + k2 * C[j, 2] + k3 * C[j, 3])
                        P[i, j] = v
                        P[j, i] = v
            x[0], x[1], x[2], x[3] = quat_unit(x[0], x[1], x[2], x[3])
            for i in range(4):
                out[b, k, i] = x[i]
