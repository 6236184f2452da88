"""The tables of the orientation experiments and the text the notebooks print from them: the turntable (E1, E2:
the reference's rate, the low-cost gyroscope scales, the turn angles of a real IMU) and the goniometer (E3: the
errors of every unit in every pose, their summaries per unit and per device type).

Each ``*_table`` function returns a DataFrame; each ``*_text`` function formats one for reading, as a fixed-width
table of the values rounded to two decimals.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from limbkit import calibration as cal
from limbkit import frames
from limbkit.analysis import euler_at_times, euler_deg, rmse, wrap_deg
from limbkit.calibration import dataset as ds
from limbkit.calibration.transitions import detect_static_quantised, gravity_matching_gyro
from limbkit.experiments.goniometer import pose_masks, static_orientation, unit_kind
from limbkit.experiments.recordings import has_motion, read_motion
from limbkit.experiments.twin_truth import true_z_gyro_sensitivity
from limbkit.orientation import acc_mag
from limbkit.paper import PaperResult, paper_value
from limbkit.recording import Recording
from limbkit.sim import sensors
from limbkit.sim.experiments import device_truth

ANGLE_INDEX = {"yaw": 0, "pitch": 1, "roll": 2}
"""Column of each angle in limbkit's ``[yaw, pitch, roll]`` Euler arrays."""

GONIOMETER_COMPARISONS = ("MTx-ref as mounted", "MTx-ref zeroed at 0 deg", "truth")
"""The references a unit's goniometer error is taken against."""

DECOMPOSITION_TERMS = ("unit vs its truth", "MTx-ref vs its truth", "mounting geometry")
"""The three terms whose sum is a unit's error against MTx-ref."""

_EULER_AXES = ("roll", "pitch", "yaw")


def _cell(value: float, width: int, missing: str) -> str:
    return missing if not np.isfinite(value) else f"{value:{width}.2f}"


# ---------------------------------------------------------------------------------------------------------------
# The errors of every unit in every pose.
# ---------------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class GoniometerErrors:
    """The goniometer errors of every unit.

    Attributes
    ----------
    errors : dict
        ``(axis, unit, comparison)`` -> per-sample error (deg) of the session's angle, NaN outside the poses.
    parts : dict
        ``(axis, unit)`` -> the terms of the MTx-ref comparison (:data:`DECOMPOSITION_TERMS`), with the masks
        ``"mask0"`` (the 0 deg pose) and ``"inside"`` (any pose).
    poses : pandas.DataFrame
        One row per axis, unit, comparison and pose: ``angle_deg``, ``mean_deg``, ``sd_deg``, ``n``.
    overall : pandas.DataFrame
        One row per axis, unit and comparison: ``rms_deg`` over the poses.
    """

    errors: dict
    parts: dict
    poses: pd.DataFrame
    overall: pd.DataFrame


def goniometer_errors(
    motion_dir: Path | str, subject: str, sessions: Mapping[str, str], units: Sequence[str], reference: str
) -> GoniometerErrors:
    """Each unit's static error per goniometer session (``axis -> task``) against MTx-ref and against truth.

    The Wii Remote has no magnetometer, so its yaw is left out; ``reference`` is compared against truth only.
    """
    errors, parts, pose_rows = {}, {}, []
    for axis, task in sessions.items():
        i = ANGLE_INDEX[axis]
        truth = read_motion(motion_dir, subject, task, "truth")
        reference_recording = read_motion(motion_dir, subject, task, reference)
        ref_est = euler_deg(static_orientation(reference_recording, reference))
        ref_true = euler_deg(device_truth(truth, reference)["q_gs"])
        for unit in units:
            if unit_kind(unit) == "wiimote" and axis == "yaw":
                continue
            recording = read_motion(motion_dir, subject, task, unit)
            masks = pose_masks(recording, axis)
            inside = np.logical_or.reduce(list(masks.values()))
            estimate = euler_deg(static_orientation(recording, unit))[:, i]
            true = euler_deg(device_truth(truth, unit)["q_gs"])[:, i]
            ref_at_unit = euler_at_times(reference_recording.time, ref_est, recording.time)[:, i]
            ref_true_at_unit = euler_at_times(reference_recording.time, ref_true, recording.time)[:, i]
            vs_ref = wrap_deg(estimate - ref_at_unit)
            series = {"truth": wrap_deg(estimate - true)}
            if unit != reference:
                series["MTx-ref as mounted"] = vs_ref
                series["MTx-ref zeroed at 0 deg"] = vs_ref - vs_ref[masks[0]].mean()
                parts[(axis, unit)] = {
                    "unit vs its truth": wrap_deg(estimate - true),
                    "MTx-ref vs its truth": wrap_deg(ref_at_unit - ref_true_at_unit),
                    "mounting geometry": wrap_deg(true - ref_true_at_unit),
                    "mask0": masks[0],
                    "inside": inside,
                }
            for comparison, error in series.items():
                errors[(axis, unit, comparison)] = np.where(inside, error, np.nan)
                for angle, mask in masks.items():
                    pose_rows.append(
                        {
                            "axis": axis,
                            "unit": unit,
                            "comparison": comparison,
                            "angle_deg": angle,
                            "mean_deg": error[mask].mean(),
                            "sd_deg": error[mask].std(ddof=1),
                            "n": int(mask.sum()),
                        }
                    )
    poses = pd.DataFrame(pose_rows)
    overall = pd.DataFrame(
        [
            {"axis": axis, "unit": unit, "comparison": comparison, "rms_deg": rmse(error)}
            for (axis, unit, comparison), error in errors.items()
        ]
    )
    return GoniometerErrors(errors=errors, parts=parts, poses=poses, overall=overall)


