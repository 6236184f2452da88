"""The Xbus Master twin: a simulated Xbus Master with several MTx behind it, on a pseudo-terminal."""

from __future__ import annotations

import struct

from limbkit.devices import xsens
from limbkit.devices.twins.source import sample_at, twin_recording
from limbkit.devices.twins.xsens.mtx import (
    DEFAULT_FIRMWARE,
    DEFAULT_PRODUCT_CODE,
    ERROR_INVALID_MESSAGE,
    ERROR_INVALID_PARAMETER,
    MEASUREMENT_MIDS,
    MTxTwin,
)
from limbkit.devices.twins.xsens.samples import mtdata_sample

DEFAULT_MASTER_DEVICE_ID = 0x00100321
"""An Xbus Master-type device id (type nibble 0x1, ``CMT_DID_TYPEH_XM``); a twin value, not a real unit's."""
DEFAULT_MASTER_PRODUCT_CODE = "XM-TWIN"
"""ReqProductCode answer of the master twin (a twin label, not an Xsens product code)."""


def default_mt_device_ids(mts: int) -> tuple[int, ...]:
    """The MTx device ids of a default :class:`XbusMasterTwin`: 0x00300201, 0x00300202, ... in bus order."""
    return tuple(0x00300201 + i for i in range(mts))


