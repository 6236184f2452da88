"""The smartphone benchmark (tyrex): alignment of the optical reference, then the estimators tuned on BROAD.

:func:`tyrex_alignment` estimates the two constant rotations that make the Qualisys rigid body comparable with the
phone; :func:`run_tyrex_benchmark` scores every estimator (and the phone's own fusion) on the recordings and writes
``tyrex_benchmark.json``.
"""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.transform import Rotation

from limbkit import analysis, datasets, frames
from limbkit.benchmark.broad_study import DEFAULTS_CHECKED
from limbkit.benchmark.stored import RESULT_FILES, TYREX_RESULT_FILES, write_json
from limbkit.benchmark.trials import METRICS, json_scalar, quiet_input_warnings, resolve_estimator, trial_errors
from limbkit.orientation import limbkit_filter
from limbkit.results import input_path, reports_folder


@dataclass(frozen=True)
class TyrexAlignment:
    """The two constant rotations that make the Qualisys rigid body comparable with the phone.

    ``q_ref(t) = q_earth_from_qualisys * q_qualisys_body(t) * q_body_from_phone`` is the phone's R_GS (NWU)
    according to the motion capture.

    Attributes
    ----------
    q_earth_from_qualisys : (4,) ndarray
        Qualisys lab frame -> NWU earth frame.
    q_body_from_phone : (4,) ndarray
        Phone sensor frame -> rigid-body frame.
    body_from_phone_residual_rps : float
        RMS of ``w_body - R w_phone`` over the samples used (angular rates; the fit of ``q_body_from_phone``).
    earth_tilt_deg : float
        Angle between the Qualisys z axis and the vertical.
    earth_heading_deg : float
        Heading of the Qualisys x axis from magnetic north (towards west positive, as NWU yaw).
    n_rate_samples, n_field_samples : int
        Samples behind each estimate.
    """

    q_earth_from_qualisys: np.ndarray
    q_body_from_phone: np.ndarray
    body_from_phone_residual_rps: float
    earth_tilt_deg: float
    earth_heading_deg: float
    n_rate_samples: int
    n_field_samples: int

    def reference(self, q_qualisys_body) -> np.ndarray:
        """The phone's R_GS (NWU) according to the motion capture, for body orientations ``(N, 4)``."""
        q = frames.quat_multiply(self.q_earth_from_qualisys, np.asarray(q_qualisys_body, dtype=float))
        return frames.quat_multiply(q, self.q_body_from_phone)


def phone_arrays(session):
    """``(time, gyr, acc, mag, phone orientation, fs_hz)`` of a tyrex session's phone recording."""
    phone = session.recordings["phone"]
    return (
        phone.time,
        phone.vectors("phone", "gyr"),
        phone.vectors("phone", "acc"),
        phone.vectors("phone", "mag"),
        phone.vectors("phone", "ori"),
        phone.fs_hz,
    )


def qualisys_on(session, time_s) -> np.ndarray:
    """The rigid body's orientation (Qualisys frame) interpolated (normalised linear) at the phone's times;
    NaN outside the capture and next to lost frames.
    """
    qualisys = session.recordings["qualisys"]
    t_q = qualisys.time
    q = qualisys.vectors("rigidbody", "ori")
    valid = np.isfinite(q).all(axis=1)
    q_filled = q.copy()
    q_filled[valid] = frames.quat_continuous(q[valid])
    out = np.full((len(time_s), 4), np.nan)
    index = np.searchsorted(t_q, time_s)
    inside = (index > 0) & (index < len(t_q))
    i1 = np.clip(index, 1, len(t_q) - 1)
    i0 = i1 - 1
    ok = inside & valid[i0] & valid[i1]
    w = ((time_s - t_q[i0]) / (t_q[i1] - t_q[i0]))[:, None]
    mixed = (1.0 - w) * q_filled[i0] + w * frames.quat_align_sign(q_filled[i1], q_filled[i0])
    with np.errstate(invalid="ignore"):
        mixed /= np.linalg.norm(mixed, axis=1, keepdims=True)
    out[ok] = mixed[ok]
    return out