def samples_per_pose_text(poses: pd.DataFrame) -> str:
    """``"<n> pose statistics; samples per pose: <kind> <n>, ..."``."""
    per_kind = poses.assign(kind=poses.unit.map(unit_kind)).groupby("kind").n.first()
    return f"{len(poses)} pose statistics; samples per pose: " + ", ".join(f"{k} {n}" for k, n in per_kind.items())


def overall_error_table(overall: pd.DataFrame, units: Sequence[str], comparisons: Sequence[str]) -> pd.DataFrame:
    """RMS error (deg) per unit (rows, in ``units`` order) and ``(comparison, axis)`` (columns), NaN where none."""
    table = overall.pivot_table(index="unit", columns=["comparison", "axis"], values="rms_deg")
    columns = pd.MultiIndex.from_tuples(
        [(c, a) for c in comparisons for a in _EULER_AXES], names=["comparison", "axis"]
    )
    return pd.DataFrame(
        [
            [table.get((comparison, axis), pd.Series(dtype=float)).get(unit, np.nan) for comparison, axis in columns]
            for unit in units
        ],
        index=pd.Index(list(units), name="unit"),
        columns=columns,
    )


def overall_error_text(table: pd.DataFrame) -> str:
    """The fixed-width text of :func:`overall_error_table`, ``-`` where not applicable."""
    comparisons = list(dict.fromkeys(table.columns.get_level_values(0)))
    lines = [
        "Overall static error per unit, RMS over the nine 30 s poses (deg), simulated",
        f"{'':9s}" + "".join(f"{c:>27s}" for c in comparisons),
        f"{'unit':9s}" + "   roll  pitch    yaw  " * len(comparisons),
    ]
    for unit, row in table.iterrows():
        cells = [_cell(v, 7, "    -  ") for v in row.to_numpy()]
        lines.append(f"{unit:9s}" + "".join(" " + "".join(cells[k : k + 3]) + "  " for k in range(0, len(cells), 3)))
    return "\n".join(lines)


def device_type_error_table(errors: Mapping, comparisons: Sequence[str], axes: Sequence[str]) -> pd.DataFrame:
    """RMS error (deg) pooled over the units of each device type: one row per device, comparison and axis."""
    rows = []
    for device in ("mtx", "psmove", "wiimote"):
        for comparison in comparisons:
            for axis in axes:
                chunks = [
                    e for (a, u, c), e in errors.items() if a == axis and unit_kind(u) == device and c == comparison
                ]
                rows.append(
                    {
                        "device": device,
                        "comparison": comparison,
                        "axis": axis,
                        "rms_deg": rmse(np.concatenate(chunks)) if chunks else np.nan,
                    }
                )
    return pd.DataFrame(rows)


