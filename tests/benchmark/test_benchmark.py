"""The BROAD harness: metric functions against hand-computed cases, the grid search, the harness check.

The hand-computed cases build error quaternions of known angles; the expected RMSEs are computed here by
hand from those angles, never by the harness.
"""

import math

import numpy as np
import pytest

from limbkit import benchmark, datasets, frames

Z = np.array([0.0, 0.0, 1.0])
X = np.array([1.0, 0.0, 0.0])


def rotations(axis, angles_deg):
    return frames.quat_from_axis_angle(np.tile(axis, (len(angles_deg), 1)), np.radians(angles_deg))


def test_pure_heading_errors_give_their_rms_in_total_and_heading_and_zero_inclination():
    q_ref = np.tile(frames.euler_zyx_to_quat(0.4, 0.2, -0.3), (4, 1))
    q_est = frames.quat_multiply(rotations(Z, [1.0, -2.0, 3.0, 0.0]), q_ref)  # earth-frame errors about z
    total, heading, inclination = benchmark.trial_errors(q_est, q_ref, np.ones(4, bool))
    expected = math.sqrt((1 + 4 + 9 + 0) / 4)  # = sqrt(3.5) deg
    assert total == pytest.approx(expected, abs=1e-9)
    assert heading == pytest.approx(expected, abs=1e-9)
    assert inclination == pytest.approx(0.0, abs=1e-9)


def test_pure_tilt_errors_are_inclination_only():
    q_ref = np.tile(frames.euler_zyx_to_quat(-1.0, 0.1, 0.5), (2, 1))
    q_est = frames.quat_multiply(rotations(X, [4.0, 2.0]), q_ref)
    total, heading, inclination = benchmark.trial_errors(q_est, q_ref, np.ones(2, bool))
    assert inclination == pytest.approx(math.sqrt((16 + 4) / 2), abs=1e-9)
    assert total == pytest.approx(inclination, abs=1e-9)
    assert heading == pytest.approx(0.0, abs=1e-9)


def test_only_movement_samples_count_and_nan_reference_samples_are_ignored():
    q_ref = np.tile([1.0, 0.0, 0.0, 0.0], (5, 1))
    q_est = rotations(Z, [10.0, 2.0, 50.0, 2.0, 90.0])
    q_ref[3] = np.nan
    movement = np.array([False, True, False, True, True])
    # scored: 2 deg (sample 1) and 90 deg (sample 4); sample 3 is NaN in the reference
    total, _, _ = benchmark.trial_errors(q_est, q_ref, movement)
    assert total == pytest.approx(math.sqrt((4 + 8100) / 2), abs=1e-9)


def test_the_error_is_taken_in_the_earth_frame():
    """The same sensor-frame offset seen from two reference orientations gives different earth-frame splits."""
    offset = frames.quat_from_axis_angle(X, math.radians(5.0))  # about the sensor's x axis
    lying = frames.euler_zyx_to_quat(0.0, 0.0, 0.0)  # sensor x horizontal: a tilt error
    standing = frames.euler_zyx_to_quat(0.0, -math.pi / 2, 0.0)  # sensor x up: a heading error
    for q_ref, heading_expected, inclination_expected in ((lying, 0.0, 5.0), (standing, 5.0, 0.0)):
        q_est = frames.quat_multiply(q_ref, offset)
        total, heading, inclination = benchmark.trial_errors(q_est[None], q_ref[None], np.array([True]))
        assert total == pytest.approx(5.0, abs=1e-9)
        assert heading == pytest.approx(heading_expected, abs=1e-9)
        assert inclination == pytest.approx(inclination_expected, abs=1e-9)


def test_a_batch_of_estimates_is_scored_row_by_row():
    q_ref = np.tile([1.0, 0.0, 0.0, 0.0], (3, 1))
    q_est = np.stack([rotations(Z, [1.0, 1.0, 1.0]), rotations(X, [2.0, 2.0, 2.0])])
    errors = benchmark.trial_errors(q_est, q_ref, np.ones(3, bool))
    np.testing.assert_allclose(errors, [[1.0, 1.0, 0.0], [2.0, 0.0, 2.0]], atol=1e-9)


def test_mismatched_lengths_are_refused():
    with pytest.raises(ValueError, match="same number of samples"):
        benchmark.trial_errors(np.ones((3, 4)), np.ones((4, 4)), np.ones(4, bool))