def tyrex_alignment(session, *, field_norm_tol: float = 0.05, earth_field_dip_from: str = "data") -> TyrexAlignment:
    """Estimate the Qualisys-to-earth and phone-to-body rotations of one tyrex recording from its data.

    * Phone -> body: the body's angular rate from successive Qualisys frames, ``w_B = 60 Hz * rotvec(R_k^T
      R_k+1)``, against the phone's gyroscope at the same instants: ``w_B = R_BP w_P``, solved in the least-squares
      sense (Wahba's problem, :meth:`scipy.spatial.transform.Rotation.align_vectors`), over samples where both
      exist.
    * Qualisys -> earth: gravity and the magnetic field seen in the Qualisys frame, ``R_QB R_BP a_P`` and
      ``R_QB R_BP m_P``, averaged, against the NWU directions ``+z`` (up) and the field direction (north and
      down, its dip from the data); again Wahba's problem, gravity weighted most so that the field only sets
      the heading. Field samples whose norm deviates by more than ``field_norm_tol`` from the recording's
      median are left out (magnetic disturbances).

    Returns
    -------
    TyrexAlignment
    """
    time_s, gyr, acc, mag, _, _ = phone_arrays(session)
    q_qb = qualisys_on(session, time_s)
    usable = np.isfinite(q_qb).all(axis=1)
    # Body rates from the Qualisys orientation at the phone's rate, centred differences.
    dt = np.gradient(time_s)
    rotation = frames.as_rotation(np.where(usable[:, None], q_qb, [1.0, 0.0, 0.0, 0.0]))
    rel = (rotation[:-2].inv() * rotation[2:]).as_rotvec() / (time_s[2:] - time_s[:-2])[:, None]
    w_body = np.full_like(gyr, np.nan)
    w_body[1:-1] = rel
    ok = (
        usable
        & np.roll(usable, 1)
        & np.roll(usable, -1)
        & np.isfinite(gyr).all(axis=1)
        & np.isfinite(w_body).all(axis=1)
    )
    ok[[0, -1]] = False
    # Low rates carry little direction information and much noise: use the moving samples.
    moving = ok & (np.linalg.norm(gyr, axis=1) > 0.3)
    r_bp, _ = Rotation.align_vectors(w_body[moving], gyr[moving])
    residual = np.sqrt(np.mean(np.sum((w_body[moving] - r_bp.apply(gyr[moving])) ** 2, axis=1)))
    q_bp = frames.quat_from_rotation(r_bp)
    del dt
    # Gravity and field in the Qualisys frame.
    r_qp = rotation * r_bp
    acc_ok = usable & np.isfinite(acc).all(axis=1)
    gravity_q = r_qp[acc_ok].apply(acc[acc_ok]).mean(axis=0)
    norms = np.linalg.norm(mag, axis=1)
    field_ok = usable & np.isfinite(mag).all(axis=1)
    median = np.median(norms[field_ok])
    field_ok &= np.abs(norms / median - 1.0) <= field_norm_tol
    field_q = r_qp[field_ok].apply(mag[field_ok] / norms[field_ok, None]).mean(axis=0)
    up_q = gravity_q / np.linalg.norm(gravity_q)
    dip = math.asin(float(np.clip(-(field_q @ up_q) / np.linalg.norm(field_q), -1.0, 1.0)))
    north_nwu = np.array([math.cos(dip), 0.0, -math.sin(dip)])
    r_eq, _ = Rotation.align_vectors(
        np.array([[0.0, 0.0, 1.0], north_nwu]), np.array([up_q, field_q / np.linalg.norm(field_q)]), weights=[1e6, 1.0]
    )
    q_eq = frames.quat_from_rotation(r_eq)
    z_e = r_eq.apply([0.0, 0.0, 1.0])
    x_e = r_eq.apply([1.0, 0.0, 0.0])
    return TyrexAlignment(
        q_earth_from_qualisys=q_eq,
        q_body_from_phone=q_bp,
        body_from_phone_residual_rps=float(residual),
        earth_tilt_deg=float(np.degrees(math.acos(float(np.clip(z_e[2], -1.0, 1.0))))),
        earth_heading_deg=float(np.degrees(math.atan2(x_e[1], x_e[0]))),
        n_rate_samples=int(moving.sum()),
        n_field_samples=int(field_ok.sum()),
    )