def device_type_error_text(summary: pd.DataFrame) -> str:
    """The text of :func:`device_type_error_table` per device type, each beside the paper's value when it has one."""
    rms = summary.set_index(["device", "comparison", "axis"]).rms_deg
    comparisons = list(dict.fromkeys(summary.comparison))
    lines = ["Static Euler-angle error, RMS (deg), simulated           roll   pitch     yaw"]
    for device in ("psmove", "mtx", "wiimote"):
        for comparison in comparisons:
            values = [rms[(device, comparison, axis)] for axis in _EULER_AXES]
            lines.append(f"  {device:8s} vs {comparison:27s}   " + "".join(_cell(v, 8, "      - ") for v in values))
        try:
            printed = [paper_value("E3", f"static_error_{axis}", device).value for axis in _EULER_AXES]
        except KeyError:
            lines.append(f"  {device:8s} {'paper: no number in the text':30s}")
            continue
        label = "paper (measured)" if device == "psmove" else "paper (specification)"
        lines.append(f"  {device:8s} {label:30s}   " + "".join(f"{v:8.2f}" for v in printed))
    return "\n".join(lines)


def pose_error_table(poses: pd.DataFrame, comparison: str, units: Sequence[str]) -> pd.DataFrame:
    """``"mean ± SD"`` (deg) per pose (rows: axis, angle) and unit (columns), ``-`` where not applicable."""
    chosen = poses[poses.comparison == comparison].copy()
    chosen["value"] = [f"{m:+.2f} ± {s:.2f}" for m, s in zip(chosen.mean_deg, chosen.sd_deg, strict=True)]
    wide = chosen.pivot_table(index=["axis", "angle_deg"], columns="unit", values="value", aggfunc="first")
    wide = wide.reindex(columns=[u for u in units if u in wide.columns])
    return wide.reindex(list(_EULER_AXES), level=0).fillna("-")


# ---------------------------------------------------------------------------------------------------------------
# What the MTx-ref comparison measures.
# ---------------------------------------------------------------------------------------------------------------


def reference_decomposition_table(parts: Mapping, units: Sequence[str]) -> pd.DataFrame:
    """RMS (deg) of each term of the MTx-ref error (:data:`DECOMPOSITION_TERMS`) and of their total, each zeroed at
    the 0 deg pose: one row per axis and unit of ``units`` that has the terms.
    """
    rows = []
    for axis in _EULER_AXES:
        for unit in units:
            if (axis, unit) not in parts:
                continue
            p = parts[(axis, unit)]
            zeroed = {
                name: np.where(p["inside"], p[name] - p[name][p["mask0"]].mean(), np.nan)
                for name in DECOMPOSITION_TERMS
            }
            total = zeroed["unit vs its truth"] - zeroed["MTx-ref vs its truth"] + zeroed["mounting geometry"]
            rows.append(
                {
                    "axis": axis,
                    "unit": unit,
                    **{name: rmse(zeroed[name]) for name in DECOMPOSITION_TERMS},
                    "total": rmse(total),
                }
            )
    return pd.DataFrame(rows)


def reference_decomposition_text(table: pd.DataFrame) -> str:
    """The fixed-width text of :func:`reference_decomposition_table`."""
    lines = [
        "RMS over the poses, each term zeroed at the 0 deg pose (deg), simulated",
        f"{'':16s}{'unit vs its truth':>19s}{'MTx-ref vs its truth':>22s}{'mounting geometry':>19s}{'total':>8s}",
    ]
    for row in table.itertuples(index=False):
        unit_term, ref_term, geometry, total = row[2:6]
        lines.append(f"{row.axis:6s}{row.unit:10s}{unit_term:19.2f}{ref_term:22.2f}{geometry:19.2f}{total:8.2f}")
    return "\n".join(lines)


def error_by_reference_table(
    motion_dir: Path | str,
    subject: str,
    sessions: Mapping[str, str],
    candidates: Sequence[str],
    units: Sequence[str],
) -> pd.DataFrame:
    """RMS error (deg) of ``units`` pooled, zeroed at the 0 deg pose, against each MTx of ``candidates`` as the
    reference: one row per candidate, one column per session axis.
    """
    rows = []
    for candidate in candidates:
        values = {}
        for axis, task in sessions.items():
            i = ANGLE_INDEX[axis]
            other = read_motion(motion_dir, subject, task, candidate)
            other_est = euler_deg(static_orientation(other, candidate))
            chunks = []
            for unit in units:
                recording = read_motion(motion_dir, subject, task, unit)
                masks = pose_masks(recording, axis)
                inside = np.logical_or.reduce(list(masks.values()))
                error = wrap_deg(
                    euler_deg(static_orientation(recording, unit))[:, i]
                    - euler_at_times(other.time, other_est, recording.time)[:, i]
                )
                chunks.append((error - error[masks[0]].mean())[inside])
            values[axis] = rmse(np.concatenate(chunks))
        rows.append({"reference": candidate, **values})
    return pd.DataFrame(rows).set_index("reference")