def toy_trials():
    """Two short synthetic 'trials' whose truth is known: a slow rotation about z measured without noise."""
    fs_hz = 100.0
    trials = []
    for number, rate in ((1, 0.3), (24, -0.5)):
        n = 300
        gyr = np.tile([0.0, 0.0, rate], (n, 1))
        q_true = frames.quat_from_axis_angle(np.tile(Z, (n, 1)), rate * np.arange(n) / fs_hz)
        acc = frames.rotate_to_sensor(q_true, [0.0, 0.0, frames.GRAVITY_MPS2])
        mag = frames.rotate_to_sensor(q_true, [20.0, 0.0, -40.0])
        trials.append(
            benchmark.BroadTrial(
                name=f"{number:02d}_toy",
                number=number,
                group="undisturbed" if number < 24 else "acc_disturbed",
                description="toy",
                gyr=gyr,
                acc=acc,
                mag=mag,
                q_ref=q_true,
                movement=np.ones(n, bool),
                fs_hz=fs_hz,
            )
        )
    return trials


def test_grid_search_finds_the_parameter_that_is_right_and_batches_like_single_calls():
    trials = toy_trials()

    # A gyroscope scale error: the 'estimator' rotates at scale * rate; only scale = 1 has zero error.
    def scaled(gyr, acc, mag=None, *, fs_hz, scale=1.0):
        from limbkit.orientation import gyro_fast

        scale = np.atleast_1d(scale)
        q0 = np.array([1.0, 0.0, 0.0, 0.0])
        return np.stack([gyro_fast(gyr * s, None, fs_hz=fs_hz, q0=q0) for s in scale])

    grid = {"scale": [0.9, 1.0, 1.2]}
    batched = benchmark.grid_search(scaled, trials, grid, progress=False)
    single = benchmark.grid_search(scaled, trials, grid, batch=False, progress=False)
    np.testing.assert_allclose(batched.errors, single.errors, atol=1e-12)
    assert batched.best_params == {"scale": 1.0}
    assert batched.best_mean[0] == pytest.approx(0.0, abs=1e-9)
    # the error of scale 0.9 on trial 1 is 10 % of the angle turned: RMS of 0.1 * 0.3 rad/s * t over 3 s
    t = np.arange(300) / 100.0
    expected = math.degrees(math.sqrt(np.mean((0.1 * 0.3 * t) ** 2)))
    assert batched.errors[0, 0, 0] == pytest.approx(expected, rel=1e-6)
    assert batched.landscape().shape == (3,)
    round_trip = benchmark.GridResult.from_dict(batched.to_dict())
    assert round_trip.best_params == batched.best_params


def test_group_means_split_by_disturbance():
    import pandas as pd

    table = pd.DataFrame(
        {
            "trial": ["a", "b", "c"],
            "number": [1, 2, 30],
            "group": ["undisturbed", "undisturbed", "mag_disturbed"],
            "total_rmse_deg": [1.0, 3.0, 8.0],
            "heading_rmse_deg": [1.0, 1.0, 1.0],
            "inclination_rmse_deg": [0.0, 0.0, 3.0],
        }
    )
    means = benchmark.group_means(table)
    assert means["all"]["total_rmse_deg"] == pytest.approx(4.0)
    assert means["undisturbed"]["total_rmse_deg"] == pytest.approx(2.0)
    assert means["mag_disturbed"]["inclination_rmse_deg"] == pytest.approx(3.0)
    assert "acc_disturbed" not in means


def test_the_published_table_reproduces_the_published_39_trial_means():
    """An independent check of the transcription: the benchmark's own averages (4.9587, 7.4888 deg)."""
    for name, mean in benchmark.PUBLISHED_MEAN_TOTAL_DEG.items():
        assert len(benchmark.PUBLISHED[name]) == 39
        assert benchmark.published_subset_mean(name, range(1, 40))[0] == pytest.approx(mean, abs=1e-5)


