"""The simulated subject's arm and table, and how devices are strapped on (every number says where it comes from).

Segment lengths (Winter's fractions of body height), the table layout of the peg and bag tasks, the bounds of the
attachment misalignment and clock start offsets, and the soft-tissue wobble model of the PS Move
(:class:`WobbleModel`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

BODY_HEIGHT_M = 1.75
"""Height of the simulated subject (the twin's choice: a typical adult)."""


UPPER_ARM_M = 0.186 * BODY_HEIGHT_M
"""Shoulder (glenohumeral axis) to elbow axis: 0.186 H (Drillis and Contini 1966, in Winter, Biomechanics and
Motor Control of Human Movement, 4th ed., 2009, Fig. 4.1)."""


FOREARM_M = 0.146 * BODY_HEIGHT_M
"""Elbow axis to wrist (ulnar styloid): 0.146 H (same source)."""


UPPER_ARM_RADIUS_M = 0.048
"""Radius of the upper arm where devices are strapped (the twin's choice: a 30 cm mid-arm circumference)."""


FOREARM_RADIUS_M = 0.037
"""Radius of the forearm where devices are strapped (the twin's choice: a 23 cm circumference)."""


TRUNK_HEADING_DEG = 20.0
"""The subject faces 20 deg west of magnetic north (the twin's choice; not a multiple of 90 deg on purpose)."""


TABLE_Z_M = -0.30
"""Table top 30 cm below the shoulder of the seated subject (the twin's choice)."""


WRIST_ABOVE_TABLE_M = 0.08
"""Wrist height above the table while the fingers hold a peg or a bag (the twin's choice)."""


LIFT_M = 0.05
"""Extra height of the wrist half-way through a transfer (the twin's choice)."""


SWIVEL_DEG = 20.0
"""Elbow swivel about the shoulder-wrist line, lateral of the lowest elbow position (the twin's choice)."""


PRONATION_AT_TABLE_DEG = 80.0
"""Forearm pronation (palm down) for table tasks (the twin's choice)."""


TABLE_EDGE_VIA_T_M = (0.12, -0.10, -0.17)
"""Wrist via point between the hanging arm and the table top: the hand is lifted above the table edge before it
reaches forward (the twin's choice)."""


PEG_SPACING_M = 0.03
"""Nine-hole peg test: holes 3 cm apart (paper Sec. IV.D.1)."""


PEG_BOARD_FIRST_HOLE_T_M = (0.27, 0.01)
"""Trunk-frame (x, y) of hole 1. Series 1-3, 4-6, 7-9 run along -y (to the subject's right), 3 cm apart, and
the series are 3 cm apart in x (the twin's layout; the paper gives only the 3 cm spacing)."""


PEG_BOWL_T_M = (0.25, -0.20)
"""Trunk-frame (x, y) of the centre of the peg bowl (the twin's choice: to the right of the board)."""


PEG_BOWL_RADIUS_M = 0.02
"""Pegs are picked up within 2 cm of the bowl's centre (the paper names picking pegs from different places in
the bowl as a cause of baseline wander)."""


BAG_START_T_M = (0.30, 0.12)


BAG_END_T_M = (0.30, -0.18)
"""Bean bag test: bags moved 30 cm along -y (paper: 'expected ~30cm'); trunk-frame (x, y) of both places."""


BAG_SPREAD_M = 0.015
"""Bags are picked and put down within 1.5 cm of their nominal places (the twin's choice)."""


BAG_COUNT = 5


ATTACHMENT_MISALIGNMENT_DEG = {"psmove": 10.0, "mtx": 5.0, "phone": 5.0}
"""Bound of the attachment misalignment per session [assumed: no source]: devices strapped on by eye. The PS Move
has a round cross-section that can roll around the limb, so its bound is larger than for flat devices."""


CLOCK_START_OFFSET_MAX_S = 1.5
"""The systems (MTx, PS Moves, phone) are started one after another by hand, within 1.5 s [assumed]."""


@dataclass(frozen=True)
class WobbleModel:
    """Soft-tissue wobble of a strapped device: a rigid housing rocking about its skin contact point.

    The housing (mass ``mass_kg``, a solid cylinder of ``length_m`` x ``diameter_m`` lying along the segment)
    rotates by a small vector ``theta`` relative to its nominal attachment, about the skin contact point P:
    ``I_P theta'' + c theta' + K theta = -I_P alpha - m d x f_P - omega x (I_P omega)`` in housing axes, with
    ``alpha``, ``omega`` the attachment's angular acceleration and rate, ``f_P`` the specific force at P and ``d``
    the centre of mass relative to P (``d = (0, 0, diameter/2)``, housing z out of the skin). ``K = I_P wn^2``,
    ``c = 2 zeta I_P wn`` per axis with ``wn = sqrt(k_t / m)``: for a uniform rod on a uniform tangential
    foundation of total stiffness ``k_t`` the rotation about the skin normal has exactly the translational
    frequency (``k_t l^2/12`` over ``m l^2/12``); the same frequency is assumed for the two rocking modes.

    Attributes
    ----------
    mass_kg : float
        0.145 kg, PS Move motion controller (HEXUS review, 27 Sep 2010: 145 g, 200 mm x 46 mm).
    length_m, diameter_m : float
        0.200 m and 0.046 m (same source).
    tangential_stiffness_n_per_m : tuple of float
        Range of the tangential soft-tissue stiffness under skin markers on the leg, 330-1900 N/m (Karlsson and
        Tranberg 1999); one value is drawn uniformly per session and device [stand-in: leg values for the arm].
    damping_ratio : float
        0.3 [assumed]: soft tissue is strongly but not critically damped (a 34 g skin accelerometer is reported
        to 'oscillate at its resonant frequency on the soft tissue').
    """

    mass_kg: float = 0.145
    length_m: float = 0.200
    diameter_m: float = 0.046
    tangential_stiffness_n_per_m: tuple = (330.0, 1900.0)
    damping_ratio: float = 0.3

    @property
    def com_offset_m(self) -> np.ndarray:
        """Centre of mass relative to the skin contact, housing axes."""
        return np.array([0.0, 0.0, 0.5 * self.diameter_m])

    def inertia_about_contact(self) -> np.ndarray:
        """Principal moments (kg m^2) about the contact point, housing axes (x along the device)."""
        m, r, length = self.mass_kg, 0.5 * self.diameter_m, self.length_m
        d = 0.5 * self.diameter_m
        ix = m * r * r / 2.0 + m * d * d
        iy = m * (length * length / 12.0 + r * r / 4.0) + m * d * d
        iz = m * (length * length / 12.0 + r * r / 4.0)
        return np.array([ix, iy, iz])


WOBBLE = WobbleModel()


WOBBLE_INTEGRATION_FACTOR = 10
"""The wobble is integrated at this multiple of the truth rate (first-order-hold discretisation)."""