def error_by_reference_text(table: pd.DataFrame) -> str:
    """The fixed-width text of :func:`error_by_reference_table` for the PS Moves."""
    lines = [
        "PS Move error vs each MTx as the reference, zeroed at the 0 deg pose: RMS over both Moves (deg), simulated",
        f"{'reference':10s}{'roll':>8s}{'pitch':>8s}{'yaw':>8s}",
    ]
    for candidate, row in table.iterrows():
        lines.append(f"{candidate:10s}" + "".join(f"{v:8.2f}" for v in row.to_numpy()))
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------------------------
# Why yaw is worse than roll and pitch.
# ---------------------------------------------------------------------------------------------------------------


def site_field_text(site: Mapping) -> str:
    """The site's field: magnitude, inclination, horizontal part and tan(inclination)."""
    inclination = math.radians(site["inclination_deg"])
    horizontal_ut = site["magnitude_uT"] * math.cos(inclination)
    return (
        f"site field {site['magnitude_uT']:.2f} uT, inclination {site['inclination_deg']:.1f} deg, "
        f"horizontal {horizontal_ut:.2f} uT; tan(I) = {math.tan(inclination):.2f}"
    )


def yaw_noise_table(site: Mapping, sample_rates_hz: Mapping[str, float], poses: pd.DataFrame) -> pd.DataFrame:
    """Per PS Move (``unit -> sample rate``): the magnetometer noise the twin's error model gives, the yaw noise it
    predicts over the site's horizontal field, the SD and mean offset (RMS over the poses) of the yaw error against
    truth, and the tilt noise of the accelerometer, all per sample.
    """
    horizontal_ut = site["magnitude_uT"] * math.cos(math.radians(site["inclination_deg"]))
    rows = []
    for unit, fs_hz in sample_rates_hz.items():
        white = sensors.noise_sigma_per_sample("psmove", "mag", fs_hz)[0]
        step = sensors.parameter("psmove", "mag", "quantisation_step").value
        sigma_ut = math.hypot(white, step / math.sqrt(12.0))
        within = poses[(poses.axis == "yaw") & (poses.unit == unit) & (poses.comparison == "truth")]
        acc_noise = sensors.noise_sigma_per_sample("psmove", "acc", fs_hz)
        rows.append(
            {
                "unit": unit,
                "mag_noise_uT": sigma_ut,
                "predicted_yaw_noise_deg": math.degrees(sigma_ut / horizontal_ut),
                "measured_sd_deg": np.sqrt(np.mean(within.sd_deg**2)),
                "mean_offset_rms_deg": np.sqrt(np.mean(within.mean_deg**2)),
                "acc_tilt_noise_deg": math.degrees(acc_noise[1] / frames.GRAVITY_MPS2),
            }
        )
    return pd.DataFrame(rows)


def yaw_noise_text(table: pd.DataFrame) -> str:
    """Two lines per unit of :func:`yaw_noise_table`."""
    lines = []
    for row in table.itertuples(index=False):
        lines.append(
            f"{row.unit}: magnetometer noise {row.mag_noise_uT:.3f} uT per sample -> predicted yaw noise "
            f"{row.predicted_yaw_noise_deg:.2f} deg; measured SD within the poses "
            f"{row.measured_sd_deg:.2f} deg; mean offset over the poses (RMS) "
            f"{row.mean_offset_rms_deg:.2f} deg"
        )
        lines.append(f"   for comparison, accelerometer noise / g = {row.acc_tilt_noise_deg:.2f} deg (roll) per sample")
    return "\n".join(lines)