class XbusMasterTwin(MTxTwin):
    """An Xbus Master with ``mts`` MTx behind it, on a pseudo-terminal (like :class:`MTxTwin`, whose life cycle,
    pacing, corruption and baud-rate emulation it shares).

    The dialogue it answers:

    * BID 0xFF (the master): GoToConfig, GoToMeasurement, WakeUpAck, Reset, ReqDID (the master's id, type
      nibble 0x1), ReqProductCode, ReqFWRev, Req/Set Period, OutputSkipFactor, Baudrate, ErrorMode, and
      ReqConfiguration: the master block and one 20-byte block per MT in bus order (PROTOCOLS.md 3.2) whose
      data length is the MT's block in the master's MTData, i.e. its layout without a sample counter (the
      master sends one counter for all) [unverified: what a real master reports]. SetOutputMode /
      SetOutputSettings sent to 0xFF are applied to every MT (a twin convention [unverified]); ReqDataLength
      to 0xFF gives the master MTData length. Anything else gets Error 0x04.
    * BID 1..N (the MT at that bus id, through the master): ReqDID, ReqProductCode, ReqFWRev, Req/Set
      OutputMode and OutputSettings (validated as :class:`MTxTwin` does), ReqDataLength (the MT's block
      length); replies and errors carry the MT's bus id [unverified: a real master may answer with BID
      0xFF]. Other MIDs get Error 0x04 from that bus id; a bus id without an MT gets no answer.

    In measurement it sends one master MTData (BID 0xFF) per output period: a u16 sample counter, then each
    MT's block in bus order without a counter of its own (PROTOCOLS.md 3.4,
    :func:`~limbkit.devices.xsens.encode_master_mtdata`), in the configured real format (float32 by default).

    Values: MT ``i`` (bus id 1..N) plays ``recordings[i - 1]``, by default
    ``twin_recording("mtx", tracksys=f"mtx{i}", seed=seed + i - 1)``: the same simulated six-position session
    seen by units with different simulated sensor errors and noise (so the MTs' values differ, and MT 1 of
    seed 0 plays seed 0 like a default :class:`MTxTwin`). Message ``k`` carries sample ``k`` of every
    recording (:func:`~limbkit.devices.twins.source.sample_at`).

    Parameters
    ----------
    mts : int
        Number of MTx behind the master (1..254; the paper's static test used 4).
    recordings : sequence of Recording, optional
        One per MT, in bus order; default above.
    seed : int
        Seed of MT 1's default recording (MT ``i`` uses ``seed + i - 1``).
    device_id : int
        The master's device id (ReqDID to 0xFF); give an MT-type id to emulate a wrongly identified device.
    mt_device_ids : sequence of int, optional
        The MTs' device ids, bus order (default :func:`default_mt_device_ids`).
    config_data_lengths : dict, optional
        ``{bus_id: length}``: data lengths to report in ReqConfiguration instead of the true ones (to test
        the reader's check).
    **options
        As :class:`MTxTwin`: ``corrupt_fraction``, ``corruption_seed``, ``realtime``, ``disconnect_after_s``,
        ``counter_start``, ``baudrate``, ``measuring_at_start``, ``silent``, ``output_mode``,
        ``output_settings`` (the initial setting of every MT), ``period``, ``skip_factor`` (the master's),
        ``product_code``, ``firmware`` (the master's answers), ``clock``.

    Attributes
    ----------
    sent : list of (int, list of MTDataSample)
        Every master MTData put on the wire, in order: its counter and, per MT in bus order, the decoded
        (uncorrupted) block (``sample_counter`` None).
    requests : list of int
        MIDs of the host messages received, in order; :attr:`addressed` has their BIDs alongside.
    mt_output_modes, mt_output_settings : list of int
        The current output mode and settings of each MT, bus order.
    """

    def __init__(
        self,
        mts: int = 4,
        recordings=None,
        *,
        seed: int = 0,
        device_id: int = DEFAULT_MASTER_DEVICE_ID,
        mt_device_ids=None,
        config_data_lengths: dict[int, int] | None = None,
        product_code: str = DEFAULT_MASTER_PRODUCT_CODE,
        **options,
    ) -> None:
        if not 1 <= mts <= 254:
            raise ValueError(f"mts must be in 1..254 (bus ids 1..N), got {mts}")
        if "config_data_length" in options or "recording" in options:
            raise TypeError("XbusMasterTwin takes config_data_lengths and recordings (one per MT)")
        if any(key in options for key in ("task", "segment", "run", "epoch")):
            raise TypeError("XbusMasterTwin plays the six-position session only (an arm task: MTxTwin(task=...))")
        if recordings is None:
            # MT 1 is asked for exactly as MTxTwin asks (tracksys defaults to "mtx1"): the cache serves both
            recordings = [twin_recording("mtx", seed=seed)] + [
                twin_recording("mtx", tracksys=f"mtx{i}", seed=seed + i - 1) for i in range(2, mts + 1)
            ]
        recordings = list(recordings)
        if len(recordings) != mts:
            raise ValueError(f"{len(recordings)} recordings for {mts} MTs")
        mt_device_ids = default_mt_device_ids(mts) if mt_device_ids is None else tuple(int(d) for d in mt_device_ids)
        if len(mt_device_ids) != mts:
            raise ValueError(f"{len(mt_device_ids)} MT device ids for {mts} MTs")
        super().__init__(recordings[0], seed=seed, device_id=device_id, product_code=product_code, **options)
        self.mts = mts
        self.recordings = recordings
        self.mt_device_ids = mt_device_ids
        self.config_data_lengths = dict(config_data_lengths or {})
        self.mt_output_modes = [self.output_mode] * mts
        self.mt_output_settings = [self.output_settings] * mts
        self.mt_product_code = DEFAULT_PRODUCT_CODE
        self.mt_firmware = DEFAULT_FIRMWARE
        self.layouts = self._block_layouts()
        self.addressed: list[tuple[int, int]] = []
        self.sent: list[tuple[int, list[xsens.MTDataSample]]] = []  # type: ignore[assignment]
        # the host addresses the master (0xFF) and the MTs (their bus ids)
        self._parser = xsens.XbusStreamParser(bids=(xsens.BID_MASTER, *range(1, mts + 1)))

    def _block_layouts(self) -> list[xsens.MTDataLayout]:
        """Each MT's block in the master MTData: its layout without a counter."""
        return [
            xsens.mtdata_layout(mode, settings, sample_counter=False)
            for mode, settings in zip(self.mt_output_modes, self.mt_output_settings, strict=True)
        ]

    # -- measurement ---------------------------------------------------------------------------------------

    def _enter_measurement(self) -> None:
        self.layouts = self._block_layouts()
        self._measuring = True
        self._measurement_started = self._clock()
        self._next_due = self._measurement_started + self._output_interval_s()

    def _emit(self) -> None:
        counter = self.counter
        blocks = tuple(
            mtdata_sample(layout, sample_at(recording, self._index), None)
            for layout, recording in zip(self.layouts, self.recordings, strict=True)
        )
        payload = xsens.encode_master_mtdata(xsens.MasterMTData(counter, blocks), self.layouts)
        self.sent.append((counter, list(xsens.decode_master_mtdata(payload, self.layouts).samples)))
        self._put_measurement(xsens.encode_frame(xsens.MID.MTDATA, payload), counter)

    # -- dialogue ------------------------------------------------------------------------------------------

    def _receive(self, data: bytes) -> None:
        if not self._host_rate_matches():
            return
        for frame in self._parser.feed(data):
            self.requests.append(frame.mid)
            self.addressed.append((frame.bid, frame.mid))
            if self._measuring and (frame.bid != xsens.BID_MASTER or frame.mid not in MEASUREMENT_MIDS):
                continue
            if frame.bid == xsens.BID_MASTER:
                self._answer(frame)
            else:
                self._answer_mt(frame.bid, frame)

    def _answer(self, frame: xsens.XbusFrame) -> None:
        M = xsens.MID
        if frame.mid in (M.SET_OUTPUT_MODE, M.SET_OUTPUT_SETTINGS) and frame.data:
            # a setting sent to the master is applied to every MT (twin convention [unverified]); whether it is
            # valid is judged with MT 1's current settings, and the ack (or error) comes from the master
            if self._set_mt(1, frame, reply=False):
                for bus_id in range(2, self.mts + 1):
                    self._set_mt(bus_id, frame, reply=False)
                self._reply(frame.mid)
        elif frame.mid in (M.SET_OUTPUT_MODE, M.SET_OUTPUT_SETTINGS):
            self._answer_mt(1, frame, bid=xsens.BID_MASTER)  # a query: the MTs share one setting
        elif frame.mid == M.REQ_DATA_LENGTH:
            self._reply(frame.mid, struct.pack(">H", 2 + sum(layout.length for layout in self._block_layouts())))
        else:
            super()._answer(frame)

    def _answer_mt(self, bus_id: int, frame: xsens.XbusFrame, *, bid: int | None = None) -> None:
        """Answer a request addressed to the MT at ``bus_id``; the reply carries ``bid`` (default: bus id)."""
        if not 1 <= bus_id <= self.mts:
            return  # nothing at that address answers
        bid = bus_id if bid is None else bid
        M = xsens.MID
        mid, data, k = frame.mid, frame.data, bus_id - 1
        if mid == M.REQ_DID:
            self._reply(mid, struct.pack(">I", self.mt_device_ids[k]), bid=bid)
        elif mid == M.REQ_PRODUCT_CODE:
            self._reply(mid, self.mt_product_code.encode("ascii"), bid=bid)
        elif mid == M.REQ_FW_REV:
            self._reply(mid, bytes(self.mt_firmware), bid=bid)
        elif mid == M.SET_OUTPUT_MODE and not data:
            self._reply(mid, struct.pack(">H", self.mt_output_modes[k]), bid=bid)
        elif mid == M.SET_OUTPUT_SETTINGS and not data:
            self._reply(mid, struct.pack(">I", self.mt_output_settings[k]), bid=bid)
        elif mid in (M.SET_OUTPUT_MODE, M.SET_OUTPUT_SETTINGS):
            self._set_mt(bus_id, frame, reply=True)
        elif mid == M.REQ_DATA_LENGTH:
            self._reply(mid, struct.pack(">H", self._block_layouts()[k].length), bid=bid)
        else:
            self._error(ERROR_INVALID_MESSAGE, bid=bid)

    def _set_mt(self, bus_id: int, frame: xsens.XbusFrame, *, reply: bool) -> bool:
        """Apply SetOutputMode / SetOutputSettings to one MT; answer (ack or error) from its bus id when
        ``reply``, else only an error from the master. Returns whether it was applied.
        """
        k, bid = bus_id - 1, bus_id if reply else xsens.BID_MASTER
        if frame.mid == xsens.MID.SET_OUTPUT_MODE:
            if len(frame.data) != 2:
                self._error(ERROR_INVALID_MESSAGE, bid=bid)
                return False
            value = struct.unpack(">H", frame.data)[0]
            if not self._producible_mode(value, self.mt_output_settings[k]):
                self._error(ERROR_INVALID_PARAMETER, bid=bid)
                return False
            self.mt_output_modes[k] = value
        else:
            if len(frame.data) != 4:
                self._error(ERROR_INVALID_MESSAGE, bid=bid)
                return False
            value = struct.unpack(">I", frame.data)[0]
            if not self._valid_layout(self.mt_output_modes[k], value):
                self._error(ERROR_INVALID_PARAMETER, bid=bid)
                return False
            self.mt_output_settings[k] = value
        if reply:
            self._reply(frame.mid, bid=bid)
        return True

    def _current_layout(self) -> xsens.MTDataLayout:
        return self._block_layouts()[0]

    def configuration(self) -> xsens.Configuration:
        """The Configuration (0x0D) the master reports now: its block, then one per MT in bus order."""
        devices = tuple(
            xsens.DeviceConfiguration(device_id, self.config_data_lengths.get(bus_id, layout.length), mode, settings)
            for bus_id, (device_id, layout, mode, settings) in enumerate(
                zip(
                    self.mt_device_ids,
                    self._block_layouts(),
                    self.mt_output_modes,
                    self.mt_output_settings,
                    strict=True,
                ),
                start=1,
            )
        )
        return xsens.Configuration(
            master_device_id=self.device_id,
            sample_period=self.period,
            output_skip_factor=self.skip_factor,
            syncin_mode=0,
            syncin_skip_factor=0,
            syncin_offset=0,
            date=b"20200101",
            time=b"12000000",
            devices=devices,
        )