def tyrex_errors(q_est, q_ref, mask) -> dict:
    """Total, heading, inclination RMSE (deg) and roll/pitch/yaw Euler-angle RMSE (deg) over ``mask``."""
    values = trial_errors(q_est, q_ref, mask)
    euler = analysis.euler_angle_errors(np.asarray(q_est)[mask], np.asarray(q_ref)[mask])
    yaw, pitch, roll = (float(np.degrees(analysis.rmse(euler[:, i]))) for i in range(3))
    return {
        **dict(zip(METRICS, map(float, values), strict=True)),
        "roll_rmse_deg": roll,
        "pitch_rmse_deg": pitch,
        "yaw_rmse_deg": yaw,
    }


TYREX_OWN_FUSION = {"android": "android_rotation_vector", "ios": "ios_core_motion"}
"""Platform -> the result key of the phone's own orientation (Android's rotation vector, Core Motion's attitude)."""


TYREX_ESTIMATORS = (
    "madgwick_fast",
    "mahony_fast",
    "complementary",
    "complementary_quaternion",
    "kalman",
    "complementary_bias",
    "kalman_bias",
    "limbkit",
    "vqf_9d",
    "imufusion",
)
"""The estimators run on the smartphone recordings (9D), at the BROAD TAGP where one was tuned."""