def tilt_leak_table(recording, unit: str, inclination_deg: float) -> pd.DataFrame:
    """The change of ``unit``'s acc&mag yaw (deg) in each yaw pose when its accelerometer data are tilted by 1 deg
    about the sensor x and y axes, beside the first-order predictions ``tan(I) cos(heading)`` and
    ``-tan(I) sin(heading)``.
    """
    inclination = math.radians(inclination_deg)
    acc, mag = recording.vectors(unit, "acc"), recording.vectors(unit, "mag")
    base = euler_deg(acc_mag(None, acc, mag, fs_hz=recording.fs_hz))
    tilted = {}
    for name, axis_vector in (("x", [1.0, 0.0, 0.0]), ("y", [0.0, 1.0, 0.0])):
        q_tilt = frames.quat_from_axis_angle(axis_vector, math.radians(1.0))
        changed = euler_deg(acc_mag(None, frames.rotate_to_global(q_tilt, acc), mag, fs_hz=recording.fs_hz))
        tilted[name] = wrap_deg(changed[:, 0] - base[:, 0])
    rows = []
    for mask in pose_masks(recording, "yaw").values():
        heading = math.radians(base[mask, 0].mean())
        rows.append(
            {
                "heading_deg": math.degrees(heading),
                "about_x_deg": tilted["x"][mask].mean(),
                "tan_i_cos": math.tan(inclination) * math.cos(heading),
                "about_y_deg": tilted["y"][mask].mean(),
                "minus_tan_i_sin": -math.tan(inclination) * math.sin(heading),
            }
        )
    return pd.DataFrame(rows)


def tilt_leak_text(table: pd.DataFrame) -> str:
    """The fixed-width text of :func:`tilt_leak_table`."""
    lines = [
        "tilt the accelerometer data by 1 deg -> change of yaw (deg) per pose; first-order prediction tan(I) "
        "cos/sin(heading)",
        f"{'heading':>8s} {'about x (roll)':>15s} {'tan(I) cos':>11s} {'about y (pitch)':>16s} {'-tan(I) sin':>12s}",
    ]
    for row in table.itertuples(index=False):
        lines.append(
            f"{row.heading_deg:8.1f} {row.about_x_deg:15.2f} {row.tan_i_cos:11.2f}"
            f" {row.about_y_deg:16.2f} {row.minus_tan_i_sin:12.2f}"
        )
    return "\n".join(lines)


# ---------------------------------------------------------------------------------------------------------------
# The recorded results.
# ---------------------------------------------------------------------------------------------------------------

_HEADLINE = {"psmove": "MTx-ref zeroed at 0 deg", "wiimote": "MTx-ref zeroed at 0 deg", "mtx": "truth"}
_SUFFIX = {
    "MTx-ref zeroed at 0 deg": "_vs_mtx_ref_zeroed",
    "MTx-ref as mounted": "_vs_mtx_ref_as_mounted",
    "truth": "_vs_truth",
}
_ESTIMATE = {
    "psmove": "acc&mag (eq. 1-3), both units",
    "wiimote": "accelerometer tilt (eq. 1-2), both units",
    "mtx": "on-board orientation",
}
_AGAINST = {
    "MTx-ref zeroed at 0 deg": "vs the on-board orientation of mtx1, zeroed at the 0 deg pose",
    "MTx-ref as mounted": "vs the on-board orientation of mtx1 as mounted (housing misalignment included)",
    "truth": "vs the device's exact orientation from the twin (not measurable in the paper)",
}


def goniometer_result_table(summary: pd.DataFrame) -> pd.DataFrame:
    """The results to record from :func:`device_type_error_table`: ``metric``, ``device``, ``value``, ``paper``
    (``"auto"`` for the paper's own number, else None) and ``note``, in the order roll, pitch, yaw.

    The headline metric of a device is the comparison the paper could make (MTx-ref zeroed at 0 deg) for the
    low-cost devices, and truth for the MTx; the other comparisons carry a suffix.
    """
    rms = summary.set_index(["device", "comparison", "axis"]).rms_deg
    comparisons = list(dict.fromkeys(summary.comparison))
    rows = []
    for axis in _EULER_AXES:
        for device in ("psmove", "mtx", "wiimote"):
            for comparison in comparisons:
                value = rms[(device, comparison, axis)]
                if not np.isfinite(value):
                    continue
                headline = comparison == _HEADLINE[device]
                units = (
                    "all four units"
                    if device == "mtx" and comparison == "truth"
                    else ("mtx2-mtx4" if device == "mtx" else "")
                )
                note = f"{_ESTIMATE[device]} {_AGAINST[comparison]}; RMS over 9 poses x 30 s" + (
                    f", {units}" if units else ""
                )
                rows.append(
                    {
                        "metric": f"static_error_{axis}" + ("" if headline else _SUFFIX[comparison]),
                        "device": device,
                        "value": value,
                        "paper": "auto" if headline and device != "wiimote" else None,
                        "note": note,
                    }
                )
    results = pd.DataFrame(rows, dtype=object)  # object: keeps None in ``paper``
    results["value"] = results["value"].astype(float)
    return results


