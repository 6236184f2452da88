"""A recording made by limbkit record's writer from a live reader calibrates exactly like the simulated file.

The twin plays the simulated six-position session (SIMULATED data) as fast as the reader asks; the reader's
samples go through :class:`~limbkit.devices.recorder.IncrementalRecording` on the session's own clock, in
several flushes, as during a recording. ``limbkit calibrate``'s unit calibration must then find the same
poses and the same parameters as on the simulator's own file of that session: the bytes, the decoding and the
file format lose nothing that calibration uses.
"""

from __future__ import annotations

import numpy as np
import pytest

from limbkit.calibration.dataset import calibrate_unit
from limbkit.devices.psmove_reader import PSMoveReader
from limbkit.devices.recorder import IncrementalRecording
from limbkit.devices.twins.psmove import PSMoveTwin
from limbkit.devices.twins.source import twin_recording
from limbkit.devices.twins.wiimote import WiimoteTwin
from limbkit.devices.wiimote_reader import WiimoteReader
from limbkit.recording import Recording, read_recording


def _record_session(reader, tracksys, n_samples, folder):
    reader.configure()
    meta = {
        "TaskName": "sixpos",
        "SamplingFrequency": float(reader.rate_hz),
        "ManufacturersModelName": reader.model_name,
        "limbkit": {"synthetic": True, "device": reader.device},
    }
    writer = IncrementalRecording(folder, f"sub-01_task-sixpos_tracksys-{tracksys}", reader, tracksys, meta)
    k = 0
    while k < n_samples:
        for sample in reader.poll(0.0):
            if k < n_samples:
                writer.add(k / reader.rate_hz, sample.values)  # the session's clock: the sim file's time base
                k += 1
        if writer.samples_added - writer.samples_written >= 2000:
            writer.flush(acquisition={"complete": False})
    writer.flush(acquisition={"complete": True})
    writer.close()
    return read_recording(writer.motion_path)


def _without_events(recording):
    return Recording(
        recording.samples, recording.channels, recording.meta, recording.events.iloc[0:0], recording.tracksys
    )


@pytest.mark.parametrize(
    "device, make",
    [
        ("psmove", lambda: PSMoveReader(PSMoveTwin(model="ZCM2", realtime=False))),
        ("wiimote", lambda: WiimoteReader(WiimoteTwin(realtime=False))),
    ],
)
def test_recorded_six_position_session_calibrates_like_the_simulated_file(tmp_path, device, make):
    simulated = twin_recording(device)
    recorded = _record_session(make(), f"{device}1", simulated.n_samples, tmp_path)
    assert recorded.n_samples == simulated.n_samples
    assert np.array_equal(recorded.time, simulated.time)
    from_file = calibrate_unit(_without_events(recorded), device_id="unit", date="2026-12-13")
    columns = [c for c in simulated.samples.columns if "_mag_" not in c]
    reference = _without_events(
        Recording(
            simulated.samples[columns],
            simulated.channels[simulated.channels["name"].isin(columns)].reset_index(drop=True),
            simulated.meta,
            simulated.events,
            simulated.tracksys,
        )
    )
    from_sim = calibrate_unit(reference, device_id="unit", date="2026-12-13")
    assert from_file.segments == from_sim.segments and len(from_file.segments) == 6
    for kind in ("acc", "gyr"):
        assert np.array_equal(from_file.sensors[kind].matrix, from_sim.sensors[kind].matrix), kind
        assert np.array_equal(from_file.sensors[kind].bias, from_sim.sensors[kind].bias), kind
