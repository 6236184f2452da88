"""Relative heading from a joint constraint (limbkit.kinematics.hinge_heading_offset, two_dof_heading_offset): two
segments' true orientations, each heading corrupted by its own drift as a 6D filter's would be, and the true
relative orientation recovered; a vertical axis that never tilts reported as unobservable; lost rows; the sign of
the second axis; and qmt's headingCorrection on the same data as a peer."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.ndimage import gaussian_filter1d
from scipy.spatial.transform import Rotation

from limbkit import frames, kinematics

FS = 100.0
DURATION_S = 60.0


def _quat(rotation: Rotation) -> np.ndarray:
    return frames.quat_from_rotation(rotation)


def _body_rates(q_gs: np.ndarray, fs_hz: float) -> np.ndarray:
    """Angular velocity in the sensor frame (rad/s), from the orientation series by central differences."""
    r = Rotation.from_quat(q_gs[:, [1, 2, 3, 0]])
    step = (r[:-1].inv() * r[1:]).as_rotvec() * fs_hz
    rates = np.empty((len(q_gs), 3))
    rates[1:-1] = 0.5 * (step[:-1] + step[1:])
    rates[0], rates[-1] = step[0], step[-1]
    return rates


def _smooth_noise(rng, n: int, std: float, correlation_s: float, dims: int = 1) -> np.ndarray:
    """Gaussian noise low-passed to a correlation time, rescaled to the given standard deviation."""
    raw = gaussian_filter1d(rng.normal(size=(n, dims)), sigma=correlation_s * FS, axis=0)
    return raw / raw.std(axis=0) * std


def _drift(rng, t: np.ndarray, start_deg: float, total_deg: float) -> np.ndarray:
    """A heading drift (rad): an offset, a ramp of total_deg over the run and a random walk on top."""
    walk = np.cumsum(rng.normal(0.0, np.radians(0.3) / np.sqrt(FS), len(t)))
    return np.radians(start_deg) + np.radians(total_deg) * t / t[-1] + walk


def _case(
    *,
    seed: int = 1,
    segment_axis=(0.0, 1.0, 0.0),
    proximal_amplitude_deg: float = 50.0,
    inclination_noise_deg: float = 0.0,
    second_axis: str = "none",
):
    """Two segments joined by a hinge (or by a hinge then a second axis fixed in the distal segment).

    The proximal segment turns smoothly in 3-D (about every axis, amplitudes of ``proximal_amplitude_deg``), the
    hinge angle swings between 10 and 130 deg, each sensor sits at a random fixed rotation on its segment. The 6D
    orientations are the true ones with each heading rotated by its own drift (offsets 100 and -40 deg, ramps of
    +30 and -30 deg, so their difference moves by 60 deg over the run) and, optionally, a slowly varying tilt."""
    rng = np.random.default_rng(seed)
    n = int(DURATION_S * FS)
    t = np.arange(n) / FS
    amp = np.radians(proximal_amplitude_deg)
    rotvec = amp * np.stack(
        [np.sin(2 * np.pi * 0.11 * t), np.sin(2 * np.pi * 0.07 * t + 1.0), 0.8 * np.sin(2 * np.pi * 0.05 * t + 2.0)],
        axis=1,
    )
    r_g_seg1 = Rotation.from_rotvec([0, 0, 0.4]) * Rotation.from_rotvec(rotvec)
    axis_seg = np.asarray(segment_axis, dtype=float)
    axis_seg = axis_seg / np.linalg.norm(axis_seg)
    hinge = np.radians(70.0 + 60.0 * np.sin(2 * np.pi * 0.3 * t + 0.5))
    r_seg1_seg2 = Rotation.from_rotvec(hinge[:, None] * axis_seg)
    axis_distal_seg = None
    if second_axis == "two_dof":
        # second axis perpendicular to the first, fixed in the distal segment (e.g. pronation along the forearm)
        axis_distal_seg = np.cross(axis_seg, [0.3, 0.2, 1.0])
        axis_distal_seg /= np.linalg.norm(axis_distal_seg)
        pronation = np.radians(40.0 * np.sin(2 * np.pi * 0.17 * t + 1.3))
        r_seg1_seg2 = r_seg1_seg2 * Rotation.from_rotvec(pronation[:, None] * axis_distal_seg)
    mount_1 = Rotation.random(random_state=int(rng.integers(1 << 30)))  # R_seg1,S1
    mount_2 = Rotation.random(random_state=int(rng.integers(1 << 30)))  # R_seg2,S2
    q1_true = _quat(r_g_seg1 * mount_1)
    q2_true = _quat(r_g_seg1 * r_seg1_seg2 * mount_2)
    gyr1 = _body_rates(q1_true, FS)
    gyr2 = _body_rates(q2_true, FS)
    axis_1 = mount_1.inv().apply(axis_seg)
    axis_2 = mount_2.inv().apply(axis_seg if axis_distal_seg is None else axis_distal_seg)

    drift_1 = _drift(rng, t, 100.0, 30.0)
    drift_2 = _drift(rng, t, -40.0, -30.0)
    observed = []
    for q_true, drift in ((q1_true, drift_1), (q2_true, drift_2)):
        q = frames.quat_multiply(kinematics.heading_rotation(drift), q_true)
        if inclination_noise_deg > 0:
            tilt = _smooth_noise(rng, n, np.radians(inclination_noise_deg), 1.0, dims=2)
            tilt_q = frames.quat_from_rotation(Rotation.from_rotvec(np.column_stack([tilt, np.zeros(n)])))
            q = frames.quat_multiply(tilt_q, q)
        observed.append(q)
    return {
        "t": t,
        "q1": observed[0],
        "q2": observed[1],
        "q1_true": q1_true,
        "q2_true": q2_true,
        "gyr1": gyr1,
        "gyr2": gyr2,
        "axis_1": axis_1,
        "axis_2": axis_2,
        "true_delta": frames.wrap_angle(drift_1 - drift_2),
    }


def _relative_error_deg(case, q2_corrected: np.ndarray) -> np.ndarray:
    """Angle (deg) between the estimated and the true relative orientation conj(q1) * q2, per sample."""
    estimated = frames.quat_multiply(frames.quat_conjugate(case["q1"]), q2_corrected)
    truth = frames.quat_multiply(frames.quat_conjugate(case["q1_true"]), case["q2_true"])
    return np.degrees(frames.angle_between_quats(estimated, truth))


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.nanmean(np.asarray(x) ** 2)))


def _after_start(case) -> np.ndarray:
    """Samples after the first 5 s, where a causal filter has converged."""
    return case["t"] >= 5.0


def _hinge(case, **kwargs):
    return kinematics.hinge_heading_offset(case["q1"], case["q2"], case["axis_1"], case["axis_2"], fs_hz=FS, **kwargs)


def test_heading_rotation_turns_about_up():
    q = kinematics.heading_rotation(np.radians([90.0, -30.0]))
    turned = frames.rotate_to_global(q, [[1.0, 0.0, 0.5], [0.0, 1.0, -0.2]])
    expected = [[0.0, 1.0, 0.5], [np.sin(np.radians(30.0)), np.cos(np.radians(30.0)), -0.2]]
    np.testing.assert_allclose(turned, expected, atol=1e-12)


@pytest.mark.parametrize("mode, limit_deg", [("smoother", 0.5), ("filter", 1.5)])
@pytest.mark.parametrize("segment_axis", [(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)], ids=["x", "y", "z"])
def test_hinge_recovers_true_relative_orientation(segment_axis, mode, limit_deg):
    # measured: smoother 0.19-0.21 deg RMS, filter 0.91-1.16 deg (its lag behind a 1 deg/s drift ramp)
    case = _case(segment_axis=segment_axis)
    before = _relative_error_deg(case, case["q2"])
    result = _hinge(case, mode=mode)
    error = _relative_error_deg(case, result.q_gs2_corrected)[_after_start(case)]
    assert _rms(before) > 30.0  # the drifts really corrupt the relative orientation
    assert _rms(error) < limit_deg, f"{mode}: {_rms(error):.3f} deg RMS"
    offset_error = np.degrees(frames.wrap_angle(result.delta_rad - case["true_delta"]))[_after_start(case)]
    assert _rms(offset_error) < limit_deg
    assert result.axis_2_sign == 1 and result.sign_resolved
    assert result.lost_samples == 0
    assert result.unobservable_fraction < 0.05
    assert np.all(np.isfinite(result.q_gs2_corrected))


def test_hinge_with_inclination_noise_adds_little_to_the_tilt_floor():
    # 0.5 deg of slowly varying tilt per sensor: the relative orientation is 1.11 deg RMS off even with the true
    # heading; measured with the estimated heading 1.23 deg RMS, the offset itself 0.55 deg RMS
    case = _case(segment_axis=(0.0, 1.0, 0.0), inclination_noise_deg=0.5)
    result = _hinge(case)
    floor = _relative_error_deg(case, frames.quat_multiply(kinematics.heading_rotation(case["true_delta"]), case["q2"]))
    error = _relative_error_deg(case, result.q_gs2_corrected)
    offset_error = np.degrees(frames.wrap_angle(result.delta_rad - case["true_delta"]))
    assert _rms(offset_error) < 1.0
    assert _rms(error) < _rms(floor) + 0.3, f"{_rms(error):.3f} vs floor {_rms(floor):.3f} deg RMS"


def test_vertical_axis_that_never_tilts_is_unobservable():
    # proximal segment only turns about up, hinge about its z: the axis stays vertical (within 0.5 deg of tilt)
    case = _case(segment_axis=(0.0, 0.0, 1.0), proximal_amplitude_deg=0.0, inclination_noise_deg=0.5)
    for mode in ("smoother", "filter"):
        result = _hinge(case, mode=mode, gyr_1=case["gyr1"], gyr_2=case["gyr2"])
        assert result.unobservable_fraction > 0.99
        assert np.all(np.isfinite(result.delta_rad)) and np.all(np.isfinite(result.q_gs2_corrected))
        assert np.all(np.diff(result.delta_std_rad) >= 0)
        assert result.delta_std_rad[-1] > result.delta_std_rad[0]
        assert np.all(result.observability < 1e-3)
        # nothing learned: the estimate holds its prior, a standard deviation beyond the circle's
        assert np.all(np.abs(result.delta_rad) < 1e-9)
        assert result.delta_std_rad[0] > 1.0


def test_lost_rows_are_counted_and_bridged():
    case = _case(segment_axis=(1.0, 0.0, 0.0))
    q1, q2, gyr2 = case["q1"].copy(), case["q2"].copy(), case["gyr2"].copy()
    q1[2000:2300] = np.nan  # 3 s without the proximal sensor
    gyr2[3000] = np.nan
    q2[4000] = 0.0
    lost = np.zeros(len(q1), dtype=bool)
    lost[2000:2300] = lost[3000] = lost[4000] = True
    for mode in ("smoother", "filter"):
        result = kinematics.hinge_heading_offset(
            q1, q2, case["axis_1"], case["axis_2"], fs_hz=FS, gyr_1=case["gyr1"], gyr_2=gyr2, mode=mode
        )
        assert result.lost_samples == 302
        assert np.all(np.isnan(result.q_gs2_corrected[lost]))
        assert np.all(np.isfinite(result.q_gs2_corrected[~lost]))
        assert np.all(np.isnan(result.observability[lost]))
        assert np.all(np.isfinite(result.delta_rad)) and np.all(np.isfinite(result.delta_std_rad))
        # the gap is bridged by prediction: the uncertainty grows inside it, most in it
        assert result.delta_std_rad[2150] > 1.3 * result.delta_std_rad[1990]
        assert 2000 <= 1900 + int(np.argmax(result.delta_std_rad[1900:2400])) < 2300
        kept = ~lost & _after_start(case)
        error = _relative_error_deg(case, result.q_gs2_corrected)[kept]
        assert _rms(error) < (0.5 if mode == "smoother" else 1.5), f"{mode}: {_rms(error):.3f} deg"


@pytest.mark.parametrize("with_gyros", [True, False], ids=["gyros", "inclination"])
def test_flipped_second_axis_is_resolved(with_gyros):
    case = _case(segment_axis=(0.0, 1.0, 0.0))
    kwargs = {"gyr_1": case["gyr1"], "gyr_2": case["gyr2"]} if with_gyros else {}
    result = kinematics.hinge_heading_offset(
        case["q1"], case["q2"], case["axis_1"], -case["axis_2"], fs_hz=FS, **kwargs
    )
    assert result.axis_2_sign == -1 and result.sign_resolved
    assert result.axes_angle_rad == pytest.approx(np.pi)
    assert _rms(_relative_error_deg(case, result.q_gs2_corrected)[_after_start(case)]) < 0.5


def test_sign_of_an_axis_that_stays_horizontal_is_reported_unresolved():
    # a still proximal segment with a horizontal hinge: axis and its flip (with the heading turned by 180 deg)
    # explain the data equally well, with gyros or without
    case = _case(segment_axis=(1.0, 0.0, 0.0), proximal_amplitude_deg=0.0)
    for kwargs in ({}, {"gyr_1": case["gyr1"], "gyr_2": case["gyr2"]}):
        flipped = kinematics.hinge_heading_offset(
            case["q1"], case["q2"], case["axis_1"], -case["axis_2"], fs_hz=FS, **kwargs
        )
        assert not flipped.sign_resolved and flipped.axis_2_sign == 1
        right = _hinge(case, **kwargs)
        assert not right.sign_resolved
        assert _rms(_relative_error_deg(case, right.q_gs2_corrected)[_after_start(case)]) < 0.5


def test_bad_input_is_refused_by_name():
    case = _case()
    with pytest.raises(ValueError, match="axis_2"):
        kinematics.hinge_heading_offset(case["q1"], case["q2"], case["axis_1"], 0 * case["axis_2"], fs_hz=FS)
    with pytest.raises(ValueError, match="q_gs1"):
        kinematics.hinge_heading_offset(case["q1"][:-1], case["q2"], case["axis_1"], case["axis_2"], fs_hz=FS)
    with pytest.raises(ValueError, match="mode"):
        _hinge(case, mode="online")
    with pytest.raises(ValueError, match="gyr_2"):
        _hinge(case, gyr_1=case["gyr1"])
    with pytest.raises(ValueError, match="fs_hz"):
        kinematics.hinge_heading_offset(case["q1"], case["q2"], case["axis_1"], case["axis_2"], fs_hz=0.0)


@pytest.mark.parametrize("known_angle", [True, False], ids=["angle-given", "angle-estimated"])
def test_two_dof_joint_recovers_true_relative_orientation(known_angle):
    # measured: smoother 0.33 deg RMS, filter 2.1 deg (a causal window is dated at its end, half a window late)
    case = _case(segment_axis=(0.0, 1.0, 0.0), second_axis="two_dof")
    for mode, limit_deg in (("smoother", 0.6), ("filter", 3.0)):
        result = kinematics.two_dof_heading_offset(
            case["q1"],
            case["q2"],
            case["axis_1"],
            case["axis_2"],
            fs_hz=FS,
            axes_angle_rad=np.pi / 2 if known_angle else None,
            mode=mode,
        )
        error = _relative_error_deg(case, result.q_gs2_corrected)[_after_start(case)]
        assert _rms(error) < limit_deg, f"{mode}: {_rms(error):.3f} deg RMS"
        assert np.degrees(result.axes_angle_rad) == pytest.approx(90.0, abs=0.2)
        assert result.unobservable_fraction < 0.05


def test_two_dof_vertical_axes_are_unobservable():
    case = _case(segment_axis=(0.0, 0.0, 1.0), proximal_amplitude_deg=0.0, second_axis="two_dof")
    result = kinematics.two_dof_heading_offset(
        case["q1"], case["q2"], case["axis_1"], case["axis_2"], fs_hz=FS, axes_angle_rad=np.pi / 2
    )
    assert result.unobservable_fraction > 0.99
    assert np.all(np.isfinite(result.delta_rad)) and np.all(np.isfinite(result.q_gs2_corrected))
    assert result.delta_std_rad[-1] > 1.0


def test_peer_qmt_heading_correction_on_the_same_data():
    qmt = pytest.importorskip("qmt")
    case = _case(segment_axis=(0.0, 1.0, 0.0))
    # qmt's 1D joint takes one axis for both sensors: a virtual second sensor frame in which the axis reads axis_1
    to_second, _ = Rotation.align_vectors([case["axis_2"]], [case["axis_1"]])
    q2_virtual = frames.quat_multiply(case["q2"], frames.quat_from_rotation(to_second))
    _, _, qmt_delta, _, _ = qmt.headingCorrection(
        case["gyr1"], case["gyr2"], case["q1"], q2_virtual, case["t"], case["axis_1"], None
    )
    qmt_corrected = frames.quat_multiply(kinematics.heading_rotation(np.ravel(qmt_delta)), case["q2"])
    ours = _hinge(case)
    ours_causal = _hinge(case, mode="filter")
    after = _after_start(case)
    qmt_rms = _rms(_relative_error_deg(case, qmt_corrected)[after])
    ours_rms = _rms(_relative_error_deg(case, ours.q_gs2_corrected)[after])
    causal_rms = _rms(_relative_error_deg(case, ours_causal.q_gs2_corrected)[after])
    print(f"relative orientation RMS: qmt {qmt_rms:.2f} deg, limbkit smoother {ours_rms:.2f}, filter {causal_rms:.2f}")
    # measured: qmt 2.78 deg (its default backward 8 s windows), limbkit smoother 0.19, filter 0.91
    assert qmt_rms < 5.0  # the peer itself works on these data: the comparison is meaningful
    assert ours_rms < qmt_rms and causal_rms < qmt_rms


def test_gyros_resolve_a_sign_the_inclinations_cannot():
    # the axis tilts by at most about 5 deg and the inclinations are trusted only to 5 deg: their agreement cannot
    # tell the flipped axis, the relative angular velocity off the hinge axis can
    case = _case(segment_axis=(0.0, 1.0, 0.0), proximal_amplitude_deg=5.0)
    common = {"fs_hz": FS, "inclination_std_rad": np.radians(5.0)}
    flipped = -case["axis_2"]
    blind = kinematics.hinge_heading_offset(case["q1"], case["q2"], case["axis_1"], flipped, **common)
    assert not blind.sign_resolved and blind.axis_2_sign == 1
    seen = kinematics.hinge_heading_offset(
        case["q1"], case["q2"], case["axis_1"], flipped, gyr_1=case["gyr1"], gyr_2=case["gyr2"], **common
    )
    assert seen.sign_resolved and seen.axis_2_sign == -1
    assert _rms(_relative_error_deg(case, seen.q_gs2_corrected)[_after_start(case)]) < 1.5  # measured 0.79 deg


def _short_two_dof_sweep(rng, *, arc_deg: float, duration_s: float = 4.0):
    """Segment 1 still with its axis ``a`` (global) nearly horizontal; segment 2's axis sweeping about ``a`` by
    +-arc_deg, perpendicular to it; the second sensor's heading off by a random ``delta`` (rad)."""
    a = rng.normal(size=3)
    a[2] *= 0.5
    a /= np.linalg.norm(a)
    b0 = np.cross(a, rng.normal(size=3))
    b0 /= np.linalg.norm(b0)
    t = np.arange(0.0, duration_s, 1.0 / FS)
    theta = np.radians(arc_deg) * np.sin(2 * np.pi * t / duration_s)
    b = Rotation.from_rotvec(theta[:, None] * a).apply(b0)
    delta = float(rng.uniform(0.0, 2 * np.pi))
    q1 = np.tile(_quat(Rotation.align_vectors([a], [[1.0, 0.0, 0.0]])[0]), (len(t), 1))
    q2_true = np.array([_quat(Rotation.align_vectors([v], [[0.0, 0.0, 1.0]])[0]) for v in b])
    q2 = frames.quat_multiply(kinematics.heading_rotation(np.full(len(t), -delta)), q2_true)
    return q1, q2, delta


