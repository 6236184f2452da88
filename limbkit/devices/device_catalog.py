"""The devices ``limbkit record`` knows: the ``--device`` specifications (help text) and the HID devices' USB ids.

Constants only, so that the command line can show them without loading the recorder.
"""

HID_IDS = {
    "psmove": (0x054C, (0x03D5, 0x0C5E)),
    "wiimote": (0x057E, (0x0306, 0x0330)),
}
"""USB vendor id and product ids of each HID device kind."""

DEVICE_HELP = """\
Devices (--device, repeat for several):
  psmove[:SERIAL][,calibration=FILE|none]
                         a PS Move over Bluetooth (hidapi); SERIAL picks one controller by its address.
                         Its calibration is read over USB: pair it, or give psmoveapi's cached
                         ~/.psmoveapi/<address>.calibration file; 'none' records without it
  wiimote[:SERIAL]       a Wii Remote (+ MotionPlus) over Bluetooth (hidapi; unbind hid-wiimote first)
  mtx:PORT[,baud=N]      an Xsens MTx on a serial port, e.g. mtx:/dev/ttyUSB0 (baud rate detected if not given)
  xbus:PORT[,baud=N]     an Xsens Xbus Master and the MTx behind it: one recording, one tracked point per MTx
  replay:FILE.lkcap      play back a capture (sourcedata/*_capture.lkcap) in real time
  sim-mtx[:OPTIONS]      the MTx twin on a pseudo-terminal (simulated data)
  sim-xbus[:OPTIONS]     an Xbus Master twin with mts=N MTx (default 4) on a pseudo-terminal (simulated data)
  sim-psmove[:OPTIONS]   the PS Move twin (simulated data); model=ZCM2 for the PS4 controller
  sim-wiimote[:OPTIONS]  the Wii Remote + MotionPlus twin (simulated data)
Twin options: seed=N, corrupt=FRACTION (sim-mtx, sim-xbus: bytes replaced at random), disconnect=SECONDS."""

__all__ = ["DEVICE_HELP", "HID_IDS"]
