"""Joint plans: the five ISB joint coordinates as sums of minimum-jerk submovements (exact rates and accelerations)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from limbkit.sim.motion import Phase, minimum_jerk

JOINTS = ("plane_of_elevation", "elevation", "axial_rotation", "elbow_flexion", "pronation")
"""Joint coordinates, radians (see the module docstring)."""


@dataclass(frozen=True)
class Submovement:
    """``delta * s((t - start_s) / duration_s)`` added to the joint coordinates (``s`` the minimum-jerk blend)."""

    start_s: float
    duration_s: float
    delta: np.ndarray


@dataclass(frozen=True)
class JointState:
    """Joint coordinates (N, 5), their rates and accelerations, at times ``time_s`` (N,)."""

    time_s: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray


class JointPlan:
    """Joint trajectories as a sum of minimum-jerk submovements from a start posture.

    :meth:`move_to` starts a submovement towards a target posture when the previous one ends, or earlier
    (``overlap_s``): overlapping submovements blend into one movement with several speed peaks.
    """

    def __init__(self, start):
        self.start = np.asarray(start, dtype=float).copy()
        if self.start.shape != (len(JOINTS),):
            raise ValueError(f"a posture has {len(JOINTS)} joint coordinates {JOINTS}, got shape {self.start.shape}")
        self._target = self.start.copy()
        self._t_end = 0.0
        self._subs: list[Submovement] = []
        self._phases: list[Phase] = []
        self.variation: dict | None = None
        """What was drawn for this plan (:func:`draw_cycles`) and from which spreads; None for a fixed plan."""

    @property
    def duration_s(self) -> float:
        """Duration of the plan, s."""
        return self._t_end

    @property
    def posture(self) -> np.ndarray:
        """The posture the plan ends in."""
        return self._target.copy()

    def _phase(self, label: str | None, onset_s: float, duration_s: float) -> None:
        if label is None:
            return
        if (
            self._phases
            and self._phases[-1].label == label
            and self._phases[-1].onset_s + self._phases[-1].duration_s >= onset_s - 1e-9
        ):
            last = self._phases.pop()
            end = max(last.onset_s + last.duration_s, onset_s + duration_s)
            self._phases.append(Phase(label, last.onset_s, end - last.onset_s))
        else:
            self._phases.append(Phase(label, onset_s, duration_s))

    def hold(self, duration_s: float, label: str | None = None) -> None:
        """Stay in the current posture for ``duration_s``."""
        if not duration_s > 0:
            raise ValueError(f"hold needs a positive duration, got {duration_s!r}")
        self._phase(label, self._t_end, duration_s)
        self._t_end += float(duration_s)

    def hold_until(self, total_s: float, label: str | None = None) -> None:
        """Stay in the current posture until the plan lasts ``total_s`` (nothing if it already does)."""
        remaining = total_s - self._t_end
        if remaining > 1e-9:
            self.hold(remaining, label)

    def move_to(self, target, duration_s: float, label: str | None = None, *, overlap_s: float = 0.0) -> None:
        """Minimum-jerk submovement to ``target``, starting ``overlap_s`` before the plan's current end."""
        target = np.asarray(target, dtype=float)
        if not duration_s > 0:
            raise ValueError(f"a submovement needs a positive duration, got {duration_s!r}")
        start = max(0.0, self._t_end - float(overlap_s))
        self._subs.append(Submovement(start, float(duration_s), target - self._target))
        self._phase(label, start, float(duration_s))
        self._target = target.copy()
        self._t_end = max(self._t_end, start + float(duration_s))

    def phases(self) -> tuple[Phase, ...]:
        """The labelled phases, in time order."""
        return tuple(self._phases)

    def evaluate(self, time_s) -> JointState:
        """Joint coordinates, rates and accelerations at ``time_s`` (exact)."""
        t = np.asarray(time_s, dtype=float)
        q = np.tile(self.start, (len(t), 1))
        qd = np.zeros_like(q)
        qdd = np.zeros_like(q)
        for sub in self._subs:
            s, ds, dds = minimum_jerk(np.clip((t - sub.start_s) / sub.duration_s, 0.0, 1.0))
            q += s[:, None] * sub.delta
            qd += (ds / sub.duration_s)[:, None] * sub.delta
            qdd += (dds / sub.duration_s**2)[:, None] * sub.delta
        return JointState(t, q, qd, qdd)


def delayed_plan(plan: JointPlan, lead_s: float) -> JointPlan:
    """``plan`` after ``lead_s`` more seconds in its start posture (every submovement and phase later by lead_s)."""
    lead_s = float(lead_s)
    if lead_s < 0:
        raise ValueError(f"lead_s must be >= 0, got {lead_s}")
    out = JointPlan(plan.start)
    if lead_s > 0:
        out.hold(lead_s, "rest")
    for sub in plan._subs:
        out._subs.append(Submovement(sub.start_s + lead_s, sub.duration_s, sub.delta))
    for phase in plan.phases():
        out._phase(phase.label, phase.onset_s + lead_s, phase.duration_s)
    out._target = plan.posture
    out._t_end = plan.duration_s + lead_s
    out.variation = plan.variation
    return out