def test_harness_reproduces_the_published_madgwick_errors_per_trial():
    """With the benchmark's own Madgwick (original C code, half field reference) at beta 0.12, the harness gives
    the published per-trial total RMSE to 0.02 deg; Mahony (ahrs twin) within 0.5 deg."""
    broad = datasets.pytest_skip_if_missing("broad")
    trials = benchmark.load_broad(broad, trials=[2, 24, 35])
    table = benchmark.evaluate("madgwick_fast", trials, gain=0.12, field_reference_scale=0.5)
    comparison = benchmark.published_comparison("madgwick", table)
    assert np.abs(comparison["total_rmse_deg_difference"]).max() < 0.02
    assert np.abs(comparison["inclination_rmse_deg_difference"]).max() < 0.02
    table = benchmark.evaluate("mahony_fast", trials, **benchmark.PUBLISHED_PARAMETERS["mahony"])
    comparison = benchmark.published_comparison("mahony", table)
    assert np.abs(comparison["total_rmse_deg_difference"]).max() < 0.5


def test_tyrex_alignment_recovers_known_rotations():
    """A synthetic phone in a synthetic lab: the two constant rotations are found from rates, gravity and field."""
    import pandas as pd

    from limbkit.orientation import gyro_fast
    from limbkit.recording import Recording, Session

    fs_hz = 200.0
    n = 4000
    t = np.arange(n) / fs_hz
    rates = np.column_stack([1.2 * np.sin(0.9 * t), 0.9 * np.cos(0.6 * t), 0.7 * np.sin(0.4 * t + 0.5)])
    q_ep = gyro_fast(rates, None, fs_hz=fs_hz, q0=frames.euler_zyx_to_quat(0.2, 0.1, 0.0))  # phone in NWU
    q_eq = frames.euler_zyx_to_quat(math.radians(35.0), math.radians(1.0), math.radians(-0.5))
    q_bp = frames.euler_zyx_to_quat(math.radians(3.0), math.radians(-2.0), math.radians(90.0))
    q_qb = frames.quat_multiply(frames.quat_multiply(frames.quat_conjugate(q_eq), q_ep), frames.quat_conjugate(q_bp))
    acc = frames.rotate_to_sensor(q_ep, [0.0, 0.0, frames.GRAVITY_MPS2])
    mag = frames.rotate_to_sensor(q_ep, [18.0, 0.0, -42.0])
    phone = Recording.from_arrays(
        "phone",
        fs_hz,
        t,
        {("phone", "acc"): acc, ("phone", "gyr"): rates, ("phone", "mag"): mag, ("phone", "ori"): q_ep},
        units={"acc": "m/s^2", "gyr": "rad/s", "mag": "uT"},
    )
    keep = slice(None, None, 3)  # the motion capture at a third of the rate
    qualisys = Recording.from_arrays(
        "qualisys",
        fs_hz / 3,
        t[keep],
        {("rigidbody", "ori"): q_qb[keep], ("rigidbody", "pos"): np.zeros((len(t[keep]), 3))},
        units={"pos": "m"},
    )
    session = Session(subject="toy", task="toy", recordings={"phone": phone, "qualisys": qualisys})
    alignment = benchmark.tyrex_alignment(session)
    assert math.degrees(frames.angle_between_quats(alignment.q_body_from_phone, q_bp)) < 0.2
    assert math.degrees(frames.angle_between_quats(alignment.q_earth_from_qualisys, q_eq)) < 0.2
    assert alignment.earth_heading_deg == pytest.approx(35.0, abs=0.3)
    del pd


# --- cross-validation --------------------------------------------------------------------------------------------


def labelled_trials():
    """Six stub trials, two per motion type (no data: the cross-validation only reads names and groups)."""
    empty = np.empty((0, 3))
    specs = [
        (1, "rotation"),
        (2, "rotation"),
        (10, "translation"),
        (12, "translation"),
        (32, "attached_magnet"),
        (33, "attached_magnet"),
    ]
    return [
        benchmark.BroadTrial(
            name=f"{n:02d}_{'disturbed' if n > 23 else 'undisturbed'}_{kind}_X",
            number=n,
            group="mag_disturbed" if n > 23 else "undisturbed",
            description="",
            gyr=empty,
            acc=empty,
            mag=empty,
            q_ref=np.empty((0, 4)),
            movement=np.empty(0, bool),
            fs_hz=100.0,
            labels=("all_trials", "disturbed" if n > 23 else "undisturbed", kind),
        )
        for n, kind in specs
    ]


