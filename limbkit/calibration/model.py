"""Calibration parameters of one device, their versioned JSON file, and their application to a Recording.

Every sensor calibration has the same affine form, whatever method produced it::

    si = matrix @ (raw - bias)

``matrix`` (3 x 3, output units per input unit) is diagonal for the paper's per-axis scale factors and full when
cross-axis misalignment or soft iron is modelled; ``bias`` (3,) is in input units. The paper's eq. 17 form
``y = scalefactor * x + offset`` is the diagonal case with ``scalefactor = diag(matrix)`` and
``offset = -scalefactor * bias``.

The file (schema :data:`SCHEMA_NAME`, version :data:`SCHEMA_VERSION`) is one JSON object per device::

    {"schema": "limbkit-calibration", "schema_version": 2, "calibration_id": "...", "content_sha256": "...",
     "device": {"id": "00:06:f7:12:34:56", "model": "PS Move"}, "date": "2026-12-01", "method": "paper",
     "source_recording": "sub-01_task-calib_tracksys-psmove1_motion.tsv", "g_mps2": 9.80665,
     "model_equation": "si = matrix @ (raw - bias)",
     "sensors": {"acc": {"model": "diagonal", "method": "...", "input_units": "count", "output_units": "m/s^2",
                         "matrix": [[...], [...], [...]], "bias": [...], "residuals": {...}}, "gyr": {...}},
     "segments": {"x_up": [540, 1271], ...}, "warnings": [...], "generator": {"name": "limbkit", "version": "..."}}

Numbers are written with Python's shortest round-trip representation, so a file read back gives the same
float64 parameters bit for bit.

Two fields guard a file against edits and damage, and a file failing either is refused (a
:class:`~limbkit.calibration.CalibrationError` naming the file and saying it was edited or damaged):

* ``calibration_id`` names the parameters (a hash of them at about six significant digits, so that the same
  session calibrated on another processor gets the same id); a recording calibrated with it carries it;
* ``content_sha256`` is the SHA-256 of the whole content, exactly: the canonical JSON (keys sorted, no spaces,
  floats in their shortest round-trip form, UTF-8) of every field but itself (:func:`content_digest`). It also
  covers what the id leaves out: residuals, segments, warnings, provenance.

Schema versions: version 2 (written since the digest) needs both fields. Version 1 files were written without
the digest; one is read when its ``calibration_id`` is present and matches its parameters (such a file's
residuals, segments and warnings are then covered by nothing), verified against its digest when it has one.
A file of either version without ``calibration_id`` is refused: an id deleted after an edit is an edit.
"""

from __future__ import annotations

import copy
import datetime as _dt
import hashlib
import json
import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from limbkit._io import (
    MAX_SIDECAR_BYTES,
    UnreadableFileError,
    atomic_write_text,
    parse_json_text,
    read_text_checked,
)
from limbkit._version import __version__
from limbkit.calibration._common import (
    AXES,
    OUTPUT_UNITS,
    SENSOR_NAMES,
    CalibrationError,
    as_vectors,
    to_builtin,
)
from limbkit.calibration.raw_channels import prepare_recording
from limbkit.frames import GRAVITY_MPS2

SCHEMA_NAME = "limbkit-calibration"
"""Value of the ``schema`` field of every calibration file."""

SCHEMA_VERSION = 2
"""Version of the calibration file schema this code writes (and the highest it reads): 2 adds ``content_sha256``."""

DIGEST_FIELD = "content_sha256"
"""The field holding the SHA-256 of the rest of the file (:func:`content_digest`)."""

_FIRST_VERSION_WITH_DIGEST = 2

MODEL_EQUATION = "si = matrix @ (raw - bias)"
"""How the parameters of every sensor are applied."""

SENSOR_MODELS = ("diagonal", "misalignment", "ellipsoid")
"""``diagonal``: per-axis scale and offset (the paper); ``misalignment``: full 3 x 3 (Ferraris / least squares);
``ellipsoid``: magnetometer hard + soft iron from an ellipsoid fit."""

_NA = "n/a"
_SENSOR_TYPES = ("ACCEL", "GYRO", "MAGN")  # BIDS types of the channels a calibration converts


