"""Anyone's copy of a public dataset: an explicit folder or ``$LIMBKIT_DATA`` holding other subjects or recordings
in the registered layout is used and checked, never swapped for another copy; the WISE loaders skip what is not
a subject or trial and say so; notebooks 05 and 08 run on such a folder (built here from the shared subjects)."""

import shutil
import warnings
from pathlib import Path

import pytest

from limbkit import datasets, tasks

NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"


def _copy_subject(
    source_root: Path, subject: str, dest_root: Path, new_id: str | None = None, drop: tuple[str, ...] = ()
) -> Path:
    """Copy one WISE subject folder, renamed to ``new_id`` (folder and file-name prefixes), without the trials
    of the exercises in ``drop``."""
    new_id = new_id or subject
    target = dest_root / new_id
    target.mkdir(parents=True)
    for file in sorted((source_root / subject).iterdir()):
        if file.stem.rsplit("_", 1)[-1] in drop and "_WISE+KINECT_testing_" in file.name:
            continue
        name = new_id + file.name[len(subject) :] if file.name.startswith(subject) else file.name
        shutil.copyfile(file, target / name)
    return target


def build_user_wise_copy(dest: Path) -> Path:
    """A WISE folder as a user might hold it: one registered subject as published (312), two other subjects (copies
    of 2064 and 3154 under new ids, 11111 without its ``ref`` trial although its table lists it), the upstream
    ``data_old`` folder (a non-subject folder with a trial in it), an offset recording and stray files."""
    shared = datasets.pytest_skip_if_missing("wise")
    root = dest / "wise"
    root.mkdir(parents=True)
    shutil.copyfile(shared / "LICENSE", root / "LICENSE")
    _copy_subject(shared, "312", root)
    _copy_subject(shared, "2064", root, "11111", drop=("ref",))
    _copy_subject(shared, "3154", root, "22222")
    old = root / "data_old"
    old.mkdir()
    trial = next((shared / "2064").glob("*_lbd.txt"))
    shutil.copyfile(trial, old / trial.name)
    shutil.copyfile(trial, old / "2410_WISE+KINECT_testing_06-25-2019 19-02_lbd.txt")
    offset = root / "22222" / "22222_WISE+KINECT_offset_07-23-2019 11-20.txt"
    offset.write_text(",".join(datasets.WISE_HEADER) + "\n")
    (root / "22222" / "notes.csv").write_text("subject,comment\n22222,copy of 3154\n")
    (root / "my-notes.txt").write_text("my WISE folder\n")
    return root


@pytest.fixture(scope="module")
def user_wise(tmp_path_factory):
    return build_user_wise_copy(tmp_path_factory.mktemp("user"))


# --- resolve: explicit folder, $LIMBKIT_DATA, no silent fallback -------------------------------------------------


def test_an_explicit_folder_with_other_subjects_is_used_checked_and_labelled(user_wise):
    with pytest.warns(datasets.DatasetCopyWarning, match="NOT the registered copy"):
        assert datasets.resolve("wise", user_wise) == user_wise
    copy = datasets.resolve_copy("wise", user_wise, warn=False)
    assert copy.source == "explicit path" and not copy.is_registered_copy and not copy.complete
    # The registered subject's files (and the licence) are present and were checked against the registry.
    registered_312 = {f.path for f in datasets.DATASETS["wise"].files if f.path.startswith("312/")}
    assert registered_312 <= set(copy.checked) and "LICENSE" in copy.checked
    assert not any(p.startswith(("11111/", "22222/", "data_old/")) for p in copy.checked)
    assert any(p.startswith("11111/") for p in copy.unregistered)
    assert any(p.startswith("data_old/") for p in copy.unregistered)
    note = copy.note()
    assert str(user_wise) in note and "not limbkit's published numbers" in note


def test_an_altered_registered_file_is_an_error_naming_it(tmp_path):
    shared = datasets.pytest_skip_if_missing("wise")
    root = tmp_path / "wise"
    _copy_subject(shared, "312", root)
    table = root / "312" / "312_true.txt"
    text = table.read_text()
    table.write_text(text.replace(text.split(",")[2], "1" + text.split(",")[2], 1))
    with pytest.raises(datasets.DatasetCopyError, match=r"312/312_true\.txt"):
        datasets.resolve("wise", root)


def test_a_folder_without_the_layout_is_an_error_naming_the_layout(tmp_path):
    folder = tmp_path / "not-wise"
    folder.mkdir()
    (folder / "data.csv").write_text("a,b\n1,2\n")
    with pytest.raises(
        datasets.DatasetNotFound, match=r"holds none of the wise files.*<subject>_WISE\+KINECT_testing_"
    ):
        datasets.resolve("wise", folder)
    with pytest.raises(datasets.DatasetNotFound, match="does not exist"):
        datasets.resolve("wise", tmp_path / "typo")


def test_limbkit_data_with_other_subjects_is_what_is_used(user_wise, monkeypatch):
    monkeypatch.setenv(datasets.DATA_ENV_VAR, str(user_wise.parent))
    with pytest.warns(datasets.DatasetCopyWarning):
        copy = datasets.resolve_copy("wise")
    assert copy.path == user_wise and copy.source == f"${datasets.DATA_ENV_VAR}/wise"


