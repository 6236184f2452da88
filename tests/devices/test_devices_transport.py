"""Transports: captures written and read back exactly, replay timing, HID discovery messages, serial on a pty."""

from __future__ import annotations

import os
import struct
import sys
import time
import tty
import types

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from limbkit.devices import transport as tr
from limbkit.devices.errors import DecodeError, DeviceDisconnected, DeviceNotFound, TransportError


class FakeClock:
    def __init__(self):
        self.t = 100.0
        self.slept = []

    def __call__(self):
        return self.t

    def sleep(self, seconds):
        self.slept.append(seconds)
        self.t += seconds


def _write_capture(path, records, *, device="mtx", packet=False):
    writer = tr.CaptureWriter(path, device=device, packet=packet, description="test", clock=lambda: 0.0)
    for when, kind, payload in records:
        writer.add(kind, payload, host_time=when)
    writer.close()
    return path


@settings(max_examples=50, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(0, 1e4, allow_nan=False), st.sampled_from(list(tr.RecordKind)), st.binary(max_size=300)),
        max_size=20,
    )
)
def test_capture_round_trip_is_exact(tmp_path_factory, records):
    path = _write_capture(tmp_path_factory.mktemp("cap") / "x.lkcap", records)
    capture = tr.read_capture(path)
    assert capture.truncated_bytes == 0
    assert [(r.time_s, r.kind, r.payload) for r in capture.records] == [(w, k, p) for w, k, p in records]
    assert capture.received() == b"".join(p for _, k, p in records if k == tr.RecordKind.READ)


def test_a_capture_cut_by_a_crash_keeps_its_whole_records(tmp_path):
    path = _write_capture(tmp_path / "x.lkcap", [(0.0, tr.RecordKind.READ, b"\xfa\xff\x30\x00\xd1")] * 3)
    data = path.read_bytes()
    path.write_bytes(data[:-2])  # the last record lost two bytes
    capture = tr.read_capture(path)
    assert len(capture.records) == 2
    assert capture.truncated_bytes == 13 + 5 - 2


def test_malformed_captures_name_the_file_and_offset(tmp_path):
    bad = tmp_path / "bad.lkcap"
    bad.write_bytes(b"hello")
    with pytest.raises(DecodeError, match="bad.lkcap: not a limbkit capture"):
        tr.read_capture(bad)
    path = _write_capture(tmp_path / "x.lkcap", [(0.0, tr.RecordKind.READ, b"ab")])
    data = bytearray(path.read_bytes())
    header_end = data.index(b"\n") + 1
    data[header_end + 8] = 99  # record kind
    path.write_bytes(bytes(data))
    with pytest.raises(DecodeError, match=rf"x.lkcap: byte {header_end}: not a capture record \(kind 99"):
        tr.read_capture(path)


def test_replay_keeps_the_original_timing(tmp_path):
    path = _write_capture(
        tmp_path / "x.lkcap",
        [(0.5, tr.RecordKind.READ, b"a"), (0.6, tr.RecordKind.READ, b"b"), (1.6, tr.RecordKind.READ, b"c")],
        packet=True,
    )
    clock = FakeClock()
    replay = tr.ReplayTransport(path, clock=clock, sleep=clock.sleep)
    assert replay.packet is True
    start = clock.t
    assert replay.read(1.0) == b"a"
    assert replay.read(1.0) == b"b"
    assert clock.t - start == pytest.approx(0.1)
    assert replay.read(0.25) == b""  # "c" is due 1.0 s after "b": not within this timeout
    assert replay.read(1.0) == b"c"
    assert clock.t - start == pytest.approx(1.1)
    with pytest.raises(DeviceDisconnected, match="end of capture"):
        replay.read(1.0)


def test_replay_answers_feature_requests_in_captured_order(tmp_path):
    request = struct.pack("<BH", 0x10, 49)
    path = _write_capture(
        tmp_path / "x.lkcap",
        [
            (0.0, tr.RecordKind.FEATURE_REQUEST, request),
            (0.0, tr.RecordKind.FEATURE_REPLY, b"\x10\x00" + b"A" * 47),
            (0.0, tr.RecordKind.FEATURE_REQUEST, request),
            (0.0, tr.RecordKind.FEATURE_REPLY, b"\x10\x01" + b"B" * 47),
            (0.1, tr.RecordKind.READ, b"\x01" * 49),
        ],
        device="psmove",
        packet=True,
    )
    replay = tr.ReplayTransport(path, speed=None)
    assert replay.get_feature_report(0x10, 49)[:2] == b"\x10\x00"
    assert replay.get_feature_report(0x10, 49)[:2] == b"\x10\x01"
    with pytest.raises(TransportError, match="no \\(further\\) reply to feature report 0x10"):
        replay.get_feature_report(0x10, 49)
    replay.write(b"\x06\x00\xff")
    assert replay.written == [b"\x06\x00\xff"]
    assert replay.read(0.0) == b"\x01" * 49


