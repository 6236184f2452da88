"""The channel vocabulary: the columns of a channels table, the channel kinds and their BIDS-motion types, the
reference frames, and the naming convention ``<tracked_point>_<kind>_<component>``.
"""

from __future__ import annotations

from limbkit.recording.text_io import NA

#: Columns every channels table carries, in file order (the first five are BIDS-required, in the order BIDS wants).
CHANNEL_COLUMNS = ("name", "component", "type", "tracked_point", "units", "reference_frame")

#: Channel kind (the middle part of a channel name) -> BIDS-motion channel type.
CHANNEL_TYPES = {
    "acc": "ACCEL",  # specific force, 3 axes
    "gyr": "GYRO",  # angular rate, 3 axes
    "mag": "MAGN",  # magnetic field, 3 axes
    "ori": "ORNT",  # orientation quaternion w, x, y, z
    "pos": "POS",  # position, 3 axes
    "vel": "VEL",  # linear velocity, 3 axes
    "angacc": "ANGACCEL",  # angular acceleration, 3 axes
    "jntang": "JNTANG",  # joint angle, one channel per angle (`<joint>_jntang[_<label>]`)
    "temp": "MISC",  # sensor temperature, scalar
    "counter": "MISC",  # device sample / sequence counter, scalar
    "flag": "MISC",  # device status flags, scalar or per axis (e.g. a gyro fast-range flag)
}

#: The channel types BIDS-motion allows (including the LATENCY time base).
MOTION_CHANNEL_TYPES = ("ACCEL", "ANGACCEL", "GYRO", "JNTANG", "LATENCY", "MAGN", "MISC", "ORNT", "POS", "VEL")

# Kinds that are always three spatial components; "ori" is always a w, x, y, z quaternion.
VECTOR_KINDS = ("acc", "gyr", "mag", "pos", "vel", "angacc")
SCALAR_OR_VECTOR_KINDS = ("temp", "counter", "flag")
XYZ = ("x", "y", "z")
WXYZ = ("w", "x", "y", "z")

# Columns the BIDS-motion channels table defines; any other column must be described in *_channels.json.
BIDS_CHANNEL_COLUMNS = (
    "name",
    "component",
    "type",
    "tracked_point",
    "units",
    "placement",
    "reference_frame",
    "description",
    "sampling_frequency",
    "status",
    "status_description",
)
NUMERIC_CHANNEL_COLUMNS = ("sampling_frequency",)

#: Descriptions of the non-BIDS channel columns limbkit uses, written to *_channels.json.
CHANNEL_COLUMN_DESCRIPTIONS = {
    "raw_units": {
        "LongName": "Raw device units",
        "Description": "Unit of the value as the device reports it when it is not a physical unit "
        "(for example 'count' for ADC counts); 'units' is 'n/a' for such channels until a "
        "calibration converts them. 'n/a' for channels in physical units.",
    },
}

_GLOBAL_FRAME_DESCRIPTION = (
    "Earth-fixed frame G of limbkit: x towards magnetic north, y west, z up (NWU). Orientation channels hold the "
    "unit quaternion (scalar first: quat_w, quat_x, quat_y, quat_z) of the rotation R_GS that takes "
    "sensor-frame vectors into G."
)

#: Known reference-frame levels and their *_channels.json description (BIDS RotationRule, RotationOrder,
#: SpatialAxes). Recordings using other levels describe them in ``Recording.channels_sidecar``.
REFERENCE_FRAMES = {
    "global": {
        "SpatialAxes": "FLU",  # x forward (north), y left (west), z up: the NWU frame
        "RotationRule": "right-hand",
        "RotationOrder": "n/a",  # orientation is stored as quaternions, not Euler angles
        "Description": _GLOBAL_FRAME_DESCRIPTION,
    },
    "local": {
        "RotationRule": "right-hand",
        "RotationOrder": "n/a",
        "Description": "Right-handed sensor frame S of the device (x along the controller or segment); each "
        "device module of limbkit documents how its raw axes map to it.",
    },
}


# Channel names that mean the time base (compared in lower case); reserved for it.
TIME_CHANNEL_NAMES = ("time", "t")


def components_of(kind: str, width: int) -> tuple[str, ...] | None:
    """Components for an array of ``width`` columns of ``kind`` (() for a scalar); None if impossible."""
    if kind == "ori":
        return WXYZ if width == 4 else None
    if kind in VECTOR_KINDS:
        return XYZ if width == 3 else None
    if kind in SCALAR_OR_VECTOR_KINDS:
        return {1: (), 3: XYZ}.get(width)
    if kind == "jntang":
        return () if width == 1 else None
    return None


def bids_component(kind: str, component: str) -> str:
    """The BIDS ``component`` of a channel of ``kind`` (``quat_w`` ... for ``ori``; ``n/a`` for a scalar)."""
    if not component:
        return NA
    return f"quat_{component}" if kind == "ori" else component


def channel_name_problem(name: str, channel_type: str, tracked_point: str, component: str) -> str | None:
    """Check one channel against limbkit's naming convention.

    The convention is ``<tracked_point>_<kind>_<component>`` with ``kind`` a key of :data:`CHANNEL_TYPES` whose
    type matches, components ``x y z`` (BIDS component ``x y z``) or ``w x y z`` for ``ori`` (BIDS component
    ``quat_w`` ...), and ``<tracked_point>_<kind>`` with component ``n/a`` for scalar kinds. Joint angles may
    carry a free label: ``<joint>_jntang_<label>``. The time base (type LATENCY named ``time``) is exempt.

    Returns
    -------
    str or None
        What is wrong, or None when the channel follows the convention.
    """
    if channel_type == "LATENCY" and name == "time":
        return None
    prefix = f"{tracked_point}_"
    if tracked_point in ("", NA) or not name.startswith(prefix):
        return f"name '{name}' does not start with its tracked_point '{tracked_point}' followed by '_'"
    parts = name[len(prefix) :].split("_")
    kind = parts[0]
    if kind not in CHANNEL_TYPES:
        return f"name '{name}': kind '{kind}' is not one of {sorted(CHANNEL_TYPES)}"
    if CHANNEL_TYPES[kind] != channel_type:
        return f"name '{name}': kind '{kind}' means type {CHANNEL_TYPES[kind]}, but the type is {channel_type}"
    if kind == "jntang":
        if len(parts) > 2 or (len(parts) == 2 and not parts[1]):
            return f"name '{name}': a joint angle is named <joint>_jntang or <joint>_jntang_<label>"
        return None if component == NA else f"name '{name}': a joint angle has component 'n/a', not '{component}'"
    if len(parts) == 1:
        if kind in SCALAR_OR_VECTOR_KINDS:
            return None if component == NA else f"name '{name}': a scalar channel has component 'n/a'"
        return f"name '{name}': kind '{kind}' needs a component suffix"
    if len(parts) != 2:
        return f"name '{name}' has more parts than <tracked_point>_<kind>_<component>"
    allowed = WXYZ if kind == "ori" else XYZ
    if parts[1] not in allowed:
        return f"name '{name}': component suffix '{parts[1]}' is not one of {allowed}"
    expected = bids_component(kind, parts[1])
    if component != expected:
        return f"name '{name}': component column is '{component}', expected '{expected}'"
    return None
