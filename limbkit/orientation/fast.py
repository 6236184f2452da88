"""Compiled twins of the reference filters: same signature, same numbers (to 1e-9), whole arrays at once.

``gyro_fast``, ``complementary_fast``, ``complementary_quaternion_fast`` and ``kalman_fast`` take the
arguments of their references in :mod:`limbkit.orientation.reference` and add an optional leading batch
axis for parameter sweeps:

* a numeric parameter (``alpha``, ``gyr_noise_rps``, ..., ``fs_hz``) may be a 1-D array of ``B`` values;
* ``gyr``/``acc``/``mag`` may be ``(B, N, 3)`` (``B`` recordings of the same length) and ``q0`` ``(B, 4)``;
* every batched argument must have the same ``B`` (or 1, shared); the result is then ``(B, N, 4)``,
  otherwise ``(N, 4)``.

For example ``complementary_fast(gyr, acc, mag, fs_hz=100, alpha=np.linspace(0, 0.1, 200))`` runs 200
filters over one recording in a single call. Bad samples are prepared exactly as for the references
(:func:`limbkit.orientation._inputs.prepare_inputs`). numba is imported, and the kernels compiled (or loaded
from numba's on-disk cache), at the first call.
"""

from __future__ import annotations

import numpy as np

from limbkit import frames
from limbkit.orientation import reference
from limbkit.orientation._inputs import as_initial_quaternion, prepare_inputs

_KERNELS = None


def _kernels():
    """The numba kernels, imported (and so compiled or loaded from cache) on first use only."""
    global _KERNELS
    if _KERNELS is None:
        from limbkit.orientation import _kernels

        _KERNELS = _kernels
    return _KERNELS


def batch_parameter(value, name: str, *, low=None, high=None, positive=False) -> np.ndarray:
    """A checked filter parameter as a contiguous 1-D float array (length 1, or one value per batch entry)."""
    array = np.atleast_1d(np.asarray(value, dtype=float))
    if array.ndim != 1 or len(array) == 0:
        raise ValueError(f"{name} must be a number or a 1-D array of numbers (a batch), got shape {array.shape}")
    if not np.isfinite(array).all():
        raise ValueError(f"{name} must be finite, got {value!r}")
    if positive and (array <= 0).any():
        raise ValueError(f"{name} must be positive, got {value!r}")
    if low is not None and high is not None and ((array < low) | (array > high)).any():
        raise ValueError(f"{name} must lie in [{low}, {high}], got {value!r}")
    return np.ascontiguousarray(array)


class InputBatch:
    """Prepared data ``(B_data, N, ...)``, one :class:`PreparedInputs` per recording of the batch."""

    def __init__(self, gyr, acc, mag, q0, *, need_acc: bool):
        gyr = np.asarray(gyr, dtype=float)
        batched = gyr.ndim == 3
        if not batched:
            gyr, acc, mag = gyr[None], _lift(acc), _lift(mag)
        else:
            for name, value in (("acc", acc), ("mag", mag)):
                if value is not None and np.ndim(value) != 3:
                    raise ValueError(
                        f"gyr has a batch axis (shape {gyr.shape}) so {name} must too, got shape {np.shape(value)}"
                    )
        if need_acc and acc is None:
            raise ValueError("acc is required by this estimator")
        prepared = [
            prepare_inputs(gyr[i], None if acc is None else acc[i], None if mag is None else mag[i])
            for i in range(len(gyr))
        ]
        self.data_batched = batched
        self.use_mag = mag is not None
        self.gyr = _stacked([p.gyr_rps for p in prepared])
        self.acc = _stacked([p.acc_mps2 for p in prepared])
        self.acc_valid = _stacked([p.acc_valid for p in prepared])
        # Without a magnetometer the kernels never read mag: one zero row per recording is enough.
        self.mag = _stacked([p.mag for p in prepared]) if self.use_mag else np.zeros((len(prepared), 1, 3))
        self.mag_valid = _stacked([p.mag_valid for p in prepared])
        self.n_samples = self.gyr.shape[1]
        if q0 is None:
            self.q_init = np.stack([reference.initial_orientation(p) for p in prepared])
            self.q0_batched = False
        else:
            q0 = np.asarray(q0, dtype=float)
            self.q0_batched = q0.ndim == 2
            rows = q0 if self.q0_batched else q0[None]
            self.q_init = np.stack([as_initial_quaternion(row) for row in rows])
        self.q_init = np.ascontiguousarray(self.q_init)


def _stacked(arrays: list) -> np.ndarray:
    # A single recording becomes a view with a batch axis of 1 instead of a copy.
    return np.ascontiguousarray(arrays[0][None] if len(arrays) == 1 else np.stack(arrays))


def _lift(values):
    return None if values is None else np.asarray(values, dtype=float)[None]


def common_batch_size(batch: InputBatch, parameters: dict) -> int:
    """The batch size that data, ``q0`` and the parameter arrays agree on (each of length 1 or that size)."""
    sizes = {"data": batch.gyr.shape[0], "q0": batch.q_init.shape[0]}
    sizes.update({name: len(value) for name, value in parameters.items()})
    size = max(sizes.values())
    wrong = {name: n for name, n in sizes.items() if n not in (1, size)}
    if wrong:
        raise ValueError(f"batch sizes disagree: {sizes} (each must be 1 or {size})")
    return size