@dataclass(frozen=True, eq=False)
class SensorCalibration:
    """Calibration of one three-axis sensor: ``si = matrix @ (raw - bias)``.

    Attributes
    ----------
    kind : {"acc", "gyr", "mag"}
        The sensor (the channel kind of a Recording).
    model : str
        One of :data:`SENSOR_MODELS`.
    method : str
        How the parameters were found, e.g. ``"six-position, paper eq. 17-19"``.
    matrix : numpy.ndarray
        (3, 3), output units per input unit.
    bias : numpy.ndarray
        (3,), input units: the raw reading at zero input.
    input_units : str
        Units of the raw values it applies to (``count``, or e.g. ``deg/s`` for an uncalibrated physical output).
    output_units : str
        ``m/s^2``, ``rad/s`` or ``a.u.`` (field normalised to 1).
    residuals : dict
        Quality figures in output units (named with their unit), e.g. ``{"face_norm_max_error_mps2": 0.001}``.
    """

    kind: str
    model: str
    method: str
    matrix: np.ndarray
    bias: np.ndarray
    input_units: str
    output_units: str
    residuals: Mapping[str, Any] = field(default_factory=dict)

    def __post_init__(self):
        if self.kind not in OUTPUT_UNITS:
            raise CalibrationError(f"sensor kind must be one of {sorted(OUTPUT_UNITS)}, got {self.kind!r}")
        if self.model not in SENSOR_MODELS:
            raise CalibrationError(f"{self.kind}: model must be one of {SENSOR_MODELS}, got {self.model!r}")
        matrix = np.array(self.matrix, dtype=np.float64)
        bias = np.array(self.bias, dtype=np.float64)
        if matrix.shape != (3, 3) or not np.all(np.isfinite(matrix)):
            raise CalibrationError(f"{self.kind}: matrix must be a finite 3 x 3 array, got {matrix.tolist()!r}")
        if bias.shape != (3,) or not np.all(np.isfinite(bias)):
            raise CalibrationError(f"{self.kind}: bias must be 3 finite numbers, got {bias.tolist()!r}")
        if abs(np.linalg.det(matrix)) < 1e-300:
            raise CalibrationError(f"{self.kind}: matrix is singular, so it cannot be a calibration")
        matrix.setflags(write=False)
        bias.setflags(write=False)
        object.__setattr__(self, "matrix", matrix)
        object.__setattr__(self, "bias", bias)
        object.__setattr__(self, "residuals", to_builtin(dict(self.residuals)))

    # -- the model ---------------------------------------------------------------------------------------------
    def apply(self, raw) -> np.ndarray:
        """Calibrated values ``matrix @ (raw - bias)`` of raw samples (N, 3) or one sample (3,)."""
        x = np.asarray(raw, dtype=np.float64)
        return (x - self.bias) @ self.matrix.T

    def invert(self, calibrated) -> np.ndarray:
        """Raw values that calibrate to ``calibrated``: ``inv(matrix) @ si + bias`` (a sensor model)."""
        y = np.asarray(calibrated, dtype=np.float64)
        return y @ np.linalg.inv(self.matrix).T + self.bias

    @property
    def scale_factor(self) -> np.ndarray:
        """Per-axis scale factor (output per input unit, the paper's eq. 17 ``scalefactor``): ``diag(matrix)``."""
        return np.diag(self.matrix).copy()

    @property
    def offset(self) -> np.ndarray:
        """Output-side offset of eq. 17, ``y = matrix @ x + offset``: ``-matrix @ bias`` (output units)."""
        return -(self.matrix @ self.bias)

    @property
    def sensitivity(self) -> np.ndarray:
        """Per-axis sensitivity (input units per output unit) of the sensor model ``raw = S @ si + bias``.

        The row norms of ``S = inv(matrix)``: the scale of each sensing axis whatever its direction, as eq. 25
        defines the gyro scale factor and as Ferraris (and imucal's ``K``) define the scaling.
        """
        return np.linalg.norm(np.linalg.inv(self.matrix), axis=1)

    @property
    def sensing_axes(self) -> np.ndarray:
        """(3, 3) unit rows: the direction in the body frame that each raw axis senses (imucal's ``R``)."""
        sensing = np.linalg.inv(self.matrix)
        return sensing / np.linalg.norm(sensing, axis=1, keepdims=True)

    @property
    def misalignment_deg(self) -> np.ndarray:
        """(3,) angle (deg) of each sensing axis from the body axis of the same name."""
        cosines = np.clip(np.abs(np.diag(self.sensing_axes)), 0.0, 1.0)
        return np.degrees(np.arccos(cosines))

    # -- files -------------------------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The ``sensors.<kind>`` object of the calibration file."""
        return {
            "model": self.model,
            "method": self.method,
            "input_units": self.input_units,
            "output_units": self.output_units,
            "matrix": self.matrix.tolist(),
            "bias": self.bias.tolist(),
            "residuals": to_builtin(dict(self.residuals)),
        }

    @classmethod
    def from_dict(cls, kind: str, data: Mapping, *, where: str = "calibration") -> SensorCalibration:
        """Inverse of :meth:`to_dict`; ``where`` names the file in messages."""
        at = f"{where}: sensors.{kind}"
        if not isinstance(data, Mapping):
            raise CalibrationError(f"{at} must be an object")
        for key in ("model", "method", "input_units", "output_units", "matrix", "bias"):
            if key not in data:
                raise CalibrationError(f"{at}: required field '{key}' is missing")
        for key in ("model", "method", "input_units", "output_units"):
            if not isinstance(data[key], str):
                raise CalibrationError(f"{at}.{key} must be a string, got {data[key]!r}")
        try:
            matrix = np.array(data["matrix"], dtype=np.float64)
            bias = np.array(data["bias"], dtype=np.float64)
        except (TypeError, ValueError):
            raise CalibrationError(f"{at}: 'matrix' and 'bias' must hold numbers") from None
        if matrix.shape != (3, 3):
            raise CalibrationError(f"{at}.matrix must be 3 rows of 3 numbers, got shape {matrix.shape}")
        if bias.shape != (3,):
            raise CalibrationError(f"{at}.bias must be 3 numbers, got shape {bias.shape}")
        residuals = data.get("residuals", {})
        if not isinstance(residuals, Mapping):
            raise CalibrationError(f"{at}.residuals must be an object")
        try:
            return cls(
                kind=kind,
                model=data["model"],
                method=data["method"],
                matrix=matrix,
                bias=bias,
                input_units=data["input_units"],
                output_units=data["output_units"],
                residuals=residuals,
            )
        except CalibrationError as exc:
            raise CalibrationError(f"{where}: {exc}") from None


