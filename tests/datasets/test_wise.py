"""The WISE loader (column mapping, missing values, malformed rows) and limbkit's segmentation of the real WISE
recordings against the per-repetition peak tables published with them."""

import numpy as np
import pytest

from limbkit import datasets, tasks

HEADER = ",".join(datasets.WISE_HEADER)


def _row(time_s, values):
    return ",".join(f"{v:.2f}" for v in [time_s, *values])


# ---------------------------------------------------------------------------------------------------------------
# The loader on small files with known defects.
# ---------------------------------------------------------------------------------------------------------------


def test_rows_are_read_by_the_true_mapping_and_defects_reported(tmp_path):
    good = [float(i) for i in range(1, 17)]  # field f (1-based after time) holds the value f
    with_666 = list(good)
    with_666[4] = 666.0  # field 5: Kinect left shoulder rotation
    lines = [
        HEADER,
        _row(0.0, good),
        _row(0.25, with_666),
        "0.50,1.00,2.00,3.00",
        "",
        _row(0.75, good).replace("9.00", "n/a"),
        _row(1.0, good),
    ]
    path = tmp_path / "9999_WISE+KINECT_testing_01-01-2020 10-00_lbd.txt"
    path.write_text("\n".join(lines) + "\n")
    samples, report = datasets.load_wise_trial(path)

    assert samples.index.tolist() == [0.0, 0.25, 1.0]
    assert list(samples.columns) == list(datasets.WISE_COLUMNS[1:])
    # Not shifted: the right elbow IMU angle is the 16th field after time, the left elbow Kinect angle the 7th.
    assert samples["imu_right_elbow_flexion"].tolist() == [16.0, 16.0, 16.0]
    assert samples["kinect_left_elbow_flexion"].tolist() == [7.0, 7.0, 7.0]
    assert np.isnan(samples["kinect_left_shoulder_rotation"].iloc[1])
    assert report.missing_values["kinect_left_shoulder_rotation"] == 1 and report.n_missing == 1
    assert [(d.line, d.fields) for d in report.dropped] == [(4, 4), (5, 0), (6, 17)]
    assert "4 fields, expected 17" in report.dropped[0].reason
    assert "empty" in report.dropped[1].reason
    assert "field 10 (kinect_right_shoulder_flexion) is 'n/a'" in report.dropped[2].reason
    assert (report.lines_read, report.rows_loaded, report.header_fields, report.row_fields) == (6, 3, 19, 17)
    assert "line 4" in report.summary()


def test_a_row_with_the_headers_19_fields_is_read_by_the_header(tmp_path):
    fields = [float(i) for i in range(1, 19)]
    path = tmp_path / "trial.txt"
    path.write_text(HEADER + "\n" + _row(0.0, fields) + "\n")
    samples, report = datasets.load_wise_trial(path)
    assert samples["imu_left_forearm_pronation"].tolist() == [9.0]
    assert samples["kinect_right_shoulder_flexion"].tolist() == [10.0]
    assert samples["imu_right_forearm_pronation"].tolist() == [18.0]
    assert report.row_fields == 19


def test_time_going_backwards_is_noted(tmp_path):
    good = [1.0] * 16
    path = tmp_path / "trial.txt"
    path.write_text("\n".join([HEADER, _row(0.5, good), _row(0.25, good)]) + "\n")
    _, report = datasets.load_wise_trial(path)
    assert any("line 3" in note for note in report.notes)


def test_a_file_that_is_not_a_wise_trial_is_refused_at_line_1(tmp_path):
    path = tmp_path / "other.txt"
    path.write_text(HEADER.replace("IMU_LeftElbow_Pro.-Sup.", "Something") + "\n")
    with pytest.raises(ValueError, match=r"line 1: not a WISE trial header: field 10 is 'Something'"):
        datasets.load_wise_trial(path)
    with pytest.raises(FileNotFoundError, match="not found"):
        datasets.load_wise_trial(tmp_path / "missing.txt")