def batch_result(out: np.ndarray, batch: InputBatch, parameters: dict) -> np.ndarray:
    """The kernels' output ``(B, N, 4)``, without the batch axis when nothing in the call had one."""
    batched = batch.data_batched or batch.q0_batched or any(np.ndim(value) > 0 for value in parameters.values())
    return out if batched else out[0]


def gyro_fast(gyr, acc=None, mag=None, *, fs_hz, q0=None, method: str = "exponential") -> np.ndarray:
    """Compiled :func:`limbkit.orientation.reference.gyro` (same arguments, plus the batch axis)."""
    if method not in ("exponential", "small_angle"):
        raise ValueError(f"method must be 'exponential' or 'small_angle', got {method!r}")
    batch = InputBatch(gyr, acc, mag, q0, need_acc=False)
    given = {"fs_hz": fs_hz}
    dt = 1.0 / batch_parameter(fs_hz, "fs_hz", positive=True)
    size = common_batch_size(batch, {"fs_hz": dt})
    out = np.empty((size, batch.n_samples, 4))
    _kernels().gyro_batch(batch.gyr, dt, batch.q_init, method == "small_angle", out)
    return batch_result(out, batch, given)


def _complementary(gyr, acc, mag, fs_hz, alpha, pitch_limit_rad, q0, euler: bool):
    batch = InputBatch(gyr, acc, mag, q0, need_acc=True)
    given = {"fs_hz": fs_hz, "alpha": alpha, "pitch_limit_rad": pitch_limit_rad}
    dt = 1.0 / batch_parameter(fs_hz, "fs_hz", positive=True)
    if alpha is None:  # the recommended time constant at each sampling rate
        alpha = dt / (reference.COMPLEMENTARY_TIME_CONSTANT_S + dt)
    parameters = {
        "fs_hz": dt,
        "alpha": batch_parameter(alpha, "alpha", low=0.0, high=1.0),
        "pitch_limit_rad": batch_parameter(pitch_limit_rad, "pitch_limit_rad"),
    }
    size = common_batch_size(batch, parameters)
    out = np.empty((size, batch.n_samples, 4))
    _kernels().complementary_batch(
        batch.gyr,
        batch.acc,
        batch.acc_valid,
        batch.mag,
        batch.mag_valid,
        batch.use_mag,
        parameters["fs_hz"],
        parameters["alpha"],
        parameters["pitch_limit_rad"],
        euler,
        batch.q_init,
        out,
    )
    return batch_result(out, batch, given)


def complementary_fast(
    gyr,
    acc,
    mag=None,
    *,
    fs_hz,
    alpha=None,
    pitch_limit_rad=reference.PITCH_LIMIT_RAD,
    q0=None,
) -> np.ndarray:
    """Compiled :func:`limbkit.orientation.reference.complementary` (eq. 8), plus the batch axis."""
    return _complementary(gyr, acc, mag, fs_hz, alpha, pitch_limit_rad, q0, euler=True)


def complementary_quaternion_fast(gyr, acc, mag=None, *, fs_hz, alpha=None, q0=None) -> np.ndarray:
    """Compiled :func:`limbkit.orientation.reference.complementary_quaternion`, plus the batch axis."""
    return _complementary(gyr, acc, mag, fs_hz, alpha, np.pi, q0, euler=False)


def kalman_fast(
    gyr,
    acc,
    mag=None,
    *,
    fs_hz,
    gyr_noise_rps=reference.KALMAN_GYR_NOISE_RPS,
    acc_noise_mps2=reference.KALMAN_ACC_NOISE_MPS2,
    mag_noise=reference.KALMAN_MAG_NOISE,
    initial_std_rad=reference.KALMAN_INITIAL_STD_RAD,
    q0=None,
) -> np.ndarray:
    """Compiled :func:`limbkit.orientation.reference.kalman` (eq. 9-14), plus the batch axis."""
    batch = InputBatch(gyr, acc, mag, q0, need_acc=True)
    given = {
        "fs_hz": fs_hz,
        "gyr_noise_rps": gyr_noise_rps,
        "acc_noise_mps2": acc_noise_mps2,
        "mag_noise": mag_noise,
        "initial_std_rad": initial_std_rad,
    }
    parameters = {name: batch_parameter(value, name, positive=True) for name, value in given.items()}
    parameters["fs_hz"] = 1.0 / parameters["fs_hz"]
    size = common_batch_size(batch, parameters)
    out = np.empty((size, batch.n_samples, 4))
    _kernels().kalman_batch(
        batch.gyr,
        batch.acc,
        batch.acc_valid,
        batch.mag,
        batch.mag_valid,
        batch.use_mag,
        parameters["fs_hz"],
        parameters["gyr_noise_rps"],
        parameters["acc_noise_mps2"] / frames.GRAVITY_MPS2,
        parameters["mag_noise"],
        parameters["initial_std_rad"],
        reference.HEADING_STD_WITHOUT_MAG_RAD,
        batch.q_init,
        out,
    )
    return batch_result(out, batch, given)


def gyro_small_angle_fast(gyr, acc=None, mag=None, *, fs_hz, q0=None) -> np.ndarray:
    """:func:`gyro_fast` with the paper's small-angle step (eq. 4), for the estimator registry."""
    return gyro_fast(gyr, acc, mag, fs_hz=fs_hz, q0=q0, method="small_angle")


__all__ = [
    "gyro_fast",
    "gyro_small_angle_fast",
    "complementary_fast",
    "complementary_quaternion_fast",
    "kalman_fast",
]
