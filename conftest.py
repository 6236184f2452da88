"""Settings for the whole test session: ``tests/`` and the notebooks that nbval executes.

A test run publishes nothing. Results that the code under test writes towards the repository's ``reports/``
land in a scratch folder of this session (see :func:`limbkit.reports.output_path`), which the notebook kernels
inherit with the rest of the environment; it is removed at the end. Stored inputs (the benchmark results that
notebooks 09 and 10 read) are still read from ``reports/results/``.
"""

import os
import shutil
import tempfile

from limbkit import reports

_SESSION = {}


def pytest_configure(config):
    names = (reports.SCRATCH_ENV_VAR, reports.PUBLISH_ENV_VAR, reports.REPORTS_ENV_VAR)
    _SESSION["environment"] = {name: os.environ.get(name) for name in names}
    _SESSION["scratch"] = tempfile.mkdtemp(prefix="limbkit-test-reports-")
    os.environ.pop(reports.PUBLISH_ENV_VAR, None)  # a test run inside `limbkit reproduce` still publishes nothing
    os.environ.pop(reports.REPORTS_ENV_VAR, None)  # results of the notebooks go to the scratch folder, not elsewhere
    os.environ[reports.SCRATCH_ENV_VAR] = _SESSION["scratch"]


def pytest_unconfigure(config):
    for name, value in _SESSION.pop("environment", {}).items():
        if value is None:
            os.environ.pop(name, None)
        else:
            os.environ[name] = value
    scratch = _SESSION.pop("scratch", None)
    if scratch:
        shutil.rmtree(scratch, ignore_errors=True)
