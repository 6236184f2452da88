"""Range of motion of a joint angle per repetition: peak, trough and arc."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class RangeOfMotion:
    """Range of motion of a joint angle, per repetition.

    Attributes
    ----------
    peak_rad : numpy.ndarray
        (K,) largest angle of each repetition.
    trough_rad : numpy.ndarray
        (K,) smallest angle of each repetition.
    arc_rad : numpy.ndarray
        (K,) ``peak - trough``: the arc travelled.
    peak_index : numpy.ndarray
        (K,) sample index of each peak (in the whole series).
    bounds : tuple
        The repetition boundaries used, ``(start, stop)`` sample indices (stop exclusive).
    """

    peak_rad: np.ndarray
    trough_rad: np.ndarray
    arc_rad: np.ndarray
    peak_index: np.ndarray
    bounds: tuple = field(default=())

    @property
    def mean_peak_rad(self) -> float:
        """Mean of the peaks, rad."""
        return float(np.mean(self.peak_rad))

    @property
    def sd_peak_rad(self) -> float:
        """Sample standard deviation (n - 1) of the peaks; NaN for one repetition."""
        return float(np.std(self.peak_rad, ddof=1)) if len(self.peak_rad) > 1 else float("nan")

    @property
    def mean_arc_rad(self) -> float:
        """Mean of the arcs (peak minus trough), rad."""
        return float(np.mean(self.arc_rad))

    @property
    def sd_arc_rad(self) -> float:
        """Sample standard deviation (n - 1) of the arcs; NaN for one repetition."""
        return float(np.std(self.arc_rad, ddof=1)) if len(self.arc_rad) > 1 else float("nan")


def range_of_motion(angle_rad, bounds: Sequence[tuple[int, int]]) -> RangeOfMotion:
    """Peak, trough and arc of a joint angle in each repetition.

    Parameters
    ----------
    angle_rad : (N,) array_like
        The joint angle (e.g. shoulder elevation, elbow flexion), rad. NaN samples are ignored.
    bounds : sequence of (start, stop)
        Sample index range of each repetition (stop exclusive), e.g. from a repetition segmentation.

    Raises
    ------
    ValueError
        On an empty list, a range outside the series or empty, or a repetition without a finite sample.
    """
    angle = np.asarray(angle_rad, dtype=float)
    if angle.ndim != 1:
        raise ValueError(f"angle_rad must be a 1-D series, got shape {angle.shape}")
    bounds = tuple((int(a), int(b)) for a, b in bounds)
    if not bounds:
        raise ValueError("range_of_motion needs at least one repetition (start, stop)")
    peak_list: list[float] = []
    trough_list: list[float] = []
    index: list[int] = []
    for k, (start, stop) in enumerate(bounds):
        if not 0 <= start < stop <= len(angle):
            raise ValueError(
                f"repetition {k}: range ({start}, {stop}) is empty or outside the series of {len(angle)} samples"
            )
        part = angle[start:stop]
        if not np.any(np.isfinite(part)):
            raise ValueError(f"repetition {k}: no finite sample in ({start}, {stop})")
        peak_list.append(float(np.nanmax(part)))
        trough_list.append(float(np.nanmin(part)))
        index.append(start + int(np.nanargmax(part)))
    peaks, troughs = np.array(peak_list), np.array(trough_list)
    return RangeOfMotion(peaks, troughs, peaks - troughs, np.array(index), bounds)