# ---------------------------------------------------------------------------------------------------------------
# The turntable (E1, E2) and the gyroscope scale of a real IMU.
# ---------------------------------------------------------------------------------------------------------------

TURNTABLE_RATE_METRIC = {"turntable33": "turntable_rate_33rpm", "turntable45": "turntable_rate_45rpm"}
"""The paper's metric of the turntable rate of each turntable task."""


def read_turntable_runs(
    motion_dir: Path | str, subject: str, tasks: Sequence[str], run_numbers: Sequence[int], units: Sequence[str]
) -> dict[tuple[str, int], dict[str, Recording]] | None:
    """``(task, run) -> tracksys -> recording`` of every turntable run of ``units``; None unless the dataset is the
    twin's (a six-position recording with truth, and every run of every unit).
    """
    complete = has_motion(motion_dir, subject, "sixpos", "truth") and all(
        has_motion(motion_dir, subject, task, name, run) for task in tasks for run in run_numbers for name in units
    )
    if not complete:
        return None
    return {
        (task, run): {name: read_motion(motion_dir, subject, task, name, run) for name in units}
        for task in tasks
        for run in run_numbers
    }


def turntable_rate_text(e1: Mapping[str, Mapping], paper: Mapping[str, PaperResult]) -> str:
    """The reference's turntable rate per task (:func:`~limbkit.experiments.static_calibration.turntable_rate_check`),
    as recorded and with the rests removed, beside the paper's value of each task.
    """
    lines = []
    for task, result in e1.items():
        lines.append(
            f"{task}: nominal {result['as recorded'].nominal_radps:.3f} rad/s ({result['rpm']:.2f} rpm); "
            f"paper {paper[task].value:.3f} +- {paper[task].sd:.3f}"
        )
        for kind in ("as recorded", "rest removed"):
            check = result[kind]
            within = "within" if check.within_tolerance else "NOT within"
            lines.append(
                f"   MTx {kind:13s} {check.mean_radps:.4f} +- {check.sd_radps:.4f} rad/s "
                f"({check.relative_error:+.2%} of nominal, {within} 0.1 %)"
            )
    return "\n".join(lines)


def turntable_rate_result_table(e1: Mapping[str, Mapping]) -> pd.DataFrame:
    """The E1 results to record for the MTx: ``metric``, ``value`` (rad/s), ``paper`` and ``note``, per task the rate
    as recorded (the paper's metric) and with each run's rest output removed.
    """
    rows = []
    for task, result in e1.items():
        metric = TURNTABLE_RATE_METRIC[task]
        check = result["as recorded"]
        note = (
            f"MTx as recorded, mean of 5 runs, SD {check.sd_radps:.3f} rad/s; the twin spins at "
            f"{check.nominal_radps:.3f} rad/s ({result['rpm']:.2f} rpm)"
        )
        rows.append({"metric": metric, "value": check.mean_radps, "paper": "auto", "note": note})
        check = result["rest removed"]
        note = f"each run's rest output removed; SD {check.sd_radps:.4f} rad/s"
        rows.append({"metric": f"{metric}_rests_removed", "value": check.mean_radps, "paper": None, "note": note})
    results = pd.DataFrame(rows, dtype=object)  # object: keeps None in ``paper``
    results["value"] = results["value"].astype(float)
    return results


@dataclass(frozen=True)
class TurntableScale:
    """One low-cost unit's gyroscope scale from the turntable (E2).

    Attributes
    ----------
    unit : str
        Its tracksys label.
    per_run_error : numpy.ndarray
        Relative error of eq. 25's z sensitivity of each run against the twin's true sensitivity.
    scale_error : float
        Relative error of the z sensitivity calibrated from the 33 1/3 rpm runs.
    rates_45 : numpy.ndarray
        The calibrated rate (rad/s) of each 45 rpm run (out of sample).
    nominal_45 : float
        The nominal 45 rpm rate (rad/s).
    units : str
        The unit of the raw gyroscope output.
    sensitivity : float
        The calibrated z sensitivity (raw units per rad/s).
    """

    unit: str
    per_run_error: np.ndarray
    scale_error: float
    rates_45: np.ndarray
    nominal_45: float
    units: str
    sensitivity: float