def test_peak_tables_in_both_formats(tmp_path):
    true_table = tmp_path / "9999_true.txt"
    true_table.write_text(
        "lef,P1,160.5,150.25,2.5\nlef,P2,158,149,-3\nlef,R1,7.5\nlef,RMSE signal: ,7.4,RMSE peaks: ,5.5\nrubbish\n"
    )
    peaks, report = datasets.load_wise_peaks(true_table)
    assert peaks["repetition"].tolist() == [1, 2]
    assert peaks["kinect_peak_deg"].tolist() == [160.5, 158.0]
    assert peaks["imu_peak_deg"].tolist() == [150.25, 149.0]
    assert peaks["kinect_trough_deg"].tolist() == [-2.5, 3.0]
    assert peaks["signal_rmse_deg"].tolist() == [7.4, 7.4]
    assert [(d.line, d.reason) for d in report.dropped] == [(5, "not a peak, segment or summary row")]
    plain = tmp_path / "9999.txt"
    plain.write_text("relb,1,142.6,120.5,9.0354\n")
    peaks, _ = datasets.load_wise_peaks(plain)
    assert peaks.iloc[0].to_dict() == {
        "exercise": "relb",
        "repetition": 1,
        "kinect_peak_deg": 142.6,
        "imu_peak_deg": 120.5,
        "kinect_trough_deg": pytest.approx(np.nan, nan_ok=True),
        "signal_rmse_deg": 9.0354,
    }


# ---------------------------------------------------------------------------------------------------------------
# The authors' start rule.
# ---------------------------------------------------------------------------------------------------------------


def test_the_trial_starts_after_the_first_sample_that_rounds_to_12_s():
    # 3.6 Hz from 0.1 s: samples at ..., 11.2111, 11.4889, 11.7667 (the first that rounds to 12), 12.0444, ...
    t = 0.1 + np.arange(240) / 3.6
    k = int(np.flatnonzero(np.round(t) == 12)[0])
    assert 11.5 <= t[k] < 12.5 and t[k - 1] < 11.5
    assert tasks.wise_start_index(t) == k + 1  # dropped up to and including it
    # The sample at 11.7667 s is dropped, 12.0444 s on are kept; with time stamps 0.3 s later the first sample
    # that rounds to 12 s is at 11.5111 s and the one at 11.7889 s, before 12 s, is kept (a repetition starting
    # there keeps its start, which a "from 12.0 s on" rule would cut).
    assert t[tasks.wise_start_index(t)] == pytest.approx(12.0444, abs=1e-4)
    assert (t + 0.3)[tasks.wise_start_index(t + 0.3)] == pytest.approx(11.7889, abs=1e-4)
    # MATLAB's round takes halves away from zero: 11.5 rounds to 12 (numpy's round-half-even would give 12 too,
    # but 12.5 rounds to 13, not to 12 as numpy's would).
    assert tasks.wise_start_index([11.0, 11.5, 11.8, 12.2]) == 2
    assert tasks.wise_start_index([11.0, 11.4, 12.5, 12.8]) == 2  # none rounds to 12: from 11.5 s on
    assert tasks.wise_start_index([1.0, 2.0]) == 2  # nothing reaches 11.5 s: nothing kept
    # By position, not a time mask: a later sample with an earlier stamp stays.
    assert tasks.wise_start_index([11.0, 11.9, 12.3, 11.7, 12.6]) == 2


def test_the_protocol_keeps_what_the_start_rule_keeps():
    t = 0.1 + np.arange(240) / 3.6
    angle = 20 + 100 * np.sin(np.pi * (t - 11.0) / 6) ** 2 * (t > 11.0)
    result = tasks.wise_repetition_peaks(t, angle, angle - 5, joint="elbow_flexion")
    assert result.time_s[0] == pytest.approx(12.0444, abs=1e-4)
    with pytest.raises(ValueError, match="after the first sample that rounds to 12 s"):
        tasks.wise_repetition_peaks(t[:40], angle[:40], angle[:40], joint="elbow_flexion")


# ---------------------------------------------------------------------------------------------------------------
# The real recordings.
# ---------------------------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def wise():
    """Every trial (loaded) and every `_true` table of the real data."""
    root = datasets.pytest_skip_if_missing("wise")
    trials = datasets.wise_trials(root)
    loaded = {(row.subject, row.exercise): datasets.load_wise_trial(row.path) for row in trials.itertuples()}
    tables = {}
    for subject in trials["subject"].unique():
        path = root / subject / f"{subject}_true.txt"
        if path.is_file():
            tables[subject] = datasets.load_wise_peaks(path)
    return trials, loaded, tables


def _peaks(samples, kinect_column, imu_column, joint):
    return tasks.wise_repetition_peaks(
        samples.index.to_numpy(), samples[kinect_column].to_numpy(), samples[imu_column].to_numpy(), joint=joint
    )