def diagonal_sensor(
    kind: str,
    scale_factor,
    bias,
    *,
    method: str,
    input_units: str,
    output_units: str | None = None,
    residuals: Mapping | None = None,
) -> SensorCalibration:
    """A :class:`SensorCalibration` with per-axis scale factors (output per input unit) and input-side bias."""
    return SensorCalibration(
        kind=kind,
        model="diagonal",
        method=method,
        matrix=np.diag(np.asarray(scale_factor, dtype=np.float64)),
        bias=bias,
        input_units=input_units,
        output_units=output_units or OUTPUT_UNITS[kind],
        residuals=residuals or {},
    )


ID_BITS = 20
"""Bits of each parameter that enter the calibration id: 2**-20, about 1e-6 of the largest value of its array."""


def _id_content(value):
    """``value`` with every float array quantised for the calibration id.

    Each list of numbers (a matrix, a bias, a residual vector) is rounded to multiples of a power of two about
    1e-6 of its largest magnitude, and each lone float likewise against itself. Dividing by a power of two is
    exact, so two machines disagree only for a value within its cross-processor difference (about 1e-13 relative)
    of a rounding midpoint: about one value in ten million.
    """
    if isinstance(value, dict):
        return {key: _id_content(item) for key, item in value.items()}
    if isinstance(value, (list, tuple, float)):
        numbers = np.asarray(value, dtype=object)
        if numbers.size and all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in numbers.flat):
            array = np.asarray(value, dtype=np.float64)
            finite = np.isfinite(array)
            scale = float(np.max(np.abs(array[finite]))) if finite.any() else 0.0
            quantum = math.ldexp(1.0, math.frexp(scale)[1] - ID_BITS) if scale > 0.0 else 1.0
            keys = [int(np.round(x / quantum)) if math.isfinite(x) else repr(float(x)) for x in array.ravel()]
            return {"shape": list(array.shape), "q": keys} if array.ndim else keys[0]
        if isinstance(value, (list, tuple)):
            return [_id_content(item) for item in value]
    return value