def turntable_scales(
    motion_dir: Path | str,
    subject: str,
    runs: Mapping[tuple[str, int], Mapping],
    low_cost: Mapping[str, str],
    tasks: Sequence[str],
    run_numbers: Sequence[int],
) -> dict[str, TurntableScale]:
    """Device -> :class:`TurntableScale` of each low-cost unit (``device -> tracksys``), from its turntable
    recordings ``runs[(task, run)][tracksys]`` and its six-position recording (for the offset).
    """
    scales = {}
    for device, unit in low_cost.items():
        measured = {
            (task, run): ds.measure_turntable_run(runs[(task, run)][unit], label=f"{task} run {run}")
            for task in tasks
            for run in run_numbers
        }
        sixpos = read_motion(motion_dir, subject, "sixpos", unit)
        found = ds.six_position(sixpos)
        calibration_33 = ds.gyro_calibration(
            sixpos, [m for (task, _), m in measured.items() if task == "turntable33"], found
        )
        rates_45 = np.array(
            [np.linalg.norm(calibration_33.apply(measured[("turntable45", run)].spin_mean)) for run in run_numbers]
        )
        per_run = np.array([m.sensitivity for m in measured.values()])
        truth = true_z_gyro_sensitivity(sixpos)
        scales[device] = TurntableScale(
            unit=unit,
            per_run_error=per_run / truth - 1.0,
            scale_error=calibration_33.sensitivity[2] / truth - 1.0,
            rates_45=rates_45,
            nominal_45=measured[("turntable45", 1)].rate_radps,
            units=found.gyr_units,
            sensitivity=calibration_33.sensitivity[2],
        )
    return scales


def turntable_scale_text(scales: Mapping[str, TurntableScale]) -> str:
    """The sensitivity errors of :func:`turntable_scales` and the calibrated 45 rpm rates beside the paper's."""
    lines = ["eq. 25 on z, against the twin's true sensitivity:   per run (10 runs)           from the 33 1/3 rpm runs"]
    for device, scale in scales.items():
        errors = 100 * scale.per_run_error
        lines.append(
            f"{device:8s} sensitivity {scale.sensitivity:.4f} {scale.units} per rad/s; error per run "
            f"{errors.min():+.4f} .. {errors.max():+.4f} %;   calibrated {100 * scale.scale_error:+.4f} %"
        )
    lines += ["", "rates at 45 rpm after calibration (out of sample), 5 runs:"]
    for device, scale in scales.items():
        reference = paper_value("E2", "turntable_rate_45rpm", device)
        rates = scale.rates_45
        lines.append(
            f"{device:8s} {rates.mean():.3f} +- {rates.std(ddof=1):.3f} rad/s "
            f"({rates.mean() / scale.nominal_45 - 1:+.2%} of {scale.nominal_45:.3f}); "
            f"paper {reference.value:.2f} +- {reference.sd:.2f}"
        )
    return "\n".join(lines)


def turntable_scale_result_table(scales: Mapping[str, TurntableScale]) -> pd.DataFrame:
    """The E2 results to record: per device the calibrated 45 rpm rate (rad/s, the paper's metric) and the error
    of the calibrated scale (%); columns ``metric``, ``device``, ``value``, ``unit``, ``paper``, ``note``.
    """
    rows = []
    for device, scale in scales.items():
        rates = scale.rates_45
        rows.append(
            {
                "metric": "turntable_rate_45rpm",
                "device": device,
                "value": float(rates.mean()),
                "unit": "rad/s",
                "paper": "auto",
                "note": f"5 runs, SD {rates.std(ddof=1):.3f} rad/s; scale from the 33 1/3 rpm runs (out of sample), "
                "offset from the six-position recording; no once-per-revolution artefact modelled",
            }
        )
        rows.append(
            {
                "metric": "gyro_scale_error_turntable_axis",
                "device": device,
                "value": 100 * float(scale.scale_error),
                "unit": "%",
                "paper": None,
                "note": "eq. 25 on z from the 33 1/3 rpm runs against the twin's true sensitivity; bound 0.2 %",
            }
        )
    results = pd.DataFrame(rows, dtype=object)  # object: keeps None in ``paper``
    results["value"] = results["value"].astype(float)
    return results


