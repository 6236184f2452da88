"""limbkit: low-cost inertial sensors turned into validated upper-limb measurements.

The verbs of the pipeline, from a recording to a report (each is a plain function of arrays or Recordings; the
module it lives in says more)::

    import limbkit

    session = limbkit.read_session("data/calibrated", "bench", "abductionHealthy", run=1)
    q_upper = limbkit.estimate_orientation(session.recordings["psmove1"])   # R_GS, scalar-first quaternions
    q_t_upper = ...                                  # aligned to the segment: limbkit.TwoSegmentArm (README)
    elevation = limbkit.shoulder_angles(q_t_upper).elevation_rad

    limbkit.process("data/recorded", "data/processed")   # all of it, for every session, with reports

=========================  ==========================================================================
recordings and sessions    Recording, Session, read_recording, write_recording, read_session,
                           write_session, list_sessions, validate_dataset
calibration                calibrate_dataset, calibrate_device, apply_calibration, Calibration
orientation                ESTIMATORS, estimate_orientation
sensors on segments        Placement, parse_placement, placement_of, reference_pose_alignment,
                           TwoSegmentArm, segment_orientations
joint angles               shoulder_angles, elbow_angles (ISB), joint_angles (by joint name), hinge_angle
joints, no magnetometer    estimate_hinge_axis, hinge_heading_offset, hinge_joint_from_imus, ZeroPose
repetitions and tasks      segment_repetitions, range_of_motion, segment_transfers, baseline_wander
smoothness                 sparc, log_dimensionless_jerk
test-retest                dtw_pearson, icc, bland_altman
the whole pipeline         process (``limbkit process``), the HTML session report included
=========================  ==========================================================================

Importing the package is cheap on purpose: a name loads its module (pandas, scipy, matplotlib ...) only when
it is first used.
"""

from __future__ import annotations

import importlib

from limbkit._version import __version__ as __version__  # re-exported: the package version

_EXPORTS = {
    # Recordings and sessions (the one data model, BIDS-motion on disk).
    "Recording": "limbkit.recording",
    "Session": "limbkit.recording",
    "read_recording": "limbkit.recording",
    "write_recording": "limbkit.recording",
    "read_session": "limbkit.recording",
    "write_session": "limbkit.recording",
    "list_sessions": "limbkit.recording",
    "validate_dataset": "limbkit.recording",
    # Calibration: compute one per device, apply it to its raw recordings.
    "calibrate_dataset": "limbkit.pipeline.calibrate",
    "calibrate_device": ("limbkit.calibration.unit", "calibrate_unit"),
    "apply_calibration": "limbkit.calibration.unit",
    "Calibration": "limbkit.calibration.model",
    # Orientation.
    "ESTIMATORS": "limbkit.orientation",
    "estimate_orientation": "limbkit.pipeline",
    # Sensors on segments.
    "Placement": "limbkit.placement",
    "parse_placement": "limbkit.placement",
    "placement_of": "limbkit.placement",
    "reference_pose_alignment": "limbkit.kinematics",
    "TwoSegmentArm": "limbkit.kinematics",
    "segment_orientations": "limbkit.kinematics",
    # Joint angles.
    "shoulder_angles": "limbkit.kinematics",
    "elbow_angles": "limbkit.kinematics",
    "joint_angles": "limbkit.kinematics",
    "hinge_angle": "limbkit.kinematics",
    # A joint from two 6D IMUs: the axis from the data, the relative heading from the joint's constraint.
    "estimate_hinge_axis": "limbkit.kinematics",
    "hinge_heading_offset": "limbkit.kinematics",
    "hinge_joint_from_imus": "limbkit.pipeline.joints",
    "ZeroPose": "limbkit.pipeline.joints",
    # Repetitions, range of motion, task measures.
    "segment_repetitions": "limbkit.tasks",
    "range_of_motion": "limbkit.kinematics",
    "segment_transfers": "limbkit.tasks",
    "baseline_wander": "limbkit.tasks",
    # Smoothness and test-retest.
    "sparc": "limbkit.smoothness",
    "log_dimensionless_jerk": "limbkit.smoothness",
    "dtw_pearson": "limbkit.reliability",
    "icc": "limbkit.reliability",
    "bland_altman": "limbkit.reliability",
    # The whole pipeline, with its report.
    "process": "limbkit.pipeline",
}
"""Public name -> module (or (module, name in it)); loaded on first use."""

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    target = _EXPORTS.get(name)
    if target is None:
        raise AttributeError(f"module 'limbkit' has no attribute {name!r}")
    module_name, attribute = target if isinstance(target, tuple) else (target, name)
    value = getattr(importlib.import_module(module_name), attribute)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
