"""A typed view of limbkit's own sidecar fields, ``meta["limbkit"]`` of a Recording (``*_motion.json``).

:class:`RecordingInfo` reads the dict it is given each time it is asked, so it never goes stale: an edit of
``meta["limbkit"]`` (or a new dict put there) is what the next read sees. It is also a read-only mapping of every
field, so that fields without a property of their own (``experiment``, ``sensors``, ``task_measures`` ...) stay
reachable: ``info["experiment"]``, ``info.get("sources")``, ``"acquisition" in info``.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from typing import Any

#: The key of ``meta`` (the ``*_motion.json`` sidecar) under which limbkit keeps its own fields.
LIMBKIT_KEY = "limbkit"


class RecordingInfo(Mapping):
    """limbkit's own fields of a recording's sidecar, ``meta["limbkit"]``, with types.

    Each property is the stored value, or None when the field is absent (or JSON ``null``); a value of another
    type than the one documented raises ``ValueError`` naming the field, rather than passing for what it is not.
    Dictionaries are returned as stored (not copied). When ``meta["limbkit"]`` is absent or not a JSON object the
    view is empty.

    Parameters
    ----------
    meta : mapping
        The sidecar content (``Recording.meta``, or a ``*_motion.json`` as read); kept, not copied.
    """

    __slots__ = ("_meta",)

    def __init__(self, meta: Mapping) -> None:
        self._meta = meta

    # -- the mapping of every field ---------------------------------------------------------------------------
    def _fields(self) -> Mapping:
        own = self._meta.get(LIMBKIT_KEY)
        return own if isinstance(own, Mapping) else {}

    def __getitem__(self, key: str) -> Any:
        return self._fields()[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self._fields())

    def __len__(self) -> int:
        return len(self._fields())

    def __repr__(self) -> str:
        return f"RecordingInfo({dict(self._fields())!r})"

    def _typed(self, key: str, types: type | tuple[type, ...], expected: str) -> Any:
        value = self._fields().get(key)
        allowed = types if isinstance(types, tuple) else (types,)
        if value is None or (isinstance(value, allowed) and (bool in allowed or not isinstance(value, bool))):
            return value
        raise ValueError(f"meta['limbkit']['{key}'] must be {expected}, got {value!r}")

    # -- provenance ---------------------------------------------------------------------------------------------
    @property
    def synthetic(self) -> bool | None:
        """True for simulated data (limbkit's digital twin), False for data recorded from a device."""
        return self._typed("synthetic", bool, "true or false")

    @property
    def generator(self) -> str | None:
        """The module that simulated the data (``"limbkit.sim"``)."""
        return self._typed("generator", str, "a text")

    @property
    def generator_version(self) -> str | None:
        """Version of the simulation that generated the data (``"1.1"``)."""
        return self._typed("generator_version", str, "a text")

    @property
    def seed(self) -> int | None:
        """Random seed of the simulation: the same seed gives the same data."""
        return self._typed("seed", int, "an integer")

    @property
    def twin(self) -> str | None:
        """The digital twin that played the device to the recorder (``"sim-psmove"``); None for a real device."""
        return self._typed("twin", str, "a text")

    # -- the device ---------------------------------------------------------------------------------------------
    @property
    def device(self) -> str | None:
        """Device kind: ``"psmove"``, ``"mtx"``, ``"wiimote"``, ``"xsens"``, ... or ``"truth"`` for ground truth."""
        return self._typed("device", str, "a text")

    @property
    def device_id(self) -> str | None:
        """Id of the physical unit; a calibration belongs to one unit (BIDS ``DeviceSerialNumber`` is the other
        place a unit is named).
        """
        return self._typed("device_id", str, "a text")

    @property
    def device_info(self) -> dict | None:
        """What the device reported about itself when recorded (factory calibration data, unit ids ...)."""
        return self._typed("device_info", dict, "an object")

    @property
    def placement(self) -> str | dict | None:
        """Where the sensor sits, as stated: a text or an object with ``segment`` (parsed by
        :func:`limbkit.placement.placement_from_meta`).
        """
        return self._typed("placement", (str, dict), "a text or an object")

    @property
    def acquisition(self) -> dict | None:
        """State of a live acquisition: ``complete`` (false while recording or after an interruption),
        ``samples_before_start``, ``missed_samples`` ... None for a recording not acquired live.
        """
        return self._typed("acquisition", dict, "an object")

    # -- calibration --------------------------------------------------------------------------------------------
    @property
    def calibration_id(self) -> str | None:
        """Id of the calibration applied to the recording; None for a raw (uncalibrated) recording."""
        return self._typed("calibration_id", str, "a text")

    @property
    def calibration_file(self) -> str | None:
        """Path of the calibration file applied, relative to the dataset root (``"calibration/..."``)."""
        return self._typed("calibration_file", str, "a text")

    @property
    def calibration_source(self) -> str | None:
        """``"factory"`` when the device's own factory calibration was applied; None otherwise."""
        return self._typed("calibration_source", str, "a text")

    @property
    def uncalibrated_sensors(self) -> dict | None:
        """Sensor kind -> why it stayed in raw units (``{"mag": "..."}``) in a calibrated recording."""
        return self._typed("uncalibrated_sensors", dict, "an object")

    # -- simulated truth ----------------------------------------------------------------------------------------
    @property
    def true_parameters(self) -> dict | None:
        """The simulated unit's true error parameters per sensor kind (gain matrices, offsets in the channel's
        units, clock); SIMULATED truth, for checks only.
        """
        return self._typed("true_parameters", dict, "an object")

    @property
    def mounts(self) -> dict | None:
        """Ground truth: tracksys label -> how that device is mounted (``sample_rate_hz``, rotation and lever arm to
        the rig or segment, ``clock_start_offset_s`` of its clock against the true clock).
        """
        return self._typed("mounts", dict, "an object")

    @property
    def site(self) -> dict | None:
        """Ground truth: the site simulated (``latitude_deg``, ``field_nwu_uT``, ``inclination_deg``,
        ``earth_rate_nwu_rad_s`` ...).
        """
        return self._typed("site", dict, "an object")

    @property
    def arm(self) -> dict | None:
        """Ground truth: the simulated arm (``side``, ``q_global_trunk_wxyz`` ...)."""
        return self._typed("arm", dict, "an object")

    @property
    def truth_definition(self) -> str | None:
        """Ground truth: what its channels mean, in words."""
        return self._typed("truth_definition", str, "a text")

    @property
    def gravity_mps2(self) -> float | None:
        """Ground truth: the magnitude of gravity simulated (m/s^2)."""
        value = self._typed("gravity_mps2", (int, float), "a number")
        return None if value is None else float(value)