def calibrated_turntable_rate_table(
    motion_dir: Path | str, subject: str, low_cost: Mapping[str, str], run_numbers: Sequence[int]
) -> pd.DataFrame:
    """Mean and SD over the 45 rpm runs of the spin rate (rad/s) of each unit (``device -> tracksys``) in a
    calibrated derivative's ``motion`` folder.
    """
    rows = []
    for device, unit in low_cost.items():
        rates = []
        for run in run_numbers:
            recording = read_motion(motion_dir, subject, "turntable45", unit, run)
            label, _ = ds.turntable_speed_of(recording)
            spin = ds.event_mask(recording, lambda t, label=label: t == label)
            rates.append(cal.mean_rate_radps(recording.vectors(unit, "gyr")[spin]))
        rows.append({"device": device, "mean_radps": np.mean(rates), "sd_radps": np.std(rates, ddof=1)})
    return pd.DataFrame(rows)


def calibrated_turntable_rate_text(table: pd.DataFrame) -> str:
    """One line per device of :func:`calibrated_turntable_rate_table`."""
    return "\n".join(
        f"{row.device:8s} data/calibrated, 45 rpm: {row.mean_radps:.3f} +- {row.sd_radps:.3f} rad/s"
        for row in table.itertuples(index=False)
    )


IMUCAL_FS_HZ = 102.4
"""Sample rate of the imucal example session (NilsPod)."""


def imucal_turn_angle_table(imucal_folder: Path | str) -> pd.DataFrame:
    """The integrated angle (deg) of each of the three 360 deg hand turns of the real imucal example session
    (columns :data:`limbkit.calibration.TURNS`): raw at the nominal deg/s, after the per-axis scale and after the
    Ferraris 3 x 3 calibration from the turns, and after gravity matching (which leaves the turns out).
    """
    imucal_folder = Path(imucal_folder)
    session = pd.read_csv(imucal_folder / "example_ferraris_session.csv")
    gyr = session[["gyr_x", "gyr_y", "gyr_z"]].to_numpy()
    acc = session[["acc_x", "acc_y", "acc_z"]].to_numpy()
    ranges = cal.ranges_from_section_list(imucal_folder / "example_ferraris_session_list.json")
    turns = cal.turn_segments(gyr, acc, IMUCAL_FS_HZ, ranges=ranges)
    raw_angles = {
        t: math.degrees(np.linalg.norm(gyr[slice(*ranges[t])].sum(axis=0) / IMUCAL_FS_HZ * math.pi / 180))
        for t in cal.TURNS
    }
    calibrated = {
        method: cal.calibrate_imu(
            gyr,
            acc,
            IMUCAL_FS_HZ,
            device_id="nilspod-example",
            method=method,
            ranges=ranges,
            acc_units="m/s^2",
            gyr_units="deg/s",
            date="2020-01-01",
        )
        for method in ("paper", "misalignment")
    }
    poses = cal.six_position_segments(gyr, acc, IMUCAL_FS_HZ, ranges=ranges)
    matched = gravity_matching_gyro(
        gyr,
        IMUCAL_FS_HZ,
        detect_static_quantised(gyr, acc, IMUCAL_FS_HZ),
        cal.ferraris_accel(poses, input_units="m/s^2"),
        bias=cal.gyro_offset(poses).offset,
        input_units="deg/s",
        initial_si_per_unit=math.pi / 180,
    )
    angles = {
        "raw (nominal deg/s)": raw_angles,
        "per-axis scale from the turns": calibrated["paper"].sensors["gyr"].residuals["turn_angle_deg"],
        "Ferraris 3 x 3 from the turns": calibrated["misalignment"].sensors["gyr"].residuals["turn_angle_deg"],
        "gravity matching (turns unused)": cal.turn_angle_residuals(matched, turns, IMUCAL_FS_HZ)["turn_angle_deg"],
    }
    return pd.DataFrame(
        [[values[t] for t in cal.TURNS] for values in angles.values()], index=list(angles), columns=list(cal.TURNS)
    )


def turn_angle_text(table: pd.DataFrame) -> str:
    """The fixed-width text of :func:`imucal_turn_angle_table`."""
    lines = ["integrated turn (deg)                    " + "".join(f"{t:>9s}" for t in table.columns)]
    for name, row in table.iterrows():
        lines.append(f"{name:40s}" + "".join(f"{v:9.2f}" for v in row.to_numpy()))
    return "\n".join(lines)