def test_every_real_trial_loads_whole_and_666_only_in_the_rotation_columns(wise):
    trials, loaded, _ = wise
    assert len(trials) == 96
    rotation = {c for c in datasets.WISE_COLUMNS if c.endswith("shoulder_rotation")}
    for (subject, exercise), (_, report) in loaded.items():
        assert report.dropped == () and report.row_fields == 17, (subject, exercise)
        assert report.rows_loaded == report.lines_read
        assert {c for c, n in report.missing_values.items() if n} <= rotation, (subject, exercise)


def test_limbkit_finds_every_tabulated_repetition_and_matches_its_peaks(wise):
    _, loaded, tables = wise
    total, matched, misses = 0, 0, []
    for subject, (table, report) in tables.items():
        assert report.dropped == ()
        for exercise, rows in table.groupby("exercise", sort=False):
            stem = datasets.WISE_EXERCISES[exercise][0]
            samples, _ = loaded[(subject, exercise)]
            result = _peaks(samples, f"kinect_{stem}", f"imu_{stem}", stem.split("_", 1)[1])
            assert len(result.repetitions) >= rows["repetition"].max(), (subject, exercise)
            j = rows["repetition"].to_numpy() - 1
            # The Kinect peaks agree to the tables' printing precision: same samples, same segmentation.
            assert result.kinect_peak_deg[j] == pytest.approx(rows["kinect_peak_deg"].to_numpy(), abs=1e-3)
            within = np.abs(result.imu_peak_deg[j] - rows["imu_peak_deg"].to_numpy()) <= 1.0
            total += len(rows)
            matched += int(within.sum())
            misses += [(subject, exercise, int(r)) for r in rows["repetition"].to_numpy()[~within]]
    assert total == 624
    assert matched / total >= 0.95
    # The only misses: in 2064's right shoulder rotation the IMU shows two peaks within Kinect repetition 5 and
    # none in 7; the table pairs the systems' peaks by rank, limbkit by time.
    assert misses == [("2064", "rie", 5), ("2064", "rie", 6), ("2064", "rie", 7)]


def test_reading_rows_by_the_headers_names_does_not_reproduce_the_tables(wise):
    # Counter-evidence for the mapping: by the header's names, each right-side angle would be the field one
    # place to its left in the true mapping (the header has an extra left pronation/supination name).
    _, loaded, tables = wise
    by_header = {name: datasets.WISE_COLUMNS[i] for i, name in enumerate(datasets.WISE_HEADER[:17])}
    header_names = {
        "ref": "RightShoulder_Ext.-Flex.",
        "rbd": "RightShoulder_Abd.-Add.",
        "rie": "RightShoulder_Int.-Ext.",
    }
    total = matched = refused = 0
    for subject, (table, _) in tables.items():
        for exercise, name in header_names.items():
            rows = table[table["exercise"] == exercise]
            stem = datasets.WISE_EXERCISES[exercise][0]
            samples, _ = loaded[(subject, exercise)]
            total += len(rows)
            try:
                result = _peaks(samples, by_header[f"Kinect_{name}"], by_header[f"IMU_{name}"], stem.split("_", 1)[1])
            except ValueError:  # e.g. no sample near neutral to re-zero a rotation
                refused += 1
                continue
            for r in rows.itertuples():
                j = r.repetition - 1
                matched += int(
                    j < len(result.repetitions)
                    and abs(result.kinect_peak_deg[j] - r.kinect_peak_deg) <= 1
                    and abs(result.imu_peak_deg[j] - r.imu_peak_deg) <= 1
                )
    assert total == 184 and matched == 0


def test_the_fifth_column_of_the_tables_is_a_negated_kinect_trough(wise):
    _, loaded, tables = wise
    total = found = 0
    for subject, (table, _) in tables.items():
        for exercise, rows in table.groupby("exercise", sort=False):
            stem = datasets.WISE_EXERCISES[exercise][0]
            samples, _ = loaded[(subject, exercise)]
            k = _peaks(samples, f"kinect_{stem}", f"imu_{stem}", stem.split("_", 1)[1]).kinect_deg
            interior = np.arange(1, len(k) - 1)
            minima = k[interior[(k[interior] <= k[interior - 1]) & (k[interior] <= k[interior + 1])]]
            for trough in rows["kinect_trough_deg"]:
                total += 1
                found += int(np.min(np.abs(minima - trough)) <= 0.01)
    assert found / total >= 0.99