def test_folds_by_motion_type_by_number_and_as_given():
    trials = labelled_trials()
    assert benchmark.trial_folds(trials) == {
        "rotation": ["01_undisturbed_rotation_X", "02_undisturbed_rotation_X"],
        "translation": ["10_undisturbed_translation_X", "12_undisturbed_translation_X"],
        "attached_magnet": ["32_disturbed_attached_magnet_X", "33_disturbed_attached_magnet_X"],
    }
    # without BROAD's groups the name tells the motion type
    unlabelled = [benchmark.BroadTrial(**{**t.__dict__, "labels": ()}) for t in trials]
    assert benchmark.trial_folds(unlabelled) == benchmark.trial_folds(trials)
    by_number = benchmark.trial_folds(trials, 3)
    assert [[int(n[:2]) for n in members] for members in by_number.values()] == [[1, 12], [2, 32], [10, 33]]
    given = benchmark.trial_folds(trials, {"a": [1, 2, 10], "b": [12, 32, 33]})
    assert given["a"] == ["01_undisturbed_rotation_X", "02_undisturbed_rotation_X", "10_undisturbed_translation_X"]
    with pytest.raises(ValueError, match="missing"):
        benchmark.trial_folds(trials, {"a": [1, 2]})


def test_selection_rules_on_hand_made_errors():
    # 4 trials (folds A A A B), 3 points; total RMSE only matters
    total = np.array([[1.0, 2.0, 1.5], [1.0, 2.0, 1.5], [1.0, 2.0, 1.5], [9.0, 2.0, 4.0]])
    errors = np.stack([total, total, total], axis=-1)
    folds = ["A", "A", "A", "B"]
    assert benchmark.select_point(errors, folds, "mean") == 1  # means 3.0, 2.0, 2.125
    assert benchmark.select_point(errors, folds, "fold_mean") == 1  # fold means (1, 9) (2, 2) (1.5, 4)
    assert benchmark.select_point(errors, folds, "worst_fold") == 1
    total[3] = [5.0, 3.0, 2.0]
    errors = np.stack([total, total, total], axis=-1)
    assert benchmark.select_point(errors, folds, "mean") == 2  # means 2.0, 2.25, 1.625
    assert benchmark.select_point(errors, folds, "worst_fold") == 2  # worst folds 5, 3, 2
    with pytest.raises(ValueError, match="unknown selection rule"):
        benchmark.select_point(errors, folds, "best")


def test_cross_validation_scores_each_fold_at_the_point_the_other_folds_chose():
    trials = labelled_trials()
    # point 0 suits rotation, point 1 translation, point 2 the magnet trials; point 1 is best on average
    total = np.array(
        [[1.0, 2.0, 5.0], [1.0, 2.0, 5.0], [4.0, 1.0, 5.0], [4.0, 1.0, 5.0], [6.0, 3.0, 1.0], [6.0, 3.0, 1.0]]
    )
    errors = np.stack([total, 0.5 * total, 0.1 * total], axis=-1)
    grid = benchmark.GridResult(
        estimator="toy",
        use_mag=True,
        names=["p"],
        values=[np.array([10.0, 20.0, 30.0])],
        trials=[t.name for t in trials],
        groups=[t.group for t in trials],
        errors=errors,
    )
    cv = benchmark.cross_validate(None, trials, result=grid)
    # in-sample: point 1 (mean 2.0) for every trial
    assert cv.in_sample_params == {"p": 20.0}
    np.testing.assert_allclose(cv.in_sample[:, 0], [2, 2, 1, 1, 3, 3])
    # without rotation: translation + magnet -> means 5, 2, 3 -> point 1; without translation: rotation + magnet ->
    # means 3.5, 2.5, 3 -> point 1; without the magnet trials: rotation + translation -> 2.5, 1.5, 5 -> point 1
    assert cv.fold_params == {"rotation": {"p": 20.0}, "translation": {"p": 20.0}, "attached_magnet": {"p": 20.0}}
    np.testing.assert_allclose(cv.out_of_fold[:, 0], [2, 2, 1, 1, 3, 3])
    np.testing.assert_allclose(cv.out_of_fold[:, 1], 0.5 * cv.out_of_fold[:, 0])
    # a grid where the folds disagree: rotation wants point 0, translation and the magnet trials point 1
    total = np.array([[1.0, 3.0], [1.0, 3.0], [3.5, 1.0], [3.5, 1.0], [2.5, 1.5], [2.5, 1.5]])
    grid.values, grid.errors = [np.array([1.0, 2.0])], np.stack([total, total, total], axis=-1)
    cv = benchmark.cross_validate(None, trials, result=grid)
    # without rotation: means 3.0, 1.25; without translation: 1.75, 2.25; without the magnet trials: 2.25, 2.0
    assert cv.fold_params == {"rotation": {"p": 2.0}, "translation": {"p": 1.0}, "attached_magnet": {"p": 2.0}}
    np.testing.assert_allclose(cv.out_of_fold[:, 0], [3.0, 3.0, 3.5, 3.5, 1.5, 1.5])
    assert cv.in_sample_params == {"p": 2.0}  # means 14/6, 11/6
    assert cv.out_of_fold[:, 0].mean() == pytest.approx(16 / 6) and cv.in_sample[:, 0].mean() == pytest.approx(11 / 6)
    table = cv.table("out_of_fold")
    assert list(table["fold"]) == ["rotation"] * 2 + ["translation"] * 2 + ["attached_magnet"] * 2
    assert cv.agreement() == {"p": [[2.0, 2], [1.0, 1]]}
    stored = cv.to_dict()
    assert stored["folds"] == cv.folds and stored["out_of_fold"]["means"]["all"]["total_rmse_deg"] == pytest.approx(
        cv.out_of_fold[:, 0].mean()
    )
    with pytest.raises(ValueError, match="other trials"):
        benchmark.cross_validate(None, trials[:3], result=grid)