def _parameters_of(sensor: dict) -> dict:
    """A sensor calibration's dictionary without its residuals: what the calibration id is a hash of."""
    return {key: value for key, value in sensor.items() if key != "residuals"}


def content_digest(document: Mapping) -> str:
    """SHA-256 (hex) of a calibration file's object without its :data:`DIGEST_FIELD`: exact, over everything.

    The object is written as canonical JSON (keys sorted, no spaces, floats in their shortest round-trip form,
    non-ASCII kept, UTF-8), so the digest is the same for the same content whatever the file's layout.
    """
    body = {key: value for key, value in document.items() if key != DIGEST_FIELD}
    text = json.dumps(body, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _slug(text: str) -> str:
    return re.sub(r"[^0-9A-Za-z]+", "", text) or "device"


@dataclass(frozen=True, eq=False)
class Calibration:
    """The calibration of one device: its sensors' parameters, provenance and quality.

    Attributes
    ----------
    device_id : str
        What identifies the physical device: serial number or Bluetooth address. A Recording is calibrated only
        when its ``meta["limbkit"]["device_id"]`` is the same.
    device_model : str
        e.g. ``"PS Move"``, ``"NilsPod"``.
    date : str
        ISO date (``YYYY-MM-DD``) of the calibration recording.
    method : str
        ``"paper"`` (diagonal models, eq. 17-25), ``"misalignment"`` (3 x 3 models) or a free description.
    sensors : dict
        ``kind -> SensorCalibration`` for ``acc``, ``gyr``, ``mag`` (any subset).
    source_recording : str, optional
        The recording the parameters were computed from (file name, not a path).
    g_mps2 : float
        The value of 1 g the accelerometer was scaled to.
    segments : dict
        ``label -> (start, stop)`` sample ranges used (poses and turns).
    warnings : tuple of str
        What weakened the calibration (kept with it, and in the file).
    schema_version : int
        Version of the file schema it was read from (a file is always written in :data:`SCHEMA_VERSION`).
    """

    device_id: str
    device_model: str
    date: str
    method: str
    sensors: Mapping[str, SensorCalibration]
    source_recording: str | None = None
    g_mps2: float = GRAVITY_MPS2
    segments: Mapping[str, tuple[int, int]] = field(default_factory=dict)
    warnings: tuple[str, ...] = ()
    schema_version: int = SCHEMA_VERSION

    def __post_init__(self):
        if not isinstance(self.device_id, str) or not self.device_id.strip():
            raise CalibrationError("a calibration needs a device id (serial number or Bluetooth address)")
        try:
            _dt.date.fromisoformat(self.date)
        except (TypeError, ValueError):
            raise CalibrationError(f"calibration date must be an ISO date YYYY-MM-DD, got {self.date!r}") from None
        sensors = dict(self.sensors)
        for kind, sensor in sensors.items():
            if not isinstance(sensor, SensorCalibration) or sensor.kind != kind:
                raise CalibrationError(f"sensors['{kind}'] must be a SensorCalibration of kind '{kind}'")
        object.__setattr__(self, "sensors", sensors)
        object.__setattr__(self, "segments", {str(k): (int(v[0]), int(v[1])) for k, v in dict(self.segments).items()})
        object.__setattr__(self, "warnings", tuple(str(w) for w in self.warnings))

    @property
    def calibration_id(self) -> str:
        """``<device>_<date>_<hash>``: the hash is of the parameters, so different parameters never share an id.

        The parameters enter the hash at about six significant digits (:func:`_id_content`): the same session
        calibrated on another processor, whose floats differ in the last bits, gets the same id.
        """
        return self._id_with(
            json.dumps(
                {k: _id_content(_parameters_of(s.to_dict())) for k, s in sorted(self.sensors.items())}, sort_keys=True
            )
        )

    def _residual_calibration_id(self) -> str:
        """The id of files written while the hash also took in the fit's residuals (diagnostics that are not
        parameters, and that an ill-conditioned fit leaves different in the 8th digit from one processor to
        another).
        """
        return self._id_with(
            json.dumps({k: _id_content(s.to_dict()) for k, s in sorted(self.sensors.items())}, sort_keys=True)
        )

    def _legacy_calibration_id(self) -> str:
        """The id of files written before ids were processor-independent (the hash of the full-precision floats)."""
        return self._id_with(json.dumps({k: s.to_dict() for k, s in sorted(self.sensors.items())}, sort_keys=True))

    def _id_with(self, content: str) -> str:
        digest = hashlib.sha256(f"{self.device_id}|{self.date}|{self.method}|{content}".encode()).hexdigest()[:10]
        return f"{_slug(self.device_id)}_{self.date.replace('-', '')}_{digest}"

    def with_sensor(self, sensor: SensorCalibration) -> Calibration:
        """A copy with ``sensor`` added or replaced (e.g. a magnetometer calibrated from another recording)."""
        return replace(self, sensors={**self.sensors, sensor.kind: sensor})

    # -- files -------------------------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        """The calibration file's JSON object, in the current schema (:data:`SCHEMA_VERSION`), with its digest."""
        document = {
            "schema": SCHEMA_NAME,
            "schema_version": SCHEMA_VERSION,
            "calibration_id": self.calibration_id,
            DIGEST_FIELD: "",
            "device": {"id": self.device_id, "model": self.device_model},
            "date": self.date,
            "method": self.method,
            "source_recording": self.source_recording,
            "g_mps2": self.g_mps2,
            "model_equation": MODEL_EQUATION,
            "sensors": {kind: sensor.to_dict() for kind, sensor in self.sensors.items()},
            "segments": {label: list(r) for label, r in self.segments.items()},
            "warnings": list(self.warnings),
            "generator": {"name": "limbkit", "version": __version__},
        }
        # The digest is of what a reader parses back (tuples as lists, numpy scalars as floats).
        document = json.loads(json.dumps(document, allow_nan=False))
        document[DIGEST_FIELD] = content_digest(document)
        return document

    def to_json(self, indent: int | None = 2) -> str:
        """The calibration file's text (JSON; floats as shortest round-trip repr)."""
        return json.dumps(self.to_dict(), indent=indent, allow_nan=False) + "\n"

    @classmethod
    def from_dict(cls, data: Mapping, *, where: str = "calibration") -> Calibration:
        """Read a calibration file's object; errors name ``where`` (the file) and the field.

        Besides the fields, the file's integrity is checked (see the module docstring): its ``calibration_id``
        must be there and match its parameters, and its ``content_sha256`` must be there (schema version 2; a
        version 1 file may lack it) and match its content. Any failure is a CalibrationError naming ``where``.
        """
        try:
            return cls._from_dict(data, where)
        except CalibrationError:
            raise
        except (TypeError, ValueError, KeyError, AttributeError, OverflowError, RecursionError) as exc:
            detail = " ".join(str(exc).split())  # one line, whatever the error's text
            raise CalibrationError(
                f"{where}: not a calibration file this limbkit can read ({type(exc).__name__}: "
                f"{detail}); the file was edited or damaged, write it again with limbkit"
            ) from None

    @classmethod
    def _from_dict(cls, data: Mapping, where: str) -> Calibration:
        if not isinstance(data, Mapping):
            raise CalibrationError(f"{where}: a calibration file holds one JSON object")
        if data.get("schema") != SCHEMA_NAME:
            raise CalibrationError(f"{where}: field 'schema' must be '{SCHEMA_NAME}', got {data.get('schema')!r}")
        version = data.get("schema_version")
        if isinstance(version, bool) or not isinstance(version, int):
            raise CalibrationError(f"{where}: field 'schema_version' must be an integer, got {version!r}")
        if version > SCHEMA_VERSION or version < 1:
            raise CalibrationError(
                f"{where}: schema_version {version} is not supported (this limbkit reads "
                f"1 to {SCHEMA_VERSION}); update limbkit"
            )
        for key in ("device", "date", "method", "sensors"):
            if key not in data:
                raise CalibrationError(f"{where}: required field '{key}' is missing")
        device = data["device"]
        if not isinstance(device, Mapping) or not isinstance(device.get("id"), str):
            raise CalibrationError(f"{where}: field 'device' must be an object with a string 'id'")
        sensors_data = data["sensors"]
        if not isinstance(sensors_data, Mapping) or not sensors_data:
            raise CalibrationError(f"{where}: field 'sensors' must be a non-empty object")
        sensors = {}
        for kind, sensor in sensors_data.items():
            if kind not in OUTPUT_UNITS:
                raise CalibrationError(f"{where}: sensors.{kind}: unknown sensor (expected {sorted(OUTPUT_UNITS)})")
            sensors[kind] = SensorCalibration.from_dict(kind, sensor, where=where)
        segments = data.get("segments") or {}
        if not isinstance(segments, Mapping) or not all(
            isinstance(v, (list, tuple))
            and len(v) == 2
            and all(isinstance(i, int) and not isinstance(i, bool) for i in v)
            for v in segments.values()
        ):
            raise CalibrationError(f"{where}: field 'segments' must map labels to [start, stop] sample numbers")
        warnings = data.get("warnings") or []
        if not isinstance(warnings, list) or not all(isinstance(w, str) for w in warnings):
            raise CalibrationError(f"{where}: field 'warnings' must be a list of strings")
        g = data.get("g_mps2", GRAVITY_MPS2)
        if isinstance(g, bool) or not isinstance(g, (int, float)) or not g > 0:
            raise CalibrationError(f"{where}: field 'g_mps2' must be a positive number, got {g!r}")
        for key in ("method", "date"):
            if not isinstance(data[key], str):
                raise CalibrationError(f"{where}: field '{key}' must be a string, got {data[key]!r}")
        source = data.get("source_recording")
        if source is not None and not isinstance(source, str):
            raise CalibrationError(f"{where}: field 'source_recording' must be a file name, got {source!r}")
        try:
            calibration = cls(
                device_id=device["id"],
                device_model=str(device.get("model", "")),
                date=data["date"],
                method=data["method"],
                sensors=sensors,
                source_recording=source,
                g_mps2=float(g),
                segments=segments,
                warnings=tuple(warnings),
                schema_version=version,
            )
        except CalibrationError as exc:
            raise CalibrationError(f"{where}: {exc}") from None
        stored_id = data.get("calibration_id")
        if stored_id is None:
            raise CalibrationError(
                f"{where}: field 'calibration_id' is missing, so the parameters cannot be "
                f"checked; the file was edited or damaged (write it again with limbkit)"
            )
        if stored_id not in (
            calibration.calibration_id,
            calibration._residual_calibration_id(),
            calibration._legacy_calibration_id(),
        ):
            raise CalibrationError(
                f"{where}: field 'calibration_id' is {stored_id!r} but the parameters give "
                f"{calibration.calibration_id!r}; the file was edited by hand or damaged"
            )
        stored_digest = data.get(DIGEST_FIELD)
        if stored_digest is None and version >= _FIRST_VERSION_WITH_DIGEST:
            raise CalibrationError(
                f"{where}: field '{DIGEST_FIELD}' is missing (schema_version {version} files "
                f"carry it), so the content cannot be checked; the file was edited or damaged "
                f"(write it again with limbkit)"
            )
        # The id is a function of the parameters, checked above in any of its forms; the digest was taken with
        # the id the writer computed, which a file may carry in an earlier form (``_legacy_calibration_id``).
        if (
            stored_digest is not None
            and stored_digest != content_digest(data)
            and stored_digest != content_digest({**data, "calibration_id": calibration.calibration_id})
        ):
            raise CalibrationError(
                f"{where}: field '{DIGEST_FIELD}' does not match the file's content; the file "
                f"was edited by hand or damaged (write it again with limbkit)"
            )
        return calibration

    @classmethod
    def from_json(cls, text: str, *, source: str = "<calibration JSON>") -> Calibration:
        """Parse the text of a calibration file (``source`` names it in messages).

        Strict JSON only (no NaN or Infinity), nested at most :data:`limbkit._io.MAX_JSON_DEPTH` deep.
        """
        try:
            data = parse_json_text(text, source, what="calibration file")
        except UnreadableFileError as exc:
            raise CalibrationError(_json_error_message(text, source, exc)) from None
        return cls.from_dict(data, where=source)

    def save(self, path: Path | str) -> Path:
        """Write the calibration file (UTF-8 JSON) atomically, so a reader never sees half of it; its path."""
        return atomic_write_text(Path(path), self.to_json())

    @classmethod
    def load(cls, path: Path | str) -> Calibration:
        """Read a calibration file: a regular file of at most :data:`limbkit._io.MAX_SIDECAR_BYTES`, UTF-8 JSON.

        Raises
        ------
        CalibrationError
            Naming the file: not found, not a regular file (a FIFO, a device, a folder), too large, not UTF-8, not
            valid JSON, or not a valid calibration (a field, or edited or damaged content, see :meth:`from_dict`).
        """
        source = Path(path)
        try:
            text = read_text_checked(source, max_bytes=MAX_SIDECAR_BYTES, what="calibration file")
        except FileNotFoundError:
            raise CalibrationError(f"{source}: calibration file not found") from None
        except UnreadableFileError as exc:
            raise CalibrationError(str(exc)) from None
        except OSError as exc:
            raise CalibrationError(f"{source}: the calibration file cannot be read ({exc.strerror or exc})") from None
        return cls.from_json(text, source=str(source))

    # -- application -------------------------------------------------------------------------------------------
    def apply_arrays(self, kind: str, raw) -> np.ndarray:
        """Calibrated samples of one sensor (``raw`` (N, 3) in the sensor's input units)."""
        if kind not in self.sensors:
            raise CalibrationError(
                f"calibration {self.calibration_id} has no {SENSOR_NAMES.get(kind, kind)} "
                f"(it calibrates {', '.join(self.sensors)})"
            )
        return self.sensors[kind].apply(as_vectors(raw, kind))

    def apply(self, recording, *, tracked_points=None, allow_partial: bool = False):
        """A new Recording in SI units: every calibrated sensor's channels converted, the rest copied.

        A range-switching MotionPlus gyro (raw counts beside ``<point>_flag_<axis>`` channels) is first decoded to
        nominal deg/s with its range flags (:func:`~limbkit.calibration.raw_channels.prepare_recording`), which
        is what its calibration converts.

        Parameters
        ----------
        recording : limbkit.recording.Recording
            A raw recording of this device: ``meta["limbkit"]["device_id"]`` must equal :attr:`device_id` and
            the raw units of each calibrated channel (its ``raw_units`` when given, else its ``units``) must
            equal the sensor's ``input_units``.
        tracked_points : sequence of str, optional
            Which tracked points to convert (default: every tracked point that has channels of a calibrated
            kind; one device usually records one tracked point).
        allow_partial : bool
            Accept that sensor channels this calibration does not cover stay in raw device units (by default
            that is refused, so that a calibrated recording is SI throughout).

        Returns
        -------
        limbkit.recording.Recording
            Samples float64; channel ``units`` set to the output units (``m/s^2``, ``rad/s``, ``a.u.``) and
            ``raw_units`` to ``n/a``; ``meta["limbkit"]["calibration_id"]`` set. The input is not modified.

        Raises
        ------
        CalibrationError
            When the device id or the raw units do not match, when the recording holds no channel this
            calibration converts or raw sensor channels it does not convert, or when it was calibrated already.
        """
        name = f"recording '{recording.tracksys}'"
        recording = prepare_recording(recording)
        info = recording.info
        device_id = info.get("device_id")
        if device_id is None:
            raise CalibrationError(
                f"{name} has no meta['limbkit']['device_id'], so it cannot be matched to "
                f"calibration {self.calibration_id} of device {self.device_id!r}"
            )
        if str(device_id) != self.device_id:
            raise CalibrationError(
                f"{name} is from device {device_id!r} but calibration {self.calibration_id} is "
                f"of device {self.device_id!r}; use that device's calibration"
            )
        if info.get("calibration_id"):
            raise CalibrationError(
                f"{name} is already calibrated (calibration_id "
                f"{info['calibration_id']!r}); apply a calibration to raw data only"
            )
        channels = recording.channels.copy()
        samples = recording.samples.copy()
        has_raw_units = "raw_units" in channels.columns
        # Positions, not labels: a channels table read from disk need not be indexed 0..n-1.
        units_col = channels.columns.get_loc("units")
        raw_col = channels.columns.get_loc("raw_units") if has_raw_units else None
        points = list(tracked_points) if tracked_points is not None else recording.tracked_points()
        converted = []
        for point in points:
            for kind, sensor in self.sensors.items():
                names = [f"{point}_{kind}_{axis}" for axis in AXES]
                present = [n in samples.columns for n in names]
                if not any(present):
                    continue
                if not all(present):
                    missing = [n for n, p in zip(names, present, strict=False) if not p]
                    raise CalibrationError(
                        f"{name}: channel(s) {missing} missing; a {SENSOR_NAMES[kind]} calibration needs x, y and z"
                    )
                rows = [int(np.flatnonzero(channels["name"].to_numpy() == n)[0]) for n in names]
                for channel_name, row in zip(names, rows, strict=False):
                    units = str(channels.iloc[row, units_col])
                    raw = str(channels.iloc[row, raw_col]) if has_raw_units else _NA
                    actual = raw if raw != _NA else units
                    if actual != sensor.input_units:
                        raise CalibrationError(
                            f"{name}: channel '{channel_name}' is in '{actual}' but the {SENSOR_NAMES[kind]} "
                            f"calibration {self.calibration_id} expects raw '{sensor.input_units}'"
                        )
                values = sensor.apply(samples[names].to_numpy(dtype=np.float64))
                for j, channel_name in enumerate(names):
                    samples[channel_name] = values[:, j]
                for row in rows:
                    channels.iloc[row, units_col] = sensor.output_units
                    if has_raw_units:
                        channels.iloc[row, raw_col] = _NA
                converted.append(f"{point}_{kind}")
        if not converted:
            raise CalibrationError(
                f"{name} has no channel this calibration converts ({', '.join(self.sensors)} "
                f"of tracked points {points})"
            )
        if has_raw_units and not allow_partial:
            # A sensor channel still in device units afterwards would make the result only partly SI.
            left = [
                str(n)
                for n, t, u, r in zip(
                    channels["name"], channels["type"], channels["units"], channels["raw_units"], strict=False
                )
                if t in _SENSOR_TYPES and u == _NA and r != _NA
            ]
            if left:
                raise CalibrationError(
                    f"{name}: channel(s) {left} would stay in raw device units (calibration "
                    f"{self.calibration_id} does not convert them); add their sensor to the calibration, or pass "
                    f"allow_partial=True to keep them raw"
                )
        meta = copy.deepcopy(recording.meta)
        meta.setdefault("limbkit", {})["calibration_id"] = self.calibration_id
        # Every other attribute of the Recording (sidecar descriptions ...) is kept, as a copy.
        others = {
            f.name: copy.deepcopy(getattr(recording, f.name))
            for f in fields(recording)
            if f.name not in ("samples", "channels", "meta", "events")
        }
        return replace(
            recording, samples=samples, channels=channels, meta=meta, events=recording.events.copy(), **others
        )


def _json_error_message(text: str, source: str, error: UnreadableFileError) -> str:
    """The message for a calibration file that is not strict JSON: a syntax error as ``not valid JSON (line,
    column)``, anything else (NaN, nesting too deep) as :mod:`limbkit._io` words it.
    """
    if str(error).startswith(f"{source}: the calibration file nests"):
        return str(error)
    try:
        json.loads(text)
    except json.JSONDecodeError as exc:
        return f"{source}: not valid JSON (line {exc.lineno}, column {exc.colno}: {exc.msg})"
    except (RecursionError, ValueError):
        pass
    return str(error)


def today() -> str:
    """Today's date as ISO ``YYYY-MM-DD`` (the default calibration date)."""
    return _dt.date.today().isoformat()
