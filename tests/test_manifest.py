"""Manifests: sizes and SHA-256 of a folder's files, and the differences a regenerated folder can show."""

import hashlib
import json

import numpy as np
import pytest

from limbkit import manifest


def make_tree(root):
    (root / "sub").mkdir(parents=True)
    (root / "a.txt").write_bytes(b"abc")
    (root / "sub" / "b.tsv").write_bytes(b"1\t2\n")


def test_sha256_matches_hashlib_on_known_input(tmp_path):
    make_tree(tmp_path)
    # SHA-256 of "abc" is the FIPS 180-2 test vector.
    assert manifest.sha256_file(tmp_path / "a.txt") == (
        "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
    )
    assert manifest.sha256_file(tmp_path / "sub" / "b.tsv") == hashlib.sha256(b"1\t2\n").hexdigest()


def test_round_trip_and_identical_tree(tmp_path):
    make_tree(tmp_path / "d")
    entries = manifest.build_manifest(tmp_path / "d")
    assert [e.path for e in entries] == ["a.txt", "sub/b.tsv"]
    assert [e.size for e in entries] == [3, 4]
    path = manifest.write_manifest(entries, tmp_path / "m.tsv")
    assert manifest.read_manifest(path) == entries
    assert manifest.compare_manifest(tmp_path / "d", entries) == []


def test_compare_reports_missing_extra_and_changed(tmp_path):
    make_tree(tmp_path)
    entries = manifest.build_manifest(tmp_path)
    (tmp_path / "a.txt").write_bytes(b"abd")
    (tmp_path / "sub" / "b.tsv").unlink()
    (tmp_path / "new.json").write_text("{}")
    problems = manifest.compare_manifest(tmp_path, entries)
    assert "missing: sub/b.tsv" in problems
    assert "not in the manifest: new.json" in problems
    assert any(p.startswith("differs: a.txt") for p in problems)


def test_malformed_manifest_names_file_and_line(tmp_path):
    path = tmp_path / "m.tsv"
    path.write_text("path\tsize\tsha256\na.txt\tthree\tabc\n")
    with pytest.raises(ValueError, match=r"m\.tsv: line 2"):
        manifest.read_manifest(path)
    path.write_text("file\tbytes\n")
    with pytest.raises(ValueError, match=r"m\.tsv: line 1"):
        manifest.read_manifest(path)


def test_excluded_bookkeeping_files_are_neither_listed_nor_compared(tmp_path):
    make_tree(tmp_path)
    (tmp_path / ".state.json").write_text("{}")
    entries = manifest.build_manifest(tmp_path, exclude=frozenset({".state.json"}))
    assert [e.path for e in entries] == ["a.txt", "sub/b.tsv"]
    (tmp_path / ".state.json").write_text('{"changed": true}')
    assert manifest.compare_manifest(tmp_path, entries, exclude=frozenset({".state.json"})) == []
    assert manifest.compare_manifest(tmp_path, entries) == ["not in the manifest: .state.json"]


MOTION = "sub-01/motion/sub-01_task-x_tracksys-y_motion.tsv"


def write_motion(root, values, counts):
    path = root / MOTION
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = [f"{t / 100!r}\t{float(v)!r}\t{int(c)}\tn/a" for t, (v, c) in enumerate(zip(values, counts, strict=True))]
    path.write_text("\n".join(rows) + "\n")
    return path


def write_sidecar(root, value):
    path = root / "sub-01" / "motion" / "sidecar.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps({"SamplingFrequency": 100, "normalised_by_ut": value, "version": "0.1.0"}))


@pytest.fixture
def dataset(tmp_path):
    rng = np.random.default_rng(1)
    values = rng.normal(0.0, 9.81, 3000)
    root = tmp_path / "ref"
    write_motion(root, values, np.arange(3000) % 65536)
    write_sidecar(root, 48.68509847910806)
    return root, values, manifest.build_manifest(root)


def test_last_digit_differences_are_the_same_dataset_and_keep_the_first_file(dataset, tmp_path):
    root, values, entries = dataset
    other = tmp_path / "other"
    # Another processor: ~1 ulp on every value, one value's sign of zero, the sidecar's last digit.
    write_motion(other, np.nextafter(values, np.inf), np.arange(3000) % 65536)
    write_sidecar(other, 48.68509847910807)
    assert (other / MOTION).read_bytes() != (root / MOTION).read_bytes()
    assert manifest.compare_manifest(other, entries) == []
    before = (root / "sub-01" / "motion" / "sidecar.json").read_bytes()
    assert manifest.install_tree(other, root) == []
    assert (root / "sub-01" / "motion" / "sidecar.json").read_bytes() == before


@pytest.mark.parametrize(
    "change, phrase",
    [
        (lambda v, c: (v + 1e-6, c), "column 2"),  # a uniform shift beyond the tolerance
        (lambda v, c: (np.where(np.arange(v.size) == 7, v * 1.01, v), c), "column 2"),  # one sample, 1 %
        (lambda v, c: (v, np.where(np.arange(c.size) == 5, c + 1, c)), "text other than float values"),  # a count
        (lambda v, c: (v[::-1].copy(), c), "weighted sum"),  # the same values, reordered
    ],
)
def test_a_real_change_is_reported(dataset, tmp_path, change, phrase):
    root, values, entries = dataset
    other = tmp_path / "other"
    write_motion(other, *change(values, np.arange(3000) % 65536))
    write_sidecar(other, 48.68509847910806)
    problems = manifest.compare_manifest(other, entries)
    assert len(problems) == 1 and problems[0].startswith(f"differs: {MOTION}") and phrase in problems[0], problems


def test_a_sidecar_value_beyond_the_tolerance_is_reported_and_installed(dataset, tmp_path):
    root, values, entries = dataset
    other = tmp_path / "other"
    write_motion(other, values, np.arange(3000) % 65536)
    write_sidecar(other, 48.685)
    problems = manifest.compare_manifest(other, entries)
    assert problems == ["differs: sub-01/motion/sidecar.json (float value 1 is 48.685 instead of 48.68509847910806)"]
    assert manifest.install_tree(other, root) == ["sub-01/motion/sidecar.json"]
    assert json.loads((root / "sub-01" / "motion" / "sidecar.json").read_text())["normalised_by_ut"] == 48.685


def test_version_strings_and_integers_are_text_not_floats(tmp_path):
    (tmp_path / "a.json").write_text('{"version": "0.1.0", "n": 3, "x": 1e-05, "run": "run-1.5x"}')
    fingerprint = manifest.fingerprint_file(tmp_path / "a.json")
    assert fingerprint["floats"] == [1e-05]


def test_fingerprint_weights_do_not_depend_on_the_machine():
    # Integer hashing only: these are exact binary fractions, so the same on every processor.
    first, signed_a, signed_b = manifest._weights(4)
    assert np.all((first >= 1.0) & (first < 2.0))
    assert np.array_equal(np.abs(signed_a), first) and np.array_equal(np.abs(signed_b), first)
    assert np.all(first * float(1 << 24) == np.round(first * float(1 << 24)))


def test_a_literal_beyond_float_range_is_compared_as_text(tmp_path):
    (tmp_path / "a.txt").write_text("x 1e999 y 2.5\n")
    (tmp_path / "b.txt").write_text("x 1e998 y 2.5\n")
    assert manifest.fingerprint_file(tmp_path / "a.txt")["floats"] == [2.5]
    assert not manifest.files_agree(tmp_path / "a.txt", tmp_path / "b.txt")
