"""The data model: :class:`Recording` (one tracking system over one trial) and :class:`Session` (the Recordings of
one trial by several systems).
"""

from __future__ import annotations

import copy
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from limbkit.recording.channels import (
    CHANNEL_COLUMNS,
    CHANNEL_TYPES,
    SCALAR_OR_VECTOR_KINDS,
    VECTOR_KINDS,
    WXYZ,
    XYZ,
    bids_component,
    components_of,
)
from limbkit.recording.info import RecordingInfo
from limbkit.recording.text_io import NA


def empty_events() -> pd.DataFrame:
    """An events table without rows: ``onset``, ``duration`` (float64 s) and ``trial_type``."""
    return pd.DataFrame(
        {
            "onset": pd.Series([], dtype="float64"),
            "duration": pd.Series([], dtype="float64"),
            "trial_type": pd.Series([], dtype="str"),
        }
    )


@dataclass(eq=False)
class Recording:
    """One tracking system over one trial.

    Attributes
    ----------
    samples : pandas.DataFrame
        Index named ``time``: float64 seconds from onset, non-decreasing. One column per channel, float64 for
        physical values, integer for raw counts.
    channels : pandas.DataFrame
        The BIDS channels table: one row per ``samples`` column in the same order, columns
        :data:`CHANNEL_COLUMNS` (+ optional ``raw_units``, ``sampling_frequency``, ``status`` ...). Missing
        values are the string ``"n/a"``.
    meta : dict
        The ``*_motion.json`` sidecar (``SamplingFrequency``, ``TaskName``, ...); limbkit's own keys live under
        ``meta["limbkit"]`` (``synthetic``, ``generator``, ``generator_version``, ``seed``, ``device``,
        ``device_id``, ``calibration_id`` ...); :attr:`info` reads them with types.
    events : pandas.DataFrame
        BIDS events: ``onset`` (s, on the same axis as ``time``), ``duration`` (s), ``trial_type``, plus any
        extra columns. May be empty.
    tracksys : str
        BIDS ``tracksys`` label, e.g. ``"psmove1"``, ``"mtx2"``, ``"truth"``.
    channels_sidecar : dict
        Extra content for ``*_channels.json``: descriptions of non-BIDS channel columns and of reference-frame
        levels other than :data:`REFERENCE_FRAMES` (filled from the file on read).
    events_sidecar : dict
        ``*_events.json`` content (e.g. ``{"speed_rpm": {"Description": ..., "Units": "rpm"}}`` for an extra
        events column); written when not empty.
    """

    samples: pd.DataFrame
    channels: pd.DataFrame
    meta: dict
    events: pd.DataFrame
    tracksys: str
    channels_sidecar: dict = field(default_factory=dict)
    events_sidecar: dict = field(default_factory=dict)

    # -- accessors --------------------------------------------------------------------------------------------
    @property
    def fs_hz(self) -> float:
        """Nominal sampling frequency, ``meta["SamplingFrequency"]`` (Hz)."""
        try:
            return float(self.meta["SamplingFrequency"])
        except KeyError:
            raise KeyError(f"recording '{self.tracksys}' has no meta['SamplingFrequency']") from None

    @property
    def info(self) -> RecordingInfo:
        """Limbkit's own fields, ``meta["limbkit"]``, with types (a view of ``meta``: never stale)."""
        return RecordingInfo(self.meta)

    @property
    def time(self) -> np.ndarray:
        """Sample times (N,), float64 seconds from onset."""
        return self.samples.index.to_numpy(dtype=np.float64)

    @property
    def n_samples(self) -> int:
        """Number of samples N."""
        return len(self.samples)

    def tracked_points(self) -> list[str]:
        """Tracked points in channel order, without repeats (the time base's ``n/a`` excluded)."""
        points = [p for p in self.channels["tracked_point"].tolist() if p != NA]
        return list(dict.fromkeys(points))

    def vectors(self, tracked_point: str, kind: str) -> np.ndarray:
        """Samples of one quantity of one tracked point.

        Parameters
        ----------
        tracked_point : str
            e.g. ``"forearm"``.
        kind : str
            A key of :data:`CHANNEL_TYPES`, e.g. ``"gyr"``.

        Returns
        -------
        numpy.ndarray
            (N, 3) for x, y, z quantities, (N, 4) scalar-first ``w, x, y, z`` for ``ori``, (N,) for scalar
            channels. The dtype is that of the channels (int64 for raw counts, float64 otherwise).
        """
        scalar = f"{tracked_point}_{kind}"
        if scalar in self.samples.columns:
            return self.samples[scalar].to_numpy()
        components = WXYZ if kind == "ori" else XYZ
        names = [f"{tracked_point}_{kind}_{c}" for c in components]
        missing = [n for n in names if n not in self.samples.columns]
        if missing:
            raise KeyError(
                f"recording '{self.tracksys}' has no channel(s) {missing}; it has {list(self.samples.columns)}"
            )
        return self.samples[names].to_numpy()

    def channel(self, name: str) -> pd.Series:
        """The channels-table row of channel ``name``."""
        matches = np.flatnonzero(self.channels["name"].to_numpy() == name)
        if len(matches) == 0:
            raise KeyError(f"recording '{self.tracksys}' has no channel '{name}'")
        return self.channels.iloc[int(matches[0])]

    def units_of(self, name: str) -> str:
        """Units of channel ``name`` (``"n/a"`` for raw device units and quaternions)."""
        return str(self.channel(name)["units"])

    def __repr__(self) -> str:
        return (
            f"Recording(tracksys={self.tracksys!r}, n_samples={self.n_samples}, "
            f"n_channels={self.samples.shape[1]}, fs_hz={self.meta.get('SamplingFrequency')!r}, "
            f"n_events={len(self.events)})"
        )

    # -- construction ----------------------------------------------------------------------------------------
    @classmethod
    def from_arrays(
        cls,
        tracksys: str,
        fs_hz: float,
        time: np.ndarray,
        arrays: Mapping[tuple[str, str], np.ndarray],
        units: Mapping[str, str],
        raw_units: Mapping[str, str] | None = None,
        reference_frame: str | Mapping[str, str] = "local",
        meta: dict | None = None,
        events: pd.DataFrame | None = None,
        task_name: str | None = None,
    ) -> Recording:
        """Build a Recording from numpy arrays.

        Parameters
        ----------
        tracksys : str
            BIDS tracksys label (letters and digits).
        fs_hz : float
            Nominal sampling frequency, stored as ``meta["SamplingFrequency"]``.
        time : array_like, shape (N,)
            Sample times in seconds, non-decreasing.
        arrays : dict
            ``(tracked_point, kind) -> array``: (N, 3) for ``acc gyr mag pos vel angacc``, (N, 4) ``w, x, y, z``
            for ``ori``, (N,) or (N, 3) for ``temp counter flag``, (N,) for ``jntang``. Channels appear in the
            dict's order, named ``<tracked_point>_<kind>_<component>`` (``<tracked_point>_<kind>`` for scalars).
            Integer arrays (raw counts) stay integer.
        units : dict
            ``kind -> units`` (BIDS units, e.g. ``"m/s^2"``, ``"rad/s"``, ``"uT"``); ``"n/a"`` for raw device
            units. ``ori`` defaults to ``"n/a"`` (quaternions are unitless).
        raw_units : dict, optional
            ``kind -> raw device unit`` (e.g. ``"count"``); adds a ``raw_units`` column (``n/a`` for the kinds
            not listed).
        reference_frame : str or dict
            Frame level of every channel, or ``kind -> level`` (kinds not listed get ``"local"``). Orientation
            and position usually refer to ``"global"``.
        meta : dict, optional
            Further sidecar content (copied), e.g. ``{"limbkit": {"synthetic": True, ...}}``.
        events : pandas.DataFrame, optional
            onset, duration, trial_type (+ extra columns).
        task_name : str, optional
            ``meta["TaskName"]``; when omitted, :func:`write_session` fills it with the session's task.

        Returns
        -------
        Recording
        """
        time_s = np.asarray(time, dtype=np.float64)
        if time_s.ndim != 1:
            raise ValueError(f"time must be 1-D, got shape {time_s.shape}")
        n = len(time_s)
        columns: dict[str, np.ndarray] = {}
        rows: list[dict[str, str]] = []
        for key, values in arrays.items():
            if not (isinstance(key, tuple) and len(key) == 2):
                raise ValueError(f"arrays keys must be (tracked_point, kind) tuples, got {key!r}")
            point, kind = key
            if kind not in CHANNEL_TYPES:
                raise ValueError(f"{key}: unknown kind '{kind}'; known kinds: {sorted(CHANNEL_TYPES)}")
            if not point or "\t" in point or point == NA:
                raise ValueError(f"{key}: tracked_point must be a non-empty name")
            array = np.asarray(values)
            width = 1 if array.ndim == 1 else (array.shape[1] if array.ndim == 2 else -1)
            components = components_of(kind, width)
            if components is None or array.shape[0] != n:
                raise ValueError(
                    f"{key}: array of shape {array.shape} does not fit kind '{kind}' with {n} samples "
                    f"(expected (N, 3) for {VECTOR_KINDS}, (N, 4) for ori, (N,) or (N, 3) for "
                    f"{SCALAR_OR_VECTOR_KINDS}, (N,) for jntang)"
                )
            unit = units.get(kind, NA if kind == "ori" else None)
            if unit is None:
                raise ValueError(f"{key}: no units given for kind '{kind}' (units={dict(units)})")
            frame = reference_frame if isinstance(reference_frame, str) else reference_frame.get(kind, "local")
            block = array.reshape(n, max(len(components), 1))
            for j, component in enumerate(components or ("",)):
                name = f"{point}_{kind}_{component}" if component else f"{point}_{kind}"
                if name in columns:
                    raise ValueError(f"{key}: channel '{name}' appears twice")
                columns[name] = block[:, j].copy()
                row = {
                    "name": name,
                    "component": bids_component(kind, component),
                    "type": CHANNEL_TYPES[kind],
                    "tracked_point": point,
                    "units": unit,
                    "reference_frame": frame,
                }
                if raw_units is not None:
                    row["raw_units"] = raw_units.get(kind, NA)
                rows.append(row)
        channel_columns = list(CHANNEL_COLUMNS) + (["raw_units"] if raw_units is not None else [])
        channels = pd.DataFrame({c: pd.Series([r[c] for r in rows], dtype="str") for c in channel_columns})
        samples = pd.DataFrame(columns, index=pd.Index(time_s, name="time", dtype="float64"))
        if not columns:
            samples = pd.DataFrame(index=pd.Index(time_s, name="time", dtype="float64"))
        full_meta = copy.deepcopy(dict(meta or {}))  # the caller's nested dicts stay theirs
        if task_name is not None:
            full_meta["TaskName"] = task_name
        full_meta["SamplingFrequency"] = float(fs_hz)
        return cls(
            samples=samples,
            channels=channels,
            meta=full_meta,
            events=empty_events() if events is None else events.reset_index(drop=True).copy(),
            tracksys=tracksys,
        )


@dataclass(eq=False)
class Session:
    """The Recordings of one trial by several tracking systems.

    Attributes
    ----------
    subject, task : str
        BIDS labels (letters and digits, without the ``sub-`` / ``task-`` prefix).
    session : str, optional
        BIDS session label.
    run : int, optional
        BIDS run index.
    recordings : dict
        ``tracksys label -> Recording`` (each Recording's ``tracksys`` equals its key).
    acq_time : str, optional
        Acquisition time ``YYYY-MM-DDThh:mm:ss[.ffffff][Z]`` for ``*_scans.tsv``.
    """

    subject: str
    task: str
    session: str | None = None
    run: int | None = None
    recordings: dict[str, Recording] = field(default_factory=dict)
    acq_time: str | None = None
