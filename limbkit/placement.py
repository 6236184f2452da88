"""Where a sensor sits on the body: its segment and how it was strapped on (the nominal sensor-to-segment mounting).

A placement is written ``SEGMENT[,x=DIRECTION][,z=DIRECTION][,side=right|left]``, e.g. ``forearm,x=proximal,
z=lateral``: the segment, then which way the sensor's x and z axes point on it. It is given to
``limbkit record --placement TRACKSYS=PLACEMENT`` (stored in the BIDS ``placement`` column of ``channels.tsv`` and
under ``limbkit.placement`` in ``motion.json``) or to ``limbkit process --placement TRACKSYS=PLACEMENT``, which
overrides what a recording says.

Segment axes (:mod:`limbkit.kinematics`): parallel to the trunk frame in the reference pose (arm hanging, elbow
extended, thumb forward), x anterior, y to the subject's left, z proximal along the segment. For a right arm the
lateral side is -y and the medial side +y; for a left arm the reverse.

The placement is only the *nominal* mounting: a strapped sensor is never exactly aligned, and the alignment is
then measured from a static pose or a movement (:func:`limbkit.kinematics.reference_pose_alignment`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np

from limbkit import frames
from limbkit.recording import RecordingInfo

SEGMENTS = ("trunk", "upperarm", "forearm", "hand")
"""Segments limbkit knows (lower case, as in channel names)."""
SIDES = ("right", "left")
DIRECTIONS = ("anterior", "posterior", "medial", "lateral", "proximal", "distal")

DEFAULT_AXES = {
    "psmove": ("proximal", "lateral"),
    "mtx": ("proximal", "lateral"),
    "wiimote": ("proximal", "lateral"),
    "phone": ("anterior", "lateral"),
}
"""Nominal (sensor x, sensor z) when a placement names only the segment: x along the segment towards the proximal
joint and z out of the lateral surface (a controller strapped along the segment), the phone's screen facing out."""


class PlacementError(ValueError):
    """A placement text or a recording's placement is not understood; the message says which part."""


def direction_vector(direction: str, side: str = "right") -> tuple[float, float, float]:
    """The unit vector of an anatomical direction in segment axes (see the module docstring)."""
    lateral_y = -1.0 if side == "right" else 1.0
    vectors = {
        "anterior": (1.0, 0.0, 0.0),
        "posterior": (-1.0, 0.0, 0.0),
        "lateral": (0.0, lateral_y, 0.0),
        "medial": (0.0, -lateral_y, 0.0),
        "proximal": (0.0, 0.0, 1.0),
        "distal": (0.0, 0.0, -1.0),
    }
    if side not in SIDES:
        raise PlacementError(f"side must be one of {SIDES}, got {side!r}")
    if direction not in vectors:
        raise PlacementError(f"unknown direction {direction!r}; known: {', '.join(DIRECTIONS)}")
    return vectors[direction]


@dataclass(frozen=True)
class Placement:
    """A sensor on a segment, strapped with its x and z axes pointing the named ways."""

    segment: str
    sensor_x: str = "proximal"
    sensor_z: str = "lateral"
    side: str = "right"

    def __post_init__(self) -> None:
        if self.segment not in SEGMENTS:
            raise PlacementError(f"unknown segment {self.segment!r}; known: {', '.join(SEGMENTS)}")
        x = direction_vector(self.sensor_x, self.side)
        z = direction_vector(self.sensor_z, self.side)
        if abs(sum(a * b for a, b in zip(x, z, strict=True))) > 1e-12:
            raise PlacementError(f"sensor x ({self.sensor_x}) and z ({self.sensor_z}) must be perpendicular")

    @property
    def q_segment_sensor(self):
        """The nominal mounting ``R_segment,S`` as a scalar-first quaternion (columns: sensor axes in segment axes)."""
        x = np.array(direction_vector(self.sensor_x, self.side))
        z = np.array(direction_vector(self.sensor_z, self.side))
        return frames.quat_from_matrix(np.column_stack([x, np.cross(z, x), z]))

    def text(self) -> str:
        """The placement as written on the command line (round-trips through :func:`parse_placement`)."""
        return f"{self.segment},x={self.sensor_x},z={self.sensor_z},side={self.side}"

    def as_meta(self) -> dict:
        """The ``limbkit.placement`` entry of a ``motion.json`` sidecar."""
        return {"segment": self.segment, "sensor_x": self.sensor_x, "sensor_z": self.sensor_z, "side": self.side}