class EchoTransport(tr.Transport):
    description = "echo"
    packet = True

    def __init__(self):
        self.queue = [b"r1", b"", b"r2"]

    def read(self, timeout_s):
        if not self.queue:
            raise DeviceDisconnected("echo: gone")
        return self.queue.pop(0)

    def write(self, data):
        pass

    def get_feature_report(self, report_id, length):
        return bytes([report_id]) + b"\x00" * (length - 1)


def test_tapped_transport_keeps_both_directions(tmp_path):
    writer = tr.CaptureWriter(tmp_path / "t.lkcap", device="psmove", packet=True)
    tapped = tr.TappedTransport(EchoTransport(), writer)
    tapped.write(b"\x06\x00\xff\x00\x00\x00\x00\x00\x00")
    assert tapped.get_feature_report(0x10, 4) == b"\x10\x00\x00\x00"
    assert [tapped.read(0.1) for _ in range(3)] == [b"r1", b"", b"r2"]
    with pytest.raises(DeviceDisconnected):
        tapped.read(0.1)
    writer.close()
    kinds = [(r.kind, r.payload) for r in tr.read_capture(tmp_path / "t.lkcap").records]
    assert kinds == [
        (tr.RecordKind.WRITE, b"\x06\x00\xff\x00\x00\x00\x00\x00\x00"),
        (tr.RecordKind.FEATURE_REQUEST, struct.pack("<BH", 0x10, 4)),
        (tr.RecordKind.FEATURE_REPLY, b"\x10\x00\x00\x00"),
        (tr.RecordKind.READ, b"r1"),
        (tr.RecordKind.READ, b"r2"),  # a timeout is not a record
        (tr.RecordKind.DISCONNECT, b"echo: gone"),
    ]


def _fake_hid(monkeypatch, entries):
    module = types.SimpleNamespace(
        enumerate=lambda vid, pid: [e for e in entries if e["vendor_id"] == vid], device=None
    )
    monkeypatch.setitem(sys.modules, "hid", module)


def test_no_device_found_says_what_was_looked_for_and_gives_the_udev_rule(monkeypatch):
    _fake_hid(monkeypatch, [])
    with pytest.raises(DeviceNotFound) as error:
        tr.find_hid("psmove", 0x054C, (0x03D5, 0x0C5E))
    message = str(error.value)
    assert "no psmove HID device 054c:03d5 or 054c:0c5e found" in message
    assert 'KERNELS=="0005:054C:03D5.*"' in message and "/etc/udev/rules.d/99-limbkit-psmove.rules" in message
    assert "udevadm control --reload-rules" in message


def test_hid_devices_are_picked_by_index_or_serial(monkeypatch):
    def entry(pid, serial):
        return {
            "path": f"/dev/hidraw{serial[-1]}".encode(),
            "vendor_id": 0x057E,
            "product_id": pid,
            "serial_number": serial,
            "product_string": "Nintendo RVL-CNT-01",
            "interface_number": 0,
        }

    _fake_hid(monkeypatch, [entry(0x0306, "aa:00"), entry(0x0330, "aa:01"), entry(0x1234, "aa:02")])
    assert tr.find_hid("wiimote", 0x057E, (0x0306, 0x0330), index=1).serial_number == "aa:01"
    assert tr.find_hid("wiimote", 0x057E, (0x0306, 0x0330), serial="AA:00").product_id == 0x0306
    with pytest.raises(DeviceNotFound, match="only 2 wiimote HID device .* found, device number 3 was asked for"):
        tr.find_hid("wiimote", 0x057E, (0x0306, 0x0330), index=2)


def test_serial_transport_reads_what_a_pseudo_terminal_sends():
    master, slave = os.openpty()
    tty.setraw(slave)
    try:
        port = tr.SerialTransport(os.ttyname(slave), 115200)
        assert port.packet is False and "115200 Bd" in port.description
        assert port.read(0.05) == b""
        os.write(master, bytes(range(256)))
        received = b""
        deadline = time.monotonic() + 60.0  # only against a hang
        while len(received) < 256 and time.monotonic() < deadline:
            received += port.read(0.5)
        assert received == bytes(range(256))  # all arrived, and raw mode translated no byte
        port.write(b"\xfa\xff\x30\x00\xd1")
        assert os.read(master, 5) == b"\xfa\xff\x30\x00\xd1"
        port.set_baudrate(460800)
        assert port.baudrate == 460800
        port.close()
        port.close()
    finally:
        os.close(master)
        os.close(slave)


def test_a_missing_serial_port_is_named():
    with pytest.raises(DeviceNotFound, match="cannot open serial port /dev/limbkit-no-such-port"):
        tr.SerialTransport("/dev/limbkit-no-such-port")
