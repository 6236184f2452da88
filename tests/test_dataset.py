"""data/raw is exactly what `limbkit simulate --out data/raw` writes, and it is a valid BIDS dataset."""

import shutil
from pathlib import Path

import pytest

from limbkit import manifest
from limbkit.cli import main as cli_main

REPO = Path(__file__).resolve().parents[1]
RAW = REPO / "data" / "raw"
MANIFEST = REPO / "data" / "raw.manifest.tsv"


@pytest.fixture(scope="module")
def regenerated(simulated_dataset):
    return simulated_dataset[0]


@pytest.mark.slow
def test_regenerated_dataset_equals_the_manifest(regenerated):
    assert manifest.compare_manifest(regenerated, manifest.read_manifest(MANIFEST)) == []


@pytest.mark.slow
def test_committed_sidecars_equal_the_regenerated_ones(regenerated):
    # The sidecars are committed; the bulk motion.tsv files are regenerated. Both must match the simulator: byte
    # for byte on the machine that wrote them, by value (limbkit.manifest's tolerance) on any other.
    committed = [p for p in RAW.rglob("*") if p.is_file() and not p.name.endswith("_motion.tsv")]
    assert committed, "no committed sidecars under data/raw"
    for path in committed:
        relative = path.relative_to(RAW).as_posix()
        assert manifest.files_agree(path, regenerated / relative, relative), (
            f"{path.relative_to(REPO)} differs from the simulator's output"
        )


@pytest.mark.slow
def test_simulate_if_needed_repairs_a_damaged_copy(regenerated, tmp_path):
    copy = tmp_path / "raw"
    shutil.copytree(regenerated, copy)
    victim = next(copy.rglob("*_motion.tsv"))
    victim.write_text("damaged\n")
    args = ["simulate", "--out", str(copy), "--manifest", str(MANIFEST), "--if-needed", "--quiet"]
    assert cli_main(args) == 0
    assert manifest.compare_manifest(copy, manifest.read_manifest(MANIFEST)) == []


def test_simulate_refuses_to_overwrite_a_folder_that_is_not_a_dataset(tmp_path, capsys):
    (tmp_path / "notes.txt").write_text("mine")
    assert cli_main(["simulate", "--out", str(tmp_path), "--quiet"]) == 2
    assert "refusing to overwrite" in capsys.readouterr().err
    assert (tmp_path / "notes.txt").read_text() == "mine"


@pytest.mark.slow
def test_data_raw_validates_with_zero_bids_errors():
    from limbkit.recording import validate_dataset

    if manifest.compare_manifest(RAW, manifest.read_manifest(MANIFEST)) != []:
        pytest.fail("data/raw does not match its manifest: run `make data` first")
    report = validate_dataset(RAW)
    assert report.errors == [], report.format()
