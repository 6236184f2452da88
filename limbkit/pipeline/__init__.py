"""From recordings to joint angles, repetitions and reports: ``limbkit process`` and its Python form.

>>> from limbkit.pipeline import process                                             # doctest: +SKIP
>>> report = process("data/raw", "data/processed",
...                  placements={"psmove1": "upperarm", "psmove2": "forearm"})      # doctest: +SKIP
>>> print(report.format())                                                          # doctest: +SKIP

The pipeline orchestrates; the algorithms stay in their modules (calibration, orientation, placement, sync,
kinematics, tasks, smoothness). Modules:

* :mod:`.session`: one session in memory, from calibrated recordings to arms with joint angles and repetitions;
* :mod:`.quality`: the quality flags of a recording (gaps, saturation, magnetic disturbance, calibration age);
* :mod:`.derivative`: a processed session as BIDS-motion recordings (JNTANG, ORNT);
* :mod:`.run`: the dataset: calibration when raw, sessions over a process pool or a Dask cluster, reruns of only
  what changed, the HTML reports (:mod:`limbkit.session_report`).
"""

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
]