def test_leave_one_trial_out_and_grid_subsets():
    trials = labelled_trials()
    assert benchmark.trial_folds(trials, "trial") == {t.name: [t.name] for t in trials}
    errors = np.arange(6 * 6 * 3, dtype=float).reshape(6, 6, 3)
    grid = benchmark.GridResult(
        estimator="toy",
        use_mag=True,
        names=["a", "b"],
        values=[np.array([1.0, 2.0]), np.array([10.0, 20.0, 30.0])],
        trials=[t.name for t in trials],
        groups=[t.group for t in trials],
        errors=errors,
    )
    part = grid.subset({"b": 20.0})
    assert part.shape == (2, 1)
    np.testing.assert_array_equal(part.errors, errors[:, [1, 4]])  # flat index a * 3 + b
    assert part.point(1) == {"a": 2.0, "b": 20.0}
    with pytest.raises(ValueError, match="not a value of the grid"):
        grid.subset({"a": 3.0})


def test_defaults_check_replaces_a_default_only_where_every_fold_definition_agrees_by_the_margin():
    trials = labelled_trials()
    # parameter a: 2.0 is better than the registered 1.0 on every trial by 0.5 deg; parameter b only on some
    a1 = np.array([[2.0, 2.2], [2.0, 2.2], [2.0, 1.8], [2.0, 1.8], [2.0, 2.0], [2.0, 2.0]])
    total = np.concatenate([a1, a1 - 0.5], axis=1)  # points (a, b): (1, 10) (1, 20) (2, 10) (2, 20)
    grid = benchmark.GridResult(
        estimator="toy",
        use_mag=True,
        names=["a", "b"],
        values=[np.array([1.0, 2.0]), np.array([10.0, 20.0])],
        trials=[t.name for t in trials],
        groups=[t.group for t in trials],
        errors=np.stack([total] * 3, axis=-1),
    )
    check = benchmark.defaults_check(grid, trials, {"a": 1.0, "b": 10.0})
    assert check["a"]["better"] == [2.0] and check["a"]["suggested"] == 2.0
    for _value, scores in check["a"]["out_of_fold"]:
        assert set(scores) == {"motion", "5", "trial"}
    # b: held at 10 -> 1.5 everywhere; at 20 the folds pick a = 2 and score 1.7, 1.3, 1.5: not better by 0.1 deg
    assert check["b"]["better"] == [] and check["b"]["suggested"] == 10.0
    assert check["b"]["in_sample"] == [[10.0, 1.5], [20.0, 1.5]]
    assert "c" not in benchmark.defaults_check(grid, trials, {"c": 1.0})
