"""Which folders of a tyrex copy are benchmark recordings: the loadable ones are listed, the others named with why."""

import logging

import pytest

from limbkit import benchmark, datasets

SENSOR_FILES = ("accelerometer.txt", "gyroscope-calibrated.txt", "gyroscope.txt", "magnetometer-calibrated.txt",
                "magnetometer.txt", "rotation-vector.txt", "record.properties")


def _layout(root, folders):
    """A tyrex-shaped tree of empty files: ``{relative folder: file names}``."""
    for folder, names in folders.items():
        (root / folder).mkdir(parents=True, exist_ok=True)
        for name in names:
            (root / folder / name).write_text("")
    return root


@pytest.fixture
def copy(tmp_path):
    return _layout(tmp_path / "tyrex", {
        "android/Anna_Nexus5_NoDist_AR": (*SENSOR_FILES, "timeAlignment.txt"),
        "android/Bert_Nexus5_Dist_AR": (*SENSOR_FILES, "timeAlignment.txt"),  # no Qualisys export
        "android/calib_acc_Nexus5_d1": SENSOR_FILES,  # calibration session: no time alignment, no export
        "android/Carl_Nexus5_NoDist_AR": [f for f in (*SENSOR_FILES, "timeAlignment.txt")
                                          if f != "rotation-vector.txt"],
        "ios/Anna_iPhone4S_NoDist_AR": ("accelerometer.txt", "attitude.txt", "gyroscope.txt", "timeAlignment.txt"),
        "qualisys": ("Anna_Nexus5_NoDist_AR.mat", "Carl_Nexus5_NoDist_AR.mat", "Anna_iPhone4S_NoDist_AR.mat"),
    })


def test_only_loadable_recordings_are_listed_and_the_rest_is_named_with_the_reason(copy, caplog):
    notes = []
    with caplog.at_level(logging.INFO, logger="limbkit.datasets"):
        listed = datasets.tyrex_recordings(copy, log=notes.append)
    assert [p.name for p in listed] == ["Anna_Nexus5_NoDist_AR"]
    skipped = dict(datasets.tyrex_survey(copy).skipped)
    assert list(skipped) == ["android/Bert_Nexus5_Dist_AR", "android/Carl_Nexus5_NoDist_AR",
                             "android/calib_acc_Nexus5_d1", "ios/Anna_iPhone4S_NoDist_AR"]
    assert "no Qualisys export qualisys/Bert_Nexus5_Dist_AR.mat" in skipped["android/Bert_Nexus5_Dist_AR"]
    assert skipped["android/Carl_Nexus5_NoDist_AR"] == "no rotation-vector.txt"
    assert "calibration session" in skipped["android/calib_acc_Nexus5_d1"]
    assert "timeAlignment.txt" in skipped["android/calib_acc_Nexus5_d1"]
    assert "iOS" in skipped["ios/Anna_iPhone4S_NoDist_AR"]
    assert len(notes) == 1 and all(folder in notes[0] for folder in skipped)
    assert notes[0] in caplog.text


def test_nothing_skipped_says_nothing(tmp_path):
    root = _layout(tmp_path / "tyrex", {"android/Anna_Nexus5_NoDist_AR": (*SENSOR_FILES, "timeAlignment.txt"),
                                        "qualisys": ("Anna_Nexus5_NoDist_AR.mat",)})
    notes = []
    assert [p.name for p in datasets.tyrex_recordings(root, log=notes.append)] == ["Anna_Nexus5_NoDist_AR"]
    assert notes == [] and datasets.tyrex_survey(root).note() == ""


def test_a_copy_without_android_folder_is_an_error(tmp_path):
    with pytest.raises(FileNotFoundError, match="no android/ sub-folder"):
        datasets.tyrex_recordings(tmp_path)


def test_the_benchmark_refuses_a_recording_it_cannot_load_and_says_why(copy):
    with pytest.raises(FileNotFoundError, match=r"calib_acc_Nexus5_d1 \(a sensor calibration session"):
        benchmark.run_tyrex_benchmark(copy, copy / "out", broad_tuned={}, recordings=["calib_acc_Nexus5_d1"],
                                      log=lambda text: None)
    with pytest.raises(FileNotFoundError, match=r"Guillaume_Nexus5_Dist_AR \(not in the copy\)"):
        benchmark.run_tyrex_benchmark(copy, copy / "out", broad_tuned={}, log=lambda text: None)


def test_the_registered_recordings_are_those_of_the_registry():
    registered = {f.path.split("/")[1] for f in datasets.DATASETS["tyrex"].files if f.path.startswith("android/")}
    assert datasets.TYREX_REGISTERED_RECORDINGS == tuple(sorted(registered))
    assert all(f"qualisys/{name}.mat" in {f.path for f in datasets.DATASETS["tyrex"].files}
               for name in registered)


def test_every_listed_recording_of_the_real_copy_loads():
    root = datasets.pytest_skip_if_missing("tyrex")
    survey = datasets.tyrex_survey(root)
    names = [p.name for p in survey.recordings]
    assert set(datasets.TYREX_REGISTERED_RECORDINGS) <= set(names)
    assert not any(name.startswith("calib_") for name in names)
    assert all(reason for _, reason in survey.skipped)
    for folder in survey.recordings:
        session = datasets.load_tyrex_recording(folder)
        assert set(session.recordings) == {"phone", "qualisys"}
