"""The MTx's on-board orientation in the twin: the XKF-3 filter model and its checks against the datasheet.

The filter itself is :mod:`limbkit.sim.mtx_filter` (its names are re-exported here); this module runs the MTx twin
through static poses and the moving protocols and compares the errors with the datasheet.

Sensitivity (:func:`sensitivity_table`, seeds 0-2): how the errors move with the [assumed] acceleration density
and warm-up, and with the magnetometer weight taken from the pre-XKF-3 manual. Static: the six
:data:`STATIC_POSES`, 30 s each at 50 Hz (E3's rate and duration), a new power-up each; dynamic: the ``rollsweep``
protocol (E4, mtx1) and the forearm MTx of ``elbowExtension`` (E6), after their initial rest. RMS (deg) of the
error rotation's components about G x, y (tilt, per axis) and G z (heading); ``tau_tilt`` from
:meth:`FilterParameters.tilt_time_constant_s`. Datasheet (MT0100P §4.2): static 0.5 / 1.0 deg, dynamic 2 deg
RMS::

                                                 tau_tilt          static       rollsweep  elbowExtension
                                                        s     tilt / head     tilt / head     tilt / head
    table: ND_d 0.15, warm-up 0 s, w 1                8.8     0.20 / 0.52     0.23 / 0.53     0.25 / 0.41
    acc_disturbance_density 0.05 m/s^2/√Hz            2.9     0.17 / 0.48     0.19 / 0.44     0.28 / 0.37
    acc_disturbance_density 0.5 m/s^2/√Hz            29.2     0.41 / 0.87     0.29 / 0.56     0.33 / 0.86
    warmup_s 30 s                                     8.8     0.20 / 0.60     0.20 / 0.46     0.20 / 0.35
    warmup_s 300 s                                    8.8     0.20 / 0.45     0.26 / 0.56     0.25 / 0.53
    mag_weight 0.5                                    8.8     0.20 / 0.53     0.23 / 0.53     0.24 / 0.41
    mag_weight 2                                      8.8     0.20 / 0.53     0.23 / 0.54     0.29 / 0.58
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from limbkit import frames
from limbkit.sim import arm, experiments, sensors
from limbkit.sim.motion import pose_quaternion, static_trajectory
from limbkit.sim.mtx_filter import (  # noqa: F401  (re-exported: the filter model's public names)
    MODEL_NAME,
    FilterParameters,
    initial_orientation,
    onboard_orientation,
    xkf_run,
)
from limbkit.sim.site import site_field

# ----------------------------------------------------------------------------------------------------------------
# Checks against the datasheet, and the sensitivity to the assumed parameters
# ----------------------------------------------------------------------------------------------------------------

STATIC_POSES = (("+z", "+x"), ("+z", "+y"), ("+x", "-z"), ("-y", "+x"), ("+y", "-x"), ("-z", "+x"))
"""Static orientations of the check (body axis up, body axis north), each held 30 s."""


def error_components_deg(q_out, q_true) -> np.ndarray:
    """The error rotation ``q_out * q_true^-1`` as a rotation vector in G (deg): x, y = roll/pitch (inclination)
    components, z = heading.
    """
    e = frames.quat_multiply(q_out, frames.quat_conjugate(q_true))
    return np.degrees(frames.as_rotation(e).as_rotvec())


def static_errors(seeds=(0, 1, 2), *, fs_hz: float = 50.0, pose_s: float = 30.0, parameters=None) -> np.ndarray:
    """Error components (deg, rows of ``x, y, z``) of the MTx twin held still in :data:`STATIC_POSES`.

    Each pose is a new power-up of one unit (seed, pose), held ``pose_s`` at ``fs_hz`` (E3's 50 Hz and 30 s); the
    filter's warm-up (at rest in the same pose) precedes it.
    """
    field = site_field()
    time_s = np.arange(int(round(pose_s * fs_hz))) / fs_hz
    out = []
    for seed in seeds:
        unit = sensors.draw_unit("mtx", sensors.random_stream(seed, "unit", "mtx-check"))
        for i, (up, north) in enumerate(STATIC_POSES):
            truth = sensors.sensor_truth(static_trajectory(time_s, pose_quaternion(up, north)), field)
            power_up = sensors.draw_power_up("mtx", sensors.random_stream(seed, "power-up", "mtx-check", i))
            noise = np.random.SeedSequence(seed, spawn_key=sensors.stream_key("noise", "mtx-check", i))
            output = sensors.simulate_device(
                "mtx",
                truth,
                fs_hz,
                unit,
                power_up,
                noise,
                tracked_point="mtx",
                options=sensors.SimulationOptions(mtx_onboard=parameters),
            )
            out.append(error_components_deg(output.arrays[("mtx", "ori")], truth.q_gs))
    return np.concatenate(out)


def dynamic_errors(seeds=(0, 1, 2), *, parameters=None) -> dict[str, np.ndarray]:
    """Error components (deg) of the MTx twin in motion: the E4 roll sweep (``rollsweep``, mtx1) and the forearm
    MTx of the E6 elbow task (``elbowExtension``, mtx1), each after its initial rest.
    """
    field = site_field()
    options = sensors.SimulationOptions(temperature_c=experiments.TEMPERATURE_C, mtx_onboard=parameters)
    out: dict[str, list] = {"rollsweep": [], "elbowExtension": []}
    protocol = experiments.protocol("rollsweep")
    plan = protocol.plan()
    mount = next(m for m in protocol.mounts if m.tracksys == "mtx1")
    elbow = arm.arm_protocol("elbowExtension")
    for seed in seeds:
        recording = experiments.simulate_device_recording(protocol, mount, plan, field, seed, options)
        truth = experiments.simulate_truth_recording(protocol, plan, field, seed)
        q_true = experiments.device_truth(truth, "mtx1")["q_gs"]
        moving = recording.time >= 2.0 * experiments.REST_S
        out["rollsweep"].append(error_components_deg(recording.vectors("mtx1", "ori"), q_true)[moving])
        session = arm.simulate_arm_session(elbow, seed, field=field, options=options)
        device = arm.device_truth(session.recordings["truth"], "mtx1")
        n = len(device["q_gs"])
        errors = error_components_deg(session.recordings["mtx1"].vectors("mtx1", "ori")[:n], device["q_gs"])
        out["elbowExtension"].append(errors[device["time_true_s"] >= arm.REST_S])
    return {k: np.concatenate(v) for k, v in out.items()}


def rms_deg(errors: np.ndarray) -> tuple[float, float, float]:
    """(inclination per axis, heading, total) RMS (deg) of error components (rows x, y, z)."""
    errors = np.asarray(errors, dtype=float)
    tilt = float(np.sqrt(np.mean(errors[:, :2] ** 2)))
    heading = float(np.sqrt(np.mean(errors[:, 2] ** 2)))
    total = float(np.sqrt(np.mean(np.sum(errors**2, axis=1))))
    return tilt, heading, total


def sensitivity_table(changes=None, seeds=(0, 1, 2)) -> str:
    """How the static and dynamic errors move with the assumed parameters (a text table).

    Parameters
    ----------
    changes : sequence of (label, dict), optional
        Parameter replacements to try (fields of :class:`FilterParameters`); by default the table's values and
        the assumed acceleration density and warm-up at a few values each.
    seeds : sequence of int
    """
    base = sensors.onboard_filter_parameters()
    if changes is None:
        changes = [
            (
                f"table: ND_d {base.acc_disturbance_density_mps2:g}, warm-up {base.warmup_s:g} s, w "
                f"{base.mag_weight:g}",
                {},
            )
        ]
        changes += [
            (f"acc_disturbance_density {v:g} m/s^2/√Hz", {"acc_disturbance_density_mps2": v})
            for v in (0.05, 0.5)
            if v != base.acc_disturbance_density_mps2
        ]
        changes += [(f"warmup_s {v:g} s", {"warmup_s": v}) for v in (30.0, 300.0) if v != base.warmup_s]
        changes += [(f"mag_weight {v:g}", {"mag_weight": v}) for v in (0.5, 2.0) if v != base.mag_weight]
    lines = [
        f"{'':44s}{'tau_tilt':>9s}{'static':>16s}{'rollsweep':>16s}{'elbowExtension':>16s}",
        f"{'':44s}{'s':>9s}" + f"{'tilt / head':>16s}" * 3,
    ]
    for label, change in changes:
        parameters = replace(base, **change)
        static = rms_deg(static_errors(seeds, parameters=parameters))
        dynamic = dynamic_errors(seeds, parameters=parameters)
        cells = [static] + [rms_deg(dynamic[k]) for k in ("rollsweep", "elbowExtension")]
        lines.append(
            f"{label:44s}{parameters.tilt_time_constant_s():9.1f}" + "".join(f"{c[0]:9.2f} /{c[1]:5.2f}" for c in cells)
        )
    return "\n".join(lines)