def parse_placement(text: str, device: str | None = None) -> Placement:
    """``SEGMENT[,x=DIRECTION][,z=DIRECTION][,side=right|left]`` as a :class:`Placement`.

    Axes not given take :data:`DEFAULT_AXES` of ``device`` (``psmove``, ``mtx``, ``wiimote``, ``phone``), else
    x proximal and z lateral.
    """
    parts = [part.strip() for part in str(text).split(",") if part.strip()]
    if not parts or "=" in parts[0]:
        raise PlacementError(f"placement {text!r} must start with the segment ({', '.join(SEGMENTS)})")
    segment, options = parts[0].lower(), {}
    for part in parts[1:]:
        key, sep, value = part.partition("=")
        if not sep or key.strip() not in ("x", "z", "side"):
            raise PlacementError(f"placement {text!r}: '{part}' must be x=DIRECTION, z=DIRECTION or side=right|left")
        options[key.strip()] = value.strip().lower()
    x_default, z_default = DEFAULT_AXES.get(device or "", ("proximal", "lateral"))
    try:
        return Placement(
            segment, options.get("x", x_default), options.get("z", z_default), options.get("side", "right")
        )
    except PlacementError as error:
        raise PlacementError(f"placement {text!r}: {error}") from None


def parse_assignment(text: str) -> tuple[str, str]:
    """``TRACKSYS=PLACEMENT`` (as given to ``--placement``) as ``(tracksys, placement text)``."""
    tracksys, sep, placement = str(text).partition("=")
    if not sep or not tracksys.strip() or not placement.strip():
        raise PlacementError(
            f"--placement {text!r} must be TRACKSYS=SEGMENT[,x=DIRECTION][,z=DIRECTION], "
            f"e.g. psmove1=forearm,x=proximal,z=lateral"
        )
    return tracksys.strip(), placement.strip()


def placement_from_meta(meta: Mapping, device: str | None = None) -> Placement | None:
    """The placement a ``motion.json`` sidecar states under ``limbkit.placement``, or None."""
    own = RecordingInfo(meta).get("placement")
    if own is None:
        return None
    if isinstance(own, str):
        return parse_placement(own, device)
    if not isinstance(own, Mapping) or "segment" not in own:
        raise PlacementError(f"limbkit.placement must be a text or an object with 'segment', got {own!r}")
    x_default, z_default = DEFAULT_AXES.get(device or "", ("proximal", "lateral"))
    return Placement(
        str(own["segment"]),
        str(own.get("sensor_x", x_default)),
        str(own.get("sensor_z", z_default)),
        str(own.get("side", "right")),
    )


def placement_of(recording) -> Placement | None:
    """Where a recording's sensor sits: its sidecar's ``limbkit.placement``, else the BIDS ``placement`` column.

    The ``placement`` column of ``channels.tsv`` is free text in BIDS; limbkit reads it when it is a placement as
    :func:`parse_placement` writes it (a segment name first). None when neither says.
    """
    device = str(recording.info.get("device", "")) or None
    found = placement_from_meta(recording.meta, device)
    if found is not None:
        return found
    channels = recording.channels
    if "placement" not in channels.columns:
        return None
    values = {str(v) for v in channels["placement"] if str(v) not in ("n/a", "nan", "")}
    if not values:
        return None
    if len(values) > 1:
        raise PlacementError(
            f"{recording.tracksys}: channels.tsv gives several placements {sorted(values)}; "
            f"one sensor has one placement"
        )
    return parse_placement(values.pop(), device)
