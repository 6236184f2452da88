"""Placements: a sensor's segment and how it was strapped on, as one text shared by recordings and the CLI."""

import numpy as np
import pandas as pd
import pytest

from limbkit import frames
from limbkit.placement import (
    Placement,
    PlacementError,
    parse_assignment,
    parse_placement,
    placement_from_meta,
    placement_of,
)
from limbkit.recording import Recording


def _segment_axes(placement):
    return frames.quat_to_matrix(placement.q_segment_sensor)  # columns: sensor axes in segment axes


def test_the_default_strapping_points_x_proximal_and_z_lateral_on_a_right_arm():
    r = _segment_axes(parse_placement("forearm"))
    assert np.allclose(r[:, 0], [0, 0, 1])  # x along the segment towards the elbow
    assert np.allclose(r[:, 2], [0, -1, 0])  # z out of the lateral side: the subject's right
    assert np.isclose(np.linalg.det(r), 1.0)  # a rotation, right-handed


def test_a_left_arm_mirrors_lateral_and_medial():
    right, left = _segment_axes(parse_placement("upperarm")), _segment_axes(parse_placement("upperarm,side=left"))
    assert np.allclose(left[:, 2], [0, 1, 0]) and np.allclose(right[:, 2], [0, -1, 0])


def test_a_sensor_hanging_with_the_arm_reads_gravity_along_its_x_axis():
    # Arm hanging in the reference pose: segment frame = trunk frame (z up). Specific force in segment axes is
    # +g along z (up = proximal); a sensor whose x points proximally must read +g on x.
    placement = parse_placement("forearm,x=proximal,z=anterior")
    r_segment_sensor = _segment_axes(placement)
    acc_sensor = r_segment_sensor.T @ np.array([0.0, 0.0, frames.GRAVITY_MPS2])
    assert np.allclose(acc_sensor, [frames.GRAVITY_MPS2, 0.0, 0.0])


def test_text_round_trips_and_device_defaults_apply():
    placement = parse_placement("hand,x=distal,z=posterior,side=left")
    assert parse_placement(placement.text()) == placement
    assert parse_placement("upperarm", device="phone").sensor_x == "anterior"


@pytest.mark.parametrize(
    "text, message",
    [
        ("", "must start with the segment"),
        ("x=proximal", "must start with the segment"),
        ("shin", "unknown segment 'shin'"),
        ("forearm,x=up", "unknown direction 'up'"),
        ("forearm,x=proximal,z=distal", "must be perpendicular"),
        ("forearm,y=lateral", "must be x=DIRECTION"),
        ("forearm,side=middle", "side must be one of"),
    ],
)
def test_bad_placements_say_what_is_wrong(text, message):
    with pytest.raises(PlacementError, match=message):
        parse_placement(text)


def test_an_assignment_names_tracksys_and_placement():
    assert parse_assignment("psmove1=forearm,x=proximal") == ("psmove1", "forearm,x=proximal")
    with pytest.raises(PlacementError, match="TRACKSYS=SEGMENT"):
        parse_assignment("forearm")


def _recording(placement_column=None, meta_placement=None):
    samples = pd.DataFrame({"s_acc_x": [0.0], "s_acc_y": [0.0], "s_acc_z": [9.8]}, index=pd.Index([0.0], name="time"))
    channels = pd.DataFrame(
        {
            "name": ["s_acc_x", "s_acc_y", "s_acc_z"],
            "component": list("xyz"),
            "type": ["ACCEL"] * 3,
            "tracked_point": ["s"] * 3,
            "units": ["m/s^2"] * 3,
            "reference_frame": ["local"] * 3,
        }
    )
    if placement_column is not None:
        channels["placement"] = placement_column
    meta = {"SamplingFrequency": 100.0, "limbkit": {"device": "psmove"}}
    if meta_placement is not None:
        meta["limbkit"]["placement"] = meta_placement
    return Recording(samples, channels, meta, None, "psmove1")


def test_a_recording_says_where_its_sensor_is():
    assert placement_of(_recording()) is None
    assert placement_of(_recording(["forearm"] * 3)).segment == "forearm"
    from_meta = placement_of(_recording(["forearm"] * 3, {"segment": "upperarm", "sensor_z": "anterior"}))
    assert from_meta == Placement("upperarm", "proximal", "anterior")  # the sidecar wins over the column
    with pytest.raises(PlacementError, match="several placements"):
        placement_of(_recording(["forearm", "upperarm", "forearm"]))
    with pytest.raises(PlacementError, match="must be a text or an object"):
        placement_from_meta({"limbkit": {"placement": 3}})
