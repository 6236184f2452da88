"""Where the devices sit on the arm: nominal mountings ``R_segment,S`` and lever arms (:class:`ArmMount`)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from limbkit import frames
from limbkit.sim.arm.anthropometry import FOREARM_M, FOREARM_RADIUS_M, UPPER_ARM_M, UPPER_ARM_RADIUS_M
from limbkit.sim.arm.rotations import X_AXIS, Y_AXIS, Z_AXIS

# Nominal mountings R_segment,S. Segment axes: x anterior, y medial (left for the right arm), z proximal.
_LATERAL_X_PROXIMAL = frames.quat_from_matrix(np.column_stack([Z_AXIS, -X_AXIS, -Y_AXIS]))
"""Sensor x along the segment towards the proximal joint, z out of the lateral surface (PS Move, MTx)."""


_ANTERIOR_X_PROXIMAL = frames.quat_from_matrix(np.column_stack([Z_AXIS, -Y_AXIS, X_AXIS]))
"""Sensor x proximal along the segment, z out of the anterior surface (MTx on the forearm's thumb side)."""


_PHONE_LATERAL = frames.quat_from_matrix(np.column_stack([X_AXIS, Z_AXIS, -Y_AXIS]))
"""Android axes: x anterior, y up the screen along the segment (proximal), z out of the screen (lateral)."""


@dataclass(frozen=True)
class ArmMount:
    """A device strapped to a segment.

    Attributes
    ----------
    tracksys, device : str
        As :class:`limbkit.sim.experiments.Mount`.
    segment : str
        ``"upperarm"`` or ``"forearm"``.
    q_segment_sensor : tuple
        Nominal ``R_segment,S``.
    lever_arm_m : tuple
        Segment axes, from the segment's proximal joint: the sensor's origin (rigid devices) or the skin contact
        point (wobbling devices, whose sensor sits :attr:`WobbleModel.com_offset_m` above it).
    wobble : bool
        Soft-tissue wobble (:class:`WobbleModel`) on or off.
    """

    tracksys: str
    device: str
    segment: str
    q_segment_sensor: tuple
    lever_arm_m: tuple
    wobble: bool = False


def _tuple(q) -> tuple:
    return tuple(float(v) for v in q)


def two_segment_devices() -> tuple[ArmMount, ...]:
    """Two MTx and two PS Moves on the upper arm and the forearm (the paper's two-segment set-up)."""
    return (
        ArmMount(
            "mtx1",
            "mtx",
            "upperarm",
            _tuple(_LATERAL_X_PROXIMAL),
            (0.0, -(UPPER_ARM_RADIUS_M + 0.010), -0.80 * UPPER_ARM_M),
        ),
        ArmMount(
            "mtx2", "mtx", "forearm", _tuple(_ANTERIOR_X_PROXIMAL), (FOREARM_RADIUS_M + 0.010, 0.0, -0.75 * FOREARM_M)
        ),
        ArmMount(
            "psmove1",
            "psmove",
            "upperarm",
            _tuple(_LATERAL_X_PROXIMAL),
            (0.0, -UPPER_ARM_RADIUS_M, -0.36 * UPPER_ARM_M),
            wobble=True,
        ),
        ArmMount(
            "psmove2",
            "psmove",
            "forearm",
            _tuple(_LATERAL_X_PROXIMAL),
            (0.0, -FOREARM_RADIUS_M, -0.50 * FOREARM_M),
            wobble=True,
        ),
    )


def phone_devices() -> tuple[ArmMount, ...]:
    """Paper E6: one MTx and the phone on the forearm."""
    return (
        ArmMount(
            "mtx1", "mtx", "forearm", _tuple(_ANTERIOR_X_PROXIMAL), (FOREARM_RADIUS_M + 0.010, 0.0, -0.80 * FOREARM_M)
        ),
        ArmMount(
            "phone1", "phone", "forearm", _tuple(_PHONE_LATERAL), (0.0, -(FOREARM_RADIUS_M + 0.005), -0.45 * FOREARM_M)
        ),
    )


SEGMENTS = ("upperarm", "forearm")
