"""From recordings to joint angles, repetitions and reports: ``limbkit process`` and its Python form.

>>> from limbkit.pipeline import process                                             # doctest: +SKIP
>>> report = process("data/raw", "data/processed",
...                  placements={"psmove1": "upperarm", "psmove2": "forearm"})      # doctest: +SKIP
>>> print(report.format())                                                          # doctest: +SKIP

The pipeline orchestrates; the algorithms stay in their modules (calibration, orientation, placement, sync,
kinematics, tasks, smoothness). Modules:

* :mod:`.calibrate`, :mod:`.raw_dataset`: ``limbkit calibrate``: the raw dataset's recordings grouped by device
  unit, each unit calibrated (or its factory calibration), applied, and written as a BIDS derivative;
* :mod:`.session`: one session in memory, from calibrated recordings to arms with joint angles and repetitions,
  by way of :mod:`.orientations` (each sensor's orientation), :mod:`.chains` (an arm on one time base, aligned,
  ISB angles) and :mod:`.repetitions` (repetitions and the wrist's transfers); :mod:`.errors`: ``SessionError``;
* :mod:`.quality`: the quality flags of a recording (gaps, saturation, magnetic disturbance, calibration age);
* :mod:`.derivative`: a processed session as BIDS-motion recordings (JNTANG, ORNT);
* :mod:`.report`: the offline HTML report of a processed session and its index;
* :mod:`.joints`: a hinge joint from two 6D IMUs (no magnetometer): orientation per sensor, the axis from the data,
  the relative heading from the hinge constraint, the angle from a zero pose of known angle; :mod:`.elbow`: the
  elbow as a 2-DoF joint (flexion, pronation) the same way, axes from a flexion and a pronation movement;
* :mod:`.run`: the dataset: calibration when raw, sessions over a process pool or a Dask cluster, reruns of only
  what changed, the HTML reports.
"""

from limbkit.pipeline.elbow import ElbowResult, ElbowZeroPose, elbow_from_imus
from limbkit.pipeline.joints import HingeJointResult, ZeroPose, hinge_joint_from_imus, six_d_orientation
from limbkit.pipeline.run import PipelineError, ProcessReport, process
from limbkit.pipeline.session import ANGLES, Chain, SessionError, SessionResult, estimate_orientation, process_session

__all__ = [
    "process",
    "ProcessReport",
    "PipelineError",
    "process_session",
    "estimate_orientation",
    "SessionResult",
    "SessionError",
    "Chain",
    "ANGLES",
    "hinge_joint_from_imus",
    "six_d_orientation",
    "ZeroPose",
    "HingeJointResult",
    "elbow_from_imus",
    "ElbowZeroPose",
    "ElbowResult",
]
