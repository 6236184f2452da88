"""Shared fixtures."""

import pytest

from limbkit.sim import experiments


@pytest.fixture(scope="session")
def simulated_dataset(tmp_path_factory):
    """The whole simulated dataset (seed 0), written once per test run into a temporary folder."""
    root = tmp_path_factory.mktemp("simulated") / "raw"
    files = experiments.simulate_dataset(root, seed=0, progress=False)
    return root, files