def test_two_dof_short_sweeps_take_the_true_minimum_or_say_they_cannot():
    # A window whose axes sweep a little allows two headings; the true one's basin can be narrower than the grid's
    # step, and a fit that settled in the other basin reported 16 deg of error with a standard deviation of 1.4 deg.
    rng = np.random.default_rng(3)
    for trial in range(40):
        q1, q2, delta = _short_two_dof_sweep(rng, arc_deg=float(rng.uniform(15.0, 40.0)))
        result = kinematics.two_dof_heading_offset(
            q1, q2, [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], fs_hz=FS, axes_angle_rad=np.pi / 2
        )
        error_deg = np.degrees(np.abs(frames.wrap_angle(result.delta_rad - delta)))
        std_deg = np.degrees(result.delta_std_rad)
        assert np.all(error_deg <= np.maximum(0.5, 3.0 * std_deg)), (trial, error_deg.max(), np.median(std_deg))
        confident = std_deg < 2.0
        assert np.all(error_deg[confident] < 0.5), trial


def test_two_dof_still_axes_are_ambiguous_not_confident():
    # both axes held tilted 30 deg out of the horizontal: one pose fits two headings exactly
    n = int(6.0 * FS)
    a = np.array([np.cos(np.radians(30.0)), 0.0, np.sin(np.radians(30.0))])
    b = np.array([0.0, np.cos(np.radians(30.0)), np.sin(np.radians(30.0))])
    q1 = np.tile(_quat(Rotation.align_vectors([a], [[1.0, 0.0, 0.0]])[0]), (n, 1))
    q2 = np.tile(_quat(Rotation.align_vectors([b], [[0.0, 0.0, 1.0]])[0]), (n, 1))
    result = kinematics.two_dof_heading_offset(
        q1, q2, [1.0, 0.0, 0.0], [0.0, 0.0, 1.0], fs_hz=FS, axes_angle_rad=float(np.arccos(a @ b))
    )
    assert result.unobservable_fraction < 0.5  # the windows are fitted: the ambiguity is theirs, not a gate's
    assert result.ambiguous_windows > 0
    assert np.all(np.degrees(result.delta_std_rad) > 20.0)
