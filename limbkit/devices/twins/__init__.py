"""Device twins: simulated devices that speak the real protocols, byte for byte (their data are SIMULATED).

* :class:`limbkit.devices.twins.xsens.MTxTwin` -- an Xsens MTx on a real pseudo-terminal (``os.openpty``): it
  answers the Xbus configuration dialogue and streams legacy MTData, so ``pyserial`` reads a real serial device;
  :class:`limbkit.devices.twins.xsens.XbusMasterTwin` does the same for an Xbus Master with several MTx.
* :class:`limbkit.devices.twins.psmove.PSMoveTwin` -- a PS Move behind the HID transport interface (input
  report 0x01, calibration feature report 0x10, LED report 0x06).
* :class:`limbkit.devices.twins.wiimote.WiimoteTwin` -- a Wii Remote with MotionPlus behind the HID transport
  interface (reporting modes, memory reads and writes, MotionPlus activation, status reports).

Each plays :func:`limbkit.devices.twins.source.twin_recording` of its device and keeps in ``sent`` what it put
on the wire. No kernel HID emulation is available to the project, so the HID twins are transports, not
``/dev/hidraw`` nodes; the readers above them are the ones used with real hardware.
"""

from __future__ import annotations

TWIN_OPTIONS = {"seed": int, "corrupt": float, "disconnect": float, "model": str, "mts": int}


def open_twin(kind: str, **options):
    """Start a twin for ``limbkit record --device sim-<kind>[:options]``.

    Options (strings, as typed on the command line): ``seed`` (the simulated unit), ``corrupt`` (MTx: fraction
    of bytes replaced at random), ``disconnect`` (seconds of streaming after which the twin goes away), ``model``
    (PS Move: ``ZCM1`` or ``ZCM2``), ``mts`` (Xbus Master: number of MTx behind it, default 4).

    Returns
    -------
    (twin, transport, cleanup)
        The twin, the transport a reader uses (for the MTx a :class:`~limbkit.devices.transport.SerialTransport`
        on the pseudo-terminal), and a function that stops the twin.
    """
    unknown = sorted(set(options) - set(TWIN_OPTIONS))
    if unknown:
        raise ValueError(f"unknown twin option(s) {unknown}; known: {sorted(TWIN_OPTIONS)}")
    values = {}
    for key, text in options.items():
        try:
            values[key] = TWIN_OPTIONS[key](text)
        except ValueError:
            raise ValueError(f"twin option {key}={text!r} is not a {TWIN_OPTIONS[key].__name__}") from None
    seed = values.get("seed", 0)
    disconnect = values.get("disconnect")
    if kind == "mtx":
        from limbkit.devices.transport import SerialTransport
        from limbkit.devices.twins.xsens import MTxTwin

        if "model" in values:
            raise ValueError("option 'model' applies to sim-psmove only")
        twin = MTxTwin(seed=seed, corrupt_fraction=values.get("corrupt", 0.0), realtime=True,
                       disconnect_after_s=disconnect)
        twin.start()
        return twin, SerialTransport(twin.port), twin.stop
    if kind == "xbus":
        from limbkit.devices.transport import SerialTransport
        from limbkit.devices.twins.xsens import XbusMasterTwin

        if "model" in values:
            raise ValueError("option 'model' applies to sim-psmove only")
        twin = XbusMasterTwin(values.get("mts", 4), seed=seed, corrupt_fraction=values.get("corrupt", 0.0),
                              realtime=True, disconnect_after_s=disconnect)
        twin.start()
        return twin, SerialTransport(twin.port), twin.stop
    if "mts" in values:
        raise ValueError("option 'mts' applies to sim-xbus only")
    if "corrupt" in values:
        raise ValueError("option 'corrupt' applies to sim-mtx and sim-xbus only (a HID report arrives whole or "
                         "not at all)")
    if kind == "psmove":
        from limbkit.devices.twins.psmove import PSMoveTwin

        twin = PSMoveTwin(seed=seed, model=values.get("model", "ZCM1"), realtime=True,
                          disconnect_after_s=disconnect)
        return twin, twin, twin.close
    if kind == "wiimote":
        from limbkit.devices.twins.wiimote import WiimoteTwin

        if "model" in values:
            raise ValueError("option 'model' applies to sim-psmove only")
        twin = WiimoteTwin(seed=seed, realtime=True, disconnect_after_s=disconnect)
        return twin, twin, twin.close
    raise ValueError(f"no twin for '{kind}'; twins: sim-mtx, sim-xbus, sim-psmove, sim-wiimote")


__all__ = ["open_twin", "TWIN_OPTIONS"]