def run_tyrex_benchmark(
    root: Path | str | None = None,
    out_dir: Path | str | None = None,
    *,
    broad_tuned: Mapping | None = None,
    recordings: Iterable[str] | None = None,
    log: Callable[[str], None] = print,
) -> dict:
    """Align and score every estimator (and Android's rotation vector) on the tyrex recordings.

    Parameters are those tuned on BROAD (``broad_tuned``: the ``broad_tuned_parameters.json`` document; default:
    read from ``out_dir``), so the phone is a test the parameters never saw; limbkit's own filters
    (:data:`DEFAULTS_CHECKED`) run at their registered defaults, which were chosen on BROAD and cross-validated
    there (:func:`defaults_check`). The alignment of each recording is
    estimated from its own data (:func:`tyrex_alignment`). Scored: samples where the motion capture and the
    phone's gyroscope both have data, from 5 s after the start (the filters' start-up). Writes
    ``tyrex_benchmark.json``.

    ``recordings`` names the recordings to score, in order; default: the registered ones
    (:data:`limbkit.datasets.TYREX_REGISTERED_RECORDINGS`, those of the stored results), whatever else the copy
    holds. ``[p.name for p in limbkit.datasets.tyrex_recordings(root)]`` scores every loadable one. The folders
    of the copy that cannot be loaded (calibration sessions, folders missing a file) are named through ``log``.

    The phone's own fusion is scored beside the filters: ``android_rotation_vector`` for an Android recording,
    ``ios_core_motion`` (Core Motion's attitude) for an iOS one (:data:`TYREX_OWN_FUSION`).

    Raises
    ------
    FileNotFoundError
        A requested recording is not in the copy or cannot be loaded (the message says why).
    """
    out_dir = Path(out_dir) if out_dir is not None else reports_folder() / "results"
    root = datasets.resolve("tyrex", root) if root is None else Path(root)
    survey = datasets.tyrex_survey(root)
    if survey.skipped:
        log(survey.note())
    loadable = {folder.name: folder for folder in survey.recordings}
    names = list(recordings) if recordings is not None else list(datasets.TYREX_REGISTERED_RECORDINGS)
    why_not = {folder.split("/", 1)[1]: reason for folder, reason in survey.skipped}
    unusable = [f"{name} ({why_not.get(name, 'not in the copy')})" for name in names if name not in loadable]
    if unusable:
        raise FileNotFoundError(
            f"{root}: cannot score {'; '.join(unusable)}; loadable: {', '.join(loadable) or 'none'}"
        )
    if broad_tuned is None:
        path = input_path(out_dir / RESULT_FILES["tuned"])
        broad_tuned = json.loads(path.read_text(encoding="utf-8")) if path.is_file() else {}
    document = {
        "source": 'Michel T., Geneves P., Fourati H., Layaida N., "On Attitude Estimation with '
        'Smartphones", PerCom 2017 (tyrex-team/benchmarks-attitude-smartphones, CeCILL 2.1)',
        "recordings": {},
    }
    manager = quiet_input_warnings()
    try:
        for folder in (loadable[name] for name in names):
            session = datasets.load_tyrex_recording(folder)
            alignment = tyrex_alignment(session)
            time_s, gyr, acc, mag, q_android, fs_hz = phone_arrays(session)
            q_ref = alignment.reference(qualisys_on(session, time_s))
            gyro_present = np.isfinite(gyr).all(axis=1)
            mask = np.isfinite(q_ref).all(axis=1) & gyro_present & (time_s >= time_s[0] + 5.0)
            entry = {
                "alignment": {
                    k: (v.tolist() if isinstance(v, np.ndarray) else v) for k, v in alignment.__dict__.items()
                },
                "n_samples": int(len(time_s)),
                "scored_samples": int(mask.sum()),
                "fs_hz": fs_hz,
                "gyro_missing_s": float((~gyro_present).sum() / fs_hz),
                "results": {},
            }
            platform = session.recordings["phone"].info.get("platform", "android")
            entry["platform"] = platform
            entry["results"][TYREX_OWN_FUSION[platform]] = {
                **tyrex_errors(q_android, q_ref, mask & np.isfinite(q_android).all(axis=1)),
                "params": {},
            }
            for estimator in TYREX_ESTIMATORS:
                key = f"{estimator.removesuffix('_fast')}_tuned_9d"
                params = dict(broad_tuned.get(key, {}).get("params", {}))
                if estimator in DEFAULTS_CHECKED:
                    # limbkit's own filters at their registered defaults: chosen on BROAD and cross-validated there
                    # (the in-sample best of their BROAD search is not what the defaults check keeps)
                    registered = getattr(limbkit_filter, DEFAULTS_CHECKED[estimator])
                    params = {name: json_scalar(registered[name]) for name in params if name in registered}
                _, function = resolve_estimator(estimator)
                if estimator in ("complementary", "complementary_quaternion") and "alpha" in params:
                    # alpha is per sample: keep BROAD's time constant at the phone's rate.
                    tau = (1.0 - params["alpha"]) / (params["alpha"] * 285.714285714)
                    params["alpha"] = 1.0 / (1.0 + tau * fs_hz)
                q = function(gyr, acc, mag, fs_hz=fs_hz, **params)
                entry["results"][estimator.removesuffix("_fast")] = {
                    **tyrex_errors(q, q_ref, mask),
                    "params": {k: json_scalar(v) for k, v in params.items()},
                }
            document["recordings"][folder.name] = entry
            best = min(entry["results"].items(), key=lambda kv: kv[1][METRICS[0]])
            log(
                f"{folder.name}: aligned (tilt {alignment.earth_tilt_deg:.2f} deg, body residual "
                f"{alignment.body_from_phone_residual_rps:.3f} rad/s); best {best[0]} {best[1][METRICS[0]]:.2f} deg"
            )
    finally:
        manager.__exit__(None, None, None)
    write_json(out_dir / TYREX_RESULT_FILES["benchmark"], document)
    return document
