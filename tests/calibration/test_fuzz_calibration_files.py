"""Mutated calibration files: each either loads to the calibration it held, or is refused naming the file.

The files are saved calibrations of each device kind: the twin's PS Move, Wii Remote and phone calibrations
committed in ``data/calibrated/calibration`` (read, then written again in the current schema), and a 3 x 3
calibration with an ellipsoid magnetometer built here. They are mutated byte by byte (a seeded run: bytes
changed, deleted, inserted, repeated, the file cut short) and value by value (hypothesis: a field's value
replaced, nudged in its last digit, deleted, a key renamed or added). A mutated file must load to a calibration
equal to the original (same file text when written again) or raise :class:`~limbkit.calibration.CalibrationError`
whose message names the file; never another exception, and never a changed calibration accepted.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from limbkit import calibration as cal
from limbkit.calibration import Calibration, CalibrationError

COMMITTED = Path(__file__).resolve().parents[2] / "data" / "calibrated" / "calibration"
KINDS = {"psmove": "simulatedpsmove1.json", "wiimote": "simulatedwiimote1.json", "phone": "simulatedphone1.json"}


def _built_here() -> Calibration:
    acc = cal.SensorCalibration(
        "acc",
        "misalignment",
        "Ferraris",
        np.array([[4.8e-3, 1e-5, -2e-6], [0.0, 4.79e-3, 3e-6], [0.0, 0.0, 4.81e-3]]),
        [512.0, 509.5, 515.25],
        "count",
        "m/s^2",
        {"face_norm_mps2": {"x_up": 9.8066}},
    )
    gyr = cal.diagonal_sensor(
        "gyr",
        [0.0174, 0.0175, 0.0173],
        [0.2, -0.1, 0.05],
        method="turntable",
        input_units="deg/s",
        residuals={"turntable_rate_radps": {"run 1": 4.712}},
    )
    mag = cal.SensorCalibration(
        "mag",
        "ellipsoid",
        "ellipsoid fit",
        np.eye(3) / 300.0 + 1e-5,
        [40.0, -20.0, 15.0],
        "count",
        "a.u.",
        {"notes": ["axis y reversed"], "n_evaluated": 1200},
    )
    return Calibration(
        device_id="00:1b:7a:12:34:56",
        device_model="Wii Remote \u00e9",
        date="2026-12-01",
        method="misalignment",
        sensors={"acc": acc, "gyr": gyr, "mag": mag},
        source_recording="sub-01_task-sixpos_tracksys-wiimote1_motion.tsv",
        segments={"x_up": (0, 500), "z_down": (900, 1400)},
        warnings=("mag: a warning",),
    )


@pytest.fixture(scope="module")
def originals(tmp_path_factory):
    """``name -> (file text, the calibration's text when written again)`` of one saved file per device kind."""
    folder = tmp_path_factory.mktemp("originals")
    calibrations = {"built": _built_here()}
    for kind, name in KINDS.items():
        if (COMMITTED / name).is_file():
            calibrations[kind] = Calibration.load(COMMITTED / name)
    out = {}
    for kind, calibration in calibrations.items():
        path = calibration.save(folder / f"{kind}.json")
        text = path.read_text(encoding="utf-8")
        out[kind] = (text, Calibration.load(path).to_json())
    return out


def _verdict(path: Path, content: bytes, expected: str) -> str:
    """``equal`` or ``refused``; any other outcome fails the test."""
    path.write_bytes(content)
    try:
        loaded = Calibration.load(path)
    except CalibrationError as exc:
        assert str(path) in str(exc), f"the message does not name the file: {exc}"
        assert "\n" not in str(exc), f"the message is not one line: {exc!r}"
        return "refused"
    assert loaded.to_json() == expected, "a changed calibration was accepted"
    return "equal"


def _mutate_bytes(data: bytes, rng: np.random.Generator) -> bytes:
    n = len(data)
    at = int(rng.integers(0, n))
    span = int(rng.integers(1, 24))
    op = int(rng.integers(0, 7))
    if op == 0:  # one byte changed to any value
        return data[:at] + bytes([int(rng.integers(0, 256))]) + data[at + 1 :]
    if op == 1:  # a span deleted
        return data[:at] + data[at + span :]
    if op == 2:  # random bytes inserted
        return data[:at] + rng.integers(0, 256, span, dtype=np.uint8).tobytes() + data[at:]
    if op == 3:  # a span repeated
        return data[:at] + data[at : at + span] + data[at:]
    if op == 4:  # the file cut short
        return data[:at]
    if op == 5:  # a digit changed (the edit a hand makes to a number)
        digits = [i for i, b in enumerate(data) if 0x30 <= b <= 0x39]
        i = digits[int(rng.integers(0, len(digits)))]
        return data[:i] + bytes([0x30 + (data[i] - 0x30 + int(rng.integers(1, 10))) % 10]) + data[i + 1 :]
    # one bit flipped
    return data[:at] + bytes([data[at] ^ (1 << int(rng.integers(0, 8)))]) + data[at + 1 :]


@pytest.mark.parametrize("kind", ["built", *KINDS])
def test_seeded_byte_mutations_load_unchanged_or_are_refused_naming_the_file(originals, tmp_path, kind):
    if kind not in originals:
        pytest.skip(f"no committed {kind} calibration in {COMMITTED}")
    text, expected = originals[kind]
    data = text.encode("utf-8")
    rng = np.random.default_rng(20261222)
    counts = {"equal": 0, "refused": 0}
    for _ in range(250):
        mutated = _mutate_bytes(data, rng)
        counts[_verdict(tmp_path / f"mutated-{kind}.json", mutated, expected)] += 1
    assert counts["refused"] > 200  # nearly every mutation changes the content


# -- value mutations (hypothesis) ----------------------------------------------------------------------------------

json_values = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(10**20), 10**20)
    | st.floats(allow_nan=False, allow_infinity=False)
    | st.text(max_size=8),
    lambda children: st.lists(children, max_size=3) | st.dictionaries(st.text(max_size=6), children, max_size=3),
    max_leaves=6,
)


