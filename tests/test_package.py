"""The package itself: a cheap import, and a command line that answers."""

import subprocess
import sys

import pytest

import limbkit

HEAVY = ("numpy", "pandas", "scipy", "matplotlib", "numba", "filterpy")


def test_import_limbkit_loads_no_heavy_module():
    code = f"import sys, limbkit; print(','.join(m for m in {HEAVY!r} if m in sys.modules))"
    loaded = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert loaded == "", f"import limbkit pulled in {loaded}"


def test_cli_help_lists_every_subcommand():
    out = subprocess.run(
        [sys.executable, "-m", "limbkit.cli", "--help"], capture_output=True, text=True, check=True
    ).stdout
    for command in ("simulate", "validate", "reproduce", "fetch-data", "record", "calibrate", "process"):
        assert command in out


def test_every_public_name_resolves_and_is_documented():
    missing = [name for name in limbkit.__all__ if getattr(limbkit, name, None) is None]
    assert not missing, f"limbkit exports names that do not resolve: {missing}"
    undocumented = [name for name in limbkit.__all__ if name not in limbkit.__doc__]
    assert not undocumented, f"limbkit's docstring does not list {undocumented}"


def test_an_unknown_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no attribute 'calibrat'"):
        _ = limbkit.calibrat
