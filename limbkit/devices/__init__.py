"""Device acquisition: pure decoders and encoders for the devices of Bai et al. (2020).

One module per device, each turning bytes (or exported text files) into typed samples and back, with no I/O
other than reading the file a caller names:

* :mod:`limbkit.devices.psmove` -- Sony PlayStation Move (CECH-ZCM1 and ZCM2): input report 0x01, the
  calibration feature report 0x10, the LED/rumble output report 0x06.
* :mod:`limbkit.devices.wiimote` -- Nintendo Wii Remote and Wii MotionPlus: input reports 0x20-0x37, output
  reports, EEPROM accelerometer calibration, MotionPlus activation, payload and calibration block.
* :mod:`limbkit.devices.xsens` -- Xsens MTx: Xbus framing, configuration messages, legacy MTData (0x32),
  MTData2 (0x36) items, an incremental stream parser, and the MT Manager text export.
* :mod:`limbkit.devices.phone` -- smartphone exports: Sensor Logger, phyphox, HyperIMU, tyrex Android text.

Live acquisition sits on top of them:

* :mod:`limbkit.devices.transport` -- HID (``hidapi``), serial (``pyserial``), capture files and their replay.
* :mod:`limbkit.devices.reader` -- the reader interface; :mod:`~limbkit.devices.psmove_reader`,
  :mod:`~limbkit.devices.wiimote_reader` and :mod:`~limbkit.devices.xsens_reader` hold each device's dialogue.
* :mod:`limbkit.devices.twins` -- simulated devices that speak the real protocols (their data are simulated).
* :mod:`limbkit.devices.recorder` -- ``limbkit record``: the session; :mod:`~limbkit.devices.device_specs` opens
  the ``--device`` specifications, :mod:`~limbkit.devices.recording_files` writes one device's files as they
  arrive, :mod:`~limbkit.devices.repair` is ``limbkit repair``.

Every decoder signals malformed input with :class:`DecodeError` (a ``ValueError``) and nothing else.
The byte layouts, and the reference implementation each comes from, are in the project's PROTOCOLS.md design
note. Submodules are imported on demand (``from limbkit.devices import xsens``), so importing this package is
cheap.
"""

from limbkit.devices.errors import DecodeError, DeviceDisconnected, DeviceNotFound, DeviceProtocolError, TransportError

__all__ = ["DecodeError", "TransportError", "DeviceNotFound", "DeviceDisconnected", "DeviceProtocolError"]
