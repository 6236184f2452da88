"""A live view of a recording in Jupyter: the latest samples of every device, redrawn as they arrive."""

from __future__ import annotations

import collections
import re
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from matplotlib.figure import Figure


def _snapshot(samples: collections.deque) -> list:
    """A copy of a deque another thread appends to (copying can meet an append; then it is tried again)."""
    for _ in range(10):
        try:
            return list(samples)
        except RuntimeError:
            continue
    return []


class LivePlot:
    """A live view for Jupyter: the last ``window_s`` seconds of one quantity of every device, redrawn in place.

    ``record(devices, 60, out, on_update=LivePlot("acc"))`` in a notebook shows one panel per device with its
    x, y, z channels against the recording's time (s), in the channel's units (raw counts for the PS Move and
    the Wii Remote).
    """

    def __init__(self, kind: str = "acc", window_s: float = 10.0) -> None:
        self.kind, self.window_s = kind, window_s
        self.figure: Figure | None = None
        self._handle: Any = None

    def __call__(self, runs: list) -> None:
        """Redraw the panels from the :class:`~limbkit.devices.recorder.DeviceRun` list of a recording."""
        import matplotlib.pyplot as plt  # a live view is optional; the recorder itself never needs matplotlib

        shown = [r for r in runs if r.writer is not None]
        if not shown:
            return
        if self.figure is None:
            self.figure, axes = plt.subplots(len(shown), 1, figsize=(9, 2.2 * len(shown)), squeeze=False, sharex=True)
            plt.close(self.figure)  # drawn through display(), not by the notebook's inline backend
        for ax, run in zip(self.figure.axes, shown, strict=False):
            ax.clear()
            names = run.writer.names
            pattern = re.compile(rf"_{self.kind}(_[a-z]+)?$")
            columns = [j for j, n in enumerate(names) if pattern.search(n)]
            points = {run.writer.channels["tracked_point"].iloc[j] for j in columns}
            recent = _snapshot(run.writer.recent)
            if recent and columns:
                end = recent[-1][0]
                recent = [(t, row) for t, row in recent if t >= end - self.window_s]
                times = [t for t, _ in recent]
                for j in columns:
                    label = names[j].rsplit("_", 1)[-1] if len(points) == 1 else names[j]
                    ax.plot(times, [row[j] for _, row in recent], lw=0.8, label=label)
                ax.legend(loc="upper left", fontsize=7)
            unit = run.writer.channels["units"].iloc[columns[0]] if columns else "n/a"
            raw = run.writer.channels["raw_units"].iloc[columns[0]] if columns else "n/a"
            ax.set_ylabel(f"{self.kind} [{unit if unit != 'n/a' else raw}]")
            ax.set_title(
                f"{run.tracksys} ({run.device.kind})" + (" SIMULATED" if run.device.simulated else ""), fontsize=9
            )
        self.figure.axes[-1].set_xlabel("time since start [s]")
        try:
            from IPython.display import display  # present only in a notebook
        except ImportError:
            return
        if self._handle is None:
            self._handle = display(self.figure, display_id=True)
        else:
            self._handle.update(self.figure)


__all__ = ["LivePlot"]