def test_limbkit_data_without_the_dataset_says_so_naming_both_folders(tmp_path, monkeypatch):
    shared = datasets.pytest_skip_if_missing("wise")
    monkeypatch.setenv(datasets.DATA_ENV_VAR, str(tmp_path))
    with pytest.warns(datasets.DatasetFallbackWarning) as record:
        used = datasets.resolve("wise")
    message = str(record[0].message)
    assert str(tmp_path / "wise") in message and str(used) in message
    assert used == shared


@pytest.mark.parametrize("name", sorted(datasets.DATASETS))
def test_every_registered_dataset_accepts_a_partial_copy_in_its_layout(name, tmp_path):
    # One registered data file (not the licence) copied alone: accepted, checked, labelled as not the registered copy.
    shared = datasets.pytest_skip_if_missing(name)
    info = datasets.DATASETS[name]
    entry = next(f for f in info.files if any(Path(f.path).match(p) for p in info.layout))
    target = tmp_path / name / entry.path
    target.parent.mkdir(parents=True)
    shutil.copyfile(shared / entry.path, target)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        copy = datasets.resolve_copy(name, tmp_path / name)
    assert copy.checked == (entry.path,) and len(copy.absent) == len(info.files) - 1
    assert any(issubclass(w.category, datasets.DatasetCopyWarning) for w in caught)


# --- the WISE loaders on such a folder ---------------------------------------------------------------------------


def test_wise_trials_skip_non_subject_folders_and_stray_files_with_the_reason(user_wise):
    with pytest.warns(datasets.DatasetCopyWarning, match="data_old"):
        trials = datasets.wise_trials(user_wise)
    assert set(trials["subject"]) == {"312", "11111", "22222"}
    assert all(s.isdigit() for s in trials["subject"])
    assert not ((trials["subject"] == "11111") & (trials["exercise"] == "ref")).any()
    skipped = dict(trials.attrs["skipped"])
    assert "not a subject folder" in skipped["data_old/"]
    assert "offset recording" in skipped["22222/22222_WISE+KINECT_offset_07-23-2019 11-20.txt"]
    assert "22222/notes.csv" in skipped and "my-notes.txt" in skipped
    assert len(trials) == 10 + 9 + 10


def test_peak_table_rows_without_a_trial_are_named_and_left_out(user_wise):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", datasets.DatasetCopyWarning)
        trials = datasets.wise_trials(user_wise)
    with pytest.warns(datasets.DatasetCopyWarning, match=r"11111/11111_true\.txt: ref \(\d+ rows\): no trial file"):
        tables = datasets.wise_peak_tables(user_wise, trials)
    assert set(tables) == {"312", "11111", "22222"}
    assert "ref" not in set(tables["11111"]["exercise"]) and "ref" in set(tables["312"]["exercise"])
    # The copies are the shared subjects: their peaks are reproduced like the originals'.
    samples, _ = datasets.load_wise_trial(
        trials.loc[(trials.subject == "22222") & (trials.exercise == "lbd"), "path"].iloc[0]
    )
    result = tasks.wise_repetition_peaks(
        samples.index.to_numpy(),
        samples["kinect_left_shoulder_abduction"].to_numpy(),
        samples["imu_left_shoulder_abduction"].to_numpy(),
        joint="shoulder_abduction",
    )
    rows = tables["22222"][tables["22222"]["exercise"] == "lbd"]
    j = rows["repetition"].to_numpy() - 1
    assert result.kinect_peak_deg[j] == pytest.approx(rows["kinect_peak_deg"].to_numpy(), abs=1e-3)


# --- notebooks 05 and 08 on the folder (papermill, the limbkit kernel) -------------------------------------------


def _run_notebook(name: str, out: Path, **parameters):
    papermill = pytest.importorskip("papermill")
    return papermill.execute_notebook(
        str(NOTEBOOKS / name),
        str(out),
        parameters=parameters,
        kernel_name="limbkit",
        cwd=str(NOTEBOOKS),
        progress_bar=False,
    )


def _text(notebook) -> str:
    chunks = []
    for cell in notebook["cells"]:
        for output in cell.get("outputs", []):
            chunks.append(
                output.get("text", "") if isinstance(output.get("text", ""), str) else "".join(output["text"])
            )
    return "\n".join(chunks)


@pytest.mark.slow
def test_notebook_05_runs_on_a_folder_with_other_subjects(user_wise, tmp_path):
    text = _text(_run_notebook("05_range_of_motion.ipynb", tmp_path / "05.ipynb", WISE=str(user_wise)))
    assert "NOT the registered copy" in text and "data_old/" in text
    assert "11111/11111_true.txt: ref" in text
    # 312 as published, 11111 (2064 without ref) and 22222 (3154): tabulated repetitions found by limbkit.
    assert "found by limbkit's segmentation:" in text


@pytest.mark.slow
def test_notebook_08_runs_on_a_folder_with_other_subjects(user_wise, tmp_path):
    text = _text(_run_notebook("08_test_retest.ipynb", tmp_path / "08.ipynb", WISE=str(user_wise)))
    assert "data_old/" in text
    assert "6 pairs of elbow trials (3 subjects)" in text