def _places(value, path=()):
    """Every (path, value) in a JSON document, containers included."""
    yield path, value
    if isinstance(value, dict):
        for key, item in value.items():
            yield from _places(item, path + (key,))
    elif isinstance(value, list):
        for index, item in enumerate(value):
            yield from _places(item, path + (index,))


def _nudged(value, step: int):
    if isinstance(value, bool):
        return not value
    if isinstance(value, int):
        return value + step
    if isinstance(value, float):
        return math.nextafter(value, math.inf if step > 0 else -math.inf) if value else float(step) * 1e-300
    if isinstance(value, str):
        return value + " " if step > 0 else value[:-1]
    return value


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_value_mutations_load_unchanged_or_are_refused_naming_the_file(originals, tmp_path, data):
    kind = data.draw(st.sampled_from(sorted(originals)))
    text, expected = originals[kind]
    document = json.loads(text)
    places = list(_places(document))
    path, value = data.draw(st.sampled_from(places[1:]))
    parent = document
    for key in path[:-1]:
        parent = parent[key]
    op = data.draw(st.sampled_from(["replace", "nudge", "delete", "rename", "add"]))
    if op == "replace":
        parent[path[-1]] = data.draw(json_values)
    elif op == "nudge":
        parent[path[-1]] = _nudged(value, data.draw(st.sampled_from([-1, 1])))
    elif op == "delete":
        del parent[path[-1]]
    elif op == "rename" and isinstance(parent, dict):
        parent[path[-1] + data.draw(st.sampled_from(["_", "X", " "]))] = parent.pop(path[-1])
    elif op == "add" and isinstance(value, (dict, list)):
        if isinstance(value, dict):
            value[data.draw(st.text(min_size=1, max_size=6))] = data.draw(json_values)
        else:
            value.append(data.draw(json_values))
    indent = data.draw(st.sampled_from([None, 0, 2, "\t"]))
    mutated = json.dumps(document, indent=indent, ensure_ascii=data.draw(st.booleans()))
    verdict = _verdict(tmp_path / f"value-{kind}.json", mutated.encode("utf-8"), expected)
    if verdict == "equal":  # only a mutation that left the content as it was (e.g. a value for the same value)
        assert json.loads(mutated) == json.loads(text)
