"""Plotting helpers for the notebooks: the arm in 3D as an animation that plays in a rendered report.

matplotlib is imported by the functions, not at import time. An animation is returned as an HTML string
(``FuncAnimation.to_jshtml``): every frame is embedded as an image, so the frames are downsampled
(``max_frames``) and the figure kept small to keep notebooks light.
"""

from __future__ import annotations

import hashlib
import re
import tempfile
from pathlib import Path

import numpy as np


def _positions(name: str, values, n: int | None = None) -> np.ndarray:
    values = np.asarray(values, dtype=float)
    if values.ndim != 2 or values.shape[1] != 3:
        raise ValueError(f"{name} must be an (N, 3) position series, got shape {values.shape}")
    if n is not None and len(values) != n:
        raise ValueError(f"{name} has {len(values)} samples, the time base {n}")
    return values


def arm_animation(
    time_s,
    elbow_m,
    wrist_m,
    *,
    shoulder_m=None,
    max_frames: int = 40,
    interval_ms: int = 100,
    title: str = "",
    labels=("x", "y", "z"),
    trace: bool = True,
    size_in: float = 3.6,
):
    """A matplotlib ``FuncAnimation`` of the shoulder-elbow-wrist chain in 3D.

    Parameters
    ----------
    time_s : (N,) array_like
        Sample times, s.
    elbow_m, wrist_m : (N, 3) array_like
        Joint positions in one frame (e.g. the trunk frame), m.
    shoulder_m : (3,) or (N, 3) array_like, optional
        The shoulder (the origin by default).
    max_frames : int
        Frames kept (evenly spaced samples).
    interval_ms : int
        Time between frames when played.
    trace : bool
        Draw the wrist's path up to the current frame.

    Returns
    -------
    matplotlib.animation.FuncAnimation
        The figure is closed (so a notebook does not show it twice); use :func:`animation_html`.
    """
    # matplotlib loads when a figure is drawn, not with the module.
    import matplotlib.pyplot as plt
    from matplotlib import animation
    from matplotlib.ticker import MaxNLocator

    time_s = np.asarray(time_s, dtype=float)
    n = len(time_s)
    elbow = _positions("elbow_m", elbow_m, n)
    wrist = _positions("wrist_m", wrist_m, n)
    shoulder = np.broadcast_to(np.zeros(3) if shoulder_m is None else np.asarray(shoulder_m, float), (n, 3))
    frames_index = np.unique(np.linspace(0, n - 1, max(2, min(int(max_frames), n))).round().astype(int))
    points = np.concatenate([shoulder, elbow, wrist])
    centre = 0.5 * (points.max(axis=0) + points.min(axis=0))
    half = 0.5 * float(np.max(points.max(axis=0) - points.min(axis=0))) + 0.02

    figure = plt.figure(figsize=(size_in, size_in), dpi=72)
    axes = figure.add_subplot(projection="3d")
    axes.set_xlim(centre[0] - half, centre[0] + half)
    axes.set_ylim(centre[1] - half, centre[1] + half)
    axes.set_zlim(centre[2] - half, centre[2] + half)
    axes.set_xlabel(f"{labels[0]} (m)", fontsize=7)
    axes.set_ylabel(f"{labels[1]} (m)", fontsize=7)
    axes.set_zlabel(f"{labels[2]} (m)", fontsize=7)
    # Few ticks and no grid: every frame is embedded, and each drawn line costs bytes in every frame.
    for axis in (axes.xaxis, axes.yaxis, axes.zaxis):
        axis.set_major_locator(MaxNLocator(3))
        axis.set_tick_params(labelsize=6)
    axes.grid(False)
    (arm_line,) = axes.plot([], [], [], "o-", color="tab:blue", lw=2)
    (path_line,) = axes.plot([], [], [], "-", color="tab:orange", lw=1)
    heading = axes.set_title(title, fontsize=9)

    def draw(k):
        i = frames_index[k]
        chain = np.stack([shoulder[i], elbow[i], wrist[i]])
        arm_line.set_data(chain[:, 0], chain[:, 1])
        arm_line.set_3d_properties(chain[:, 2])
        if trace:
            path = wrist[: i + 1]
            path_line.set_data(path[:, 0], path[:, 1])
            path_line.set_3d_properties(path[:, 2])
        heading.set_text(f"{title}  t = {time_s[i]:.1f} s".strip())
        return arm_line, path_line

    movie = animation.FuncAnimation(figure, draw, frames=len(frames_index), interval=interval_ms, blit=False)
    plt.close(figure)
    return movie


def arm_animation_between(time_s, elbow_m, wrist_m, start_s: float, stop_s: float, **options):
    """:func:`arm_animation` of the samples from ``start_s`` to ``stop_s`` (both included); ``options`` as there."""
    time_s = np.asarray(time_s, dtype=float)
    keep = (time_s >= start_s) & (time_s <= stop_s)
    return arm_animation(time_s[keep], np.asarray(elbow_m)[keep], np.asarray(wrist_m)[keep], **options)


def animation_html(movie, *, fps: float = 10.0, dpi: float = 72.0, frame_format: str = "png") -> str:
    """The animation as self-contained HTML: matplotlib's JavaScript player with the frames embedded.

    Like ``FuncAnimation.to_jshtml``, but at a chosen resolution and frame format: a few lines in 3D are far
    smaller at a low resolution than at the notebook's savefig resolution.
    """
    from matplotlib.animation import HTMLWriter  # matplotlib loads when a figure is drawn, not with the module

    writer = HTMLWriter(fps=fps, embed_frames=True, default_mode="loop")
    writer.frame_format = frame_format
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "animation.html"
        movie.save(str(path), writer=writer, dpi=dpi)
        html = path.read_text(encoding="utf-8")
    return _stable_element_ids(html)


def _stable_element_ids(html: str) -> str:
    """Replace matplotlib's random element id (a uuid4) by one derived from the content.

    Re-running a notebook then leaves its committed output unchanged; two different animations on one page
    still get different ids.
    """
    random_ids = set(re.findall(r"_anim_img([0-9a-f]{32})", html))
    if len(random_ids) != 1:
        return html
    (random_id,) = random_ids
    stable = hashlib.sha256(html.replace(random_id, "").encode("utf-8")).hexdigest()[:32]
    return html.replace(random_id, stable)
