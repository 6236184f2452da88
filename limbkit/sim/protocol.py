"""What every simulated session shares: the :class:`Protocol` base, the generator's identity and provenance.

A protocol is one simulated session: which units are mounted where, how the body they sit on moves (``plan``),
and when it was "recorded". The bench protocols (:class:`limbkit.sim.bench.BenchProtocol`, a rigid rig) and the
arm tasks (:class:`limbkit.sim.arm.ArmProtocol`, a two-segment arm) are its two kinds; each simulates its own
session (:meth:`Protocol.simulate_session`).
"""

from __future__ import annotations

import abc
import math
from collections.abc import Callable
from dataclasses import dataclass

import pandas as pd

from limbkit.sim import sensors

SIM_MODEL_VERSION = "1.1"
"""Version of the simulator's models; it changes whenever the simulated numbers change (it is in every sidecar)."""

GENERATOR = "limbkit.sim"
SUBJECT = "bench"
ACQ_DATE = "2015-07-01"
TEMPERATURE_C = sensors.REFERENCE_TEMPERATURE_C


@dataclass(frozen=True)
class Protocol(abc.ABC):
    """One simulated session: who is mounted where, how they move.

    Attributes
    ----------
    task, run : str, int or None
        BIDS task and run.
    experiment : str
        The paper's experiment(s), e.g. ``"E1 E2"``.
    description : str
        BIDS TaskDescription.
    mounts : tuple
        The mounted units (each with ``tracksys`` and ``device``).
    plan : callable
        The motion plan (its arguments depend on the kind of protocol).
    acq_time : str
        Acquisition time of the session (ISO 8601).
    goniometer : bool
        The session runs on the goniometer (the MTx then streams at 50 Hz).
    """

    task: str
    run: int | None
    experiment: str
    description: str
    mounts: tuple
    plan: Callable
    acq_time: str
    goniometer: bool = False

    def device_rates_hz(self) -> dict[str, float]:
        """Output rate of each mounted unit (the rate depends on how many units of its kind stream at once)."""
        counts: dict[str, int] = {}
        for mount in self.mounts:
            counts[mount.device] = counts.get(mount.device, 0) + 1
        return {
            m.tracksys: sensors.sample_rate_hz(m.device, counts[m.device], goniometer=self.goniometer)
            for m in self.mounts
        }

    def truth_rate_hz(self) -> float:
        """Least common multiple of the device rates, so every device sample instant is a truth instant."""
        rates = list(self.device_rates_hz().values())
        if any(r != int(r) for r in rates):
            raise ValueError(f"{self.task}: device rates {rates} are not whole numbers of Hz")
        return float(math.lcm(*(int(r) for r in rates)))

    @abc.abstractmethod
    def simulate_session(self, seed: int = 0, *, field=None, options=None, site=None):
        """A Session with one Recording per mounted unit plus ``truth`` (``field``: the site's field, if known)."""


def provenance(seed: int, device: str, **extra) -> dict:
    """The ``limbkit`` block of a simulated sidecar: synthetic, by whom, which model version and seed."""
    return {
        "synthetic": True,
        "generator": GENERATOR,
        "generator_version": SIM_MODEL_VERSION,
        "seed": int(seed),
        "device": device,
        **extra,
    }


def events_table(phases) -> pd.DataFrame:
    """BIDS events (onset, duration, trial_type) of a plan's labelled phases."""
    return pd.DataFrame(
        {
            "onset": pd.Series([p.onset_s for p in phases], dtype="float64"),
            "duration": pd.Series([p.duration_s for p in phases], dtype="float64"),
            "trial_type": pd.Series([p.label for p in phases], dtype="str"),
        }
    )


def describe_channels(recording, descriptions: dict) -> None:
    """Fill the channels table's description column from ``kind -> text``."""
    kinds = [name.split("_")[1] for name in recording.channels["name"]]
    recording.channels["description"] = [descriptions.get(kind, "n/a") for kind in kinds]
