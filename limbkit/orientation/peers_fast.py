"""Compiled twins of the ``ahrs`` Madgwick and Mahony adapters (:mod:`limbkit.orientation.peers`), batch axis too.

``madgwick_fast`` and ``mahony_fast`` take the arguments of :func:`limbkit.orientation.peers.madgwick` and
:func:`~limbkit.orientation.peers.mahony` and give the same numbers (to 1e-9, tested) a few hundred times faster,
with the batch axis of :mod:`limbkit.orientation.fast` (``gain``, ``k_p``, ``k_i``, ``fs_hz`` may be 1-D
arrays). They exist so that :mod:`limbkit.benchmark` can search these filters' parameters on BROAD as the
benchmark does; the published comparison itself runs the ``ahrs`` adapters.
"""

from __future__ import annotations

import numpy as np

from limbkit import frames
from limbkit.orientation import fast as _fast

_KERNELS = None


def _kernels():
    global _KERNELS
    if _KERNELS is None:
        # numba compiles (or loads from its cache) on first use, so importing limbkit.orientation stays light
        from limbkit.orientation import _kernels_peers

        _KERNELS = _kernels_peers
    return _KERNELS


def madgwick_fast(gyr, acc, mag=None, *, fs_hz, gain=None, field_reference_scale=1.0, q0=None) -> np.ndarray:
    """Compiled :func:`limbkit.orientation.peers.madgwick` (beta = ``gain``; None: 0.041 with, 0.033 without mag).

    ``field_reference_scale`` scales the earth-frame field reference of the magnetometer term: 1 is ``ahrs`` (and
    Madgwick's report); 0.5 reproduces Madgwick's original C implementation, which the BROAD benchmark ran, where
    the variable named ``_2bx`` holds ``|h_xy|`` (not twice it), so that the predicted field is half the measured
    unit vector and the magnetometer pulls about half as hard.
    """
    batch = _fast.InputBatch(gyr, acc, mag, q0, need_acc=True)
    if gain is None:
        gain = 0.041 if batch.use_mag else 0.033
    dt = 1.0 / _fast.batch_parameter(fs_hz, "fs_hz", positive=True)
    beta = _fast.batch_parameter(gain, "gain")
    scale = _fast.batch_parameter(field_reference_scale, "field_reference_scale", positive=True)
    size = _fast.common_batch_size(batch, {"fs_hz": dt, "gain": beta, "field_reference_scale": scale})
    out = np.empty((size, batch.n_samples, 4))
    _kernels().madgwick_batch(batch.gyr, batch.acc, batch.mag, batch.use_mag, dt, beta, scale, batch.q_init, out)
    given = {"fs_hz": fs_hz, "gain": gain, "field_reference_scale": field_reference_scale}
    return _fast.batch_result(out, batch, given)


def mahony_fast(gyr, acc, mag=None, *, fs_hz, k_p=1.0, k_i=0.3, q0=None) -> np.ndarray:
    """Compiled :func:`limbkit.orientation.peers.mahony` (ENU inside, NWU in and out)."""
    batch = _fast.InputBatch(gyr, acc, mag, q0, need_acc=True)
    dt = 1.0 / _fast.batch_parameter(fs_hz, "fs_hz", positive=True)
    kp = _fast.batch_parameter(k_p, "k_p")
    ki = _fast.batch_parameter(k_i, "k_i")
    size = _fast.common_batch_size(batch, {"fs_hz": dt, "k_p": kp, "k_i": ki})
    out = np.empty((size, batch.n_samples, 4))
    q_enu = np.ascontiguousarray(frames.quat_enu_from_nwu(batch.q_init))
    _kernels().mahony_batch(batch.gyr, batch.acc, batch.mag, batch.use_mag, dt, kp, ki, q_enu, out)
    return _fast.batch_result(frames.quat_nwu_from_enu(out), batch, {"fs_hz": fs_hz, "k_p": k_p, "k_i": k_i})


__all__ = ["madgwick_fast", "mahony_fast"]
