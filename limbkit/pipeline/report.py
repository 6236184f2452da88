"""The HTML reports of ``limbkit process``: one page per session and an index over sessions.

Self-contained pages, readable offline: figures are matplotlib PNGs embedded as base64, styles inline, no script
and no external asset. A session page shows the joint-angle traces of each arm with its repetitions shaded, the
range of motion per repetition, the quality flags of every sensor (gaps, saturation, magnetic disturbance,
calibration age), the alignment, and what was left out and why.
"""

from __future__ import annotations

import base64
import html
import io

import numpy as np

from limbkit.pipeline.session import PLANE_MIN_ELEVATION_DEG, session_stem

_STYLE = """
body { font-family: -apple-system, 'Segoe UI', Helvetica, Arial, sans-serif; margin: 2em auto; max-width: 70em;
       color: #222; line-height: 1.4; padding: 0 1em; }
h1 { font-size: 1.5em; } h2 { font-size: 1.2em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.92em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
th { background: #f2f2f2; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
.ok { color: #1a7f37; } .warning { color: #b35900; font-weight: bold; } .na { color: #777; }
.note { color: #555; font-size: 0.9em; } .synthetic { background: #fff3cd; padding: 0.4em 0.8em; }
img { max-width: 100%; }
"""

ANGLE_LABELS = {
    "shoulder_elevation": "shoulder elevation",
    "shoulder_plane": "plane of elevation",
    "shoulder_rotation": "axial rotation",
    "elbow_flexion": "elbow flexion",
    "elbow_carrying": "carrying angle",
    "elbow_pronation": "pronation",
}


def _e(value) -> str:
    return html.escape(str(value))


def _page(title: str, body: str) -> str:
    return (
        f'<!DOCTYPE html>\n<html lang="en">\n<head>\n<meta charset="utf-8">\n<title>{_e(title)}</title>\n'
        f"<style>{_STYLE}</style>\n</head>\n<body>\n{body}\n</body>\n</html>\n"
    )


def figure_png(fig) -> str:
    """A matplotlib figure as an ``<img>`` tag with the PNG inline (base64); closes the figure."""
    import matplotlib.pyplot as plt  # heavy: loaded with the first figure

    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=90, metadata={"Software": None})
    plt.close(fig)
    data = base64.b64encode(buffer.getvalue()).decode("ascii")
    return f'<img alt="figure" src="data:image/png;base64,{data}">'


def _number(value, digits: int = 1) -> str:
    if value is None or (isinstance(value, float) and not np.isfinite(value)):
        return "n/a"
    return f"{value:.{digits}f}"


def _table(header: list[str], rows: list[list[str]], numeric_from: int = 1) -> str:
    head = "".join(f"<th>{_e(h)}</th>" for h in header)
    body = []
    for row in rows:
        cells = "".join(
            f'<td class="num">{c}</td>' if i >= numeric_from else f"<td>{c}</td>" for i, c in enumerate(row)
        )
        body.append(f"<tr>{cells}</tr>")
    return f"<table><tr>{head}</tr>{''.join(body)}</table>"


def angle_figure(chain) -> str:
    """Traces of a chain's angles (shoulder and elbow panels), repetitions shaded, reference pose hatched."""
    # matplotlib is heavy: loaded when the first figure is drawn, not with the pipeline.
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    groups = [[k for k in chain.angles_rad if k.startswith(joint)] for joint in ("shoulder", "elbow")]
    groups = [g for g in groups if g]
    fig, axes = plt.subplots(
        len(groups), 1, figsize=(9, 2.6 * len(groups)), sharex=True, squeeze=False, layout="constrained"
    )
    for ax, names in zip(axes[:, 0], groups, strict=True):
        for name in names:
            values = np.degrees(chain.angles_rad[name])
            label = ANGLE_LABELS[name]
            if name in ("shoulder_plane", "shoulder_rotation") and "shoulder_elevation" in chain.angles_rad:
                # Undefined at zero elevation (gimbal lock): drawn only where the arm is raised.
                values = np.where(
                    np.degrees(chain.angles_rad["shoulder_elevation"]) >= PLANE_MIN_ELEVATION_DEG, values, np.nan
                )
                label += f" (elevation >= {PLANE_MIN_ELEVATION_DEG:g} deg)"
            ax.plot(chain.time_s, values, lw=1.2, label=label)
        for r in chain.repetitions:
            ax.axvspan(r["start_s"], r["end_s"], color="0.85" if r["repetition"] % 2 else "0.93", zorder=0)
        ax.axvspan(*chain.reference_s, color="tab:green", alpha=0.15, zorder=0)
        ax.set_ylabel("deg")
        ax.legend(loc="upper right", fontsize=8)
        ax.grid(True, lw=0.3)
    axes[-1, 0].set_xlabel("time (s); green: reference pose, grey: repetitions")
    axes[0, 0].set_title(f"{chain.label}: " + ", ".join(f"{s} ({seg})" for seg, s in chain.sensors.items()))
    return figure_png(fig)


def _flags_table(flags: dict) -> str:
    rows = []
    for tracksys, items in sorted(flags.items()):
        for flag in items:
            status = flag["status"]
            css = {"ok": "ok", "warning": "warning"}.get(status, "na")
            rows.append([_e(tracksys), _e(flag["name"]), f'<span class="{css}">{_e(status)}</span>', _e(flag["text"])])
    return _table(["sensor", "check", "status", "what was measured"], rows, numeric_from=99)


def _repetition_table(chain) -> str:
    if not chain.repetitions:
        return (
            '<p class="note">No repetitions found'
            + (f" ({_e('; '.join(chain.notes))})" if chain.notes else "")
            + ".</p>"
        )
    names = [k for k in chain.angles_rad if f"{k}_peak_deg" in chain.repetitions[0]]
    header = ["repetition", "start (s)", "end (s)", "SPARC"]
    for name in names:
        header += [f"{ANGLE_LABELS[name]} peak (deg)", f"{ANGLE_LABELS[name]} ROM (deg)"]
    rows = []
    for r in chain.repetitions:
        row = [str(r["repetition"]), _number(r["start_s"], 2), _number(r["end_s"], 2), _number(r["sparc"], 2)]
        for name in names:
            row += [_number(r[f"{name}_peak_deg"]), _number(r[f"{name}_arc_deg"])]
        rows.append(row)
    main = ANGLE_LABELS.get(chain.main_angle, chain.main_angle)
    return (
        f"<p>Repetitions of the {_e(main)} (peaks above the middle of its range); range of motion (ROM) of every "
        f"angle within each repetition; SPARC of the {_e(main)} speed.</p>" + _table(header, rows)
    )


def _alignment_table(chain) -> str:
    a = chain.alignment
    rows = [[_e(seg), _e(s), _number(np.degrees(a.tilt_correction_rad[seg]), 2)] for seg, s in chain.sensors.items()]
    method = getattr(chain, "alignment_method", "pose")
    requested = getattr(chain, "alignment_requested", "pose")
    if method == "functional":
        how = (
            f"Functional alignment: segment long axes from gravity in the static pose, rotation about them from "
            f"the elbow flexion axis fitted over the movements ({_e(chain.alignment_note)})."
        )
    elif requested == "pose":
        how = "Alignment from the static pose (thumb forward); functional alignment not requested (--alignment)."
    else:
        how = f"Alignment from the static pose (thumb forward): {_e(chain.alignment_note)}."
    if a.q_gt_segment is not None:
        heading = (
            "the sensors share no heading reference (a 6D estimate's heading is arbitrary), so each segment's "
            "trunk frame faces that segment's own heading in the pose"
        )
    else:
        heading = f"the segments disagree on the trunk heading by {np.degrees(a.heading_spread_rad):.2f} deg"
    return (
        f"<p>Static reference pose {chain.reference_s[0]:.2f}-{chain.reference_s[1]:.2f} s (arm hanging); "
        f"{heading}. {how}</p>"
        + _table(["segment", "sensor", "segment-axis correction from the nominal mounting (deg)"], rows, numeric_from=2)
    )


def _transfer_table(chain) -> str:
    """The per-task measures of a peg or bag session: one row per transfer, or why they were left out."""
    measures = getattr(chain, "task_measures", None) or {}
    if not measures:
        return ""
    if measures.get("status") != "computed":
        return f'<h3>Task measures</h3><p class="note">Transfers left out: {_e(measures.get("reason", ""))}.</p>'
    lengths = measures["segment_lengths_m"]
    rows = [
        [
            str(t["transfer"]),
            _number(t["start_s"], 2),
            _number(t["movement_time_s"], 2),
            _number(100 * t["path_length_m"], 1),
            _number(t["peak_speed_m_s"], 2),
            _number(t["sparc"], 3),
            _number(t["log_dimensionless_jerk"], 2),
        ]
        for t in chain.transfers
    ]
    return (
        f"<h3>Task measures</h3><p>{len(chain.transfers)} transfers of the wrist path (two-segment model, upper "
        f"arm {lengths['upperarm']:.3f} m, forearm {lengths['forearm']:.3f} m, from "
        f"{_e(measures.get('segment_lengths_source', 'given'))}).</p>"
        + _table(["transfer", "start (s)", "movement time (s)", "path (cm)", "peak speed (m/s)", "SPARC", "LDLJ"], rows)
    )


def session_html(result, flags: dict, files: list[str]) -> str:
    """The report page of one processed session (:class:`limbkit.pipeline.session.SessionResult`)."""
    stem = session_stem(result.subject, result.task, result.session, result.run)
    parts = [f"<h1>{_e(stem)}</h1>"]
    if result.synthetic:
        parts.append(
            f'<p class="synthetic">SIMULATED data ({_e(result.synthetic.get("generator", "limbkit.sim"))}, '
            f"seed {_e(result.synthetic.get('seed', 'n/a'))}): not a recording of a person.</p>"
        )
    parts.append(
        f"<p>Task <b>{_e(result.task)}</b>; acquisition {_e(result.acq_time or 'n/a')}; orientation "
        f"estimator <b>{_e(result.estimator)}</b>.</p>"
    )
    rows = []
    for tracksys, s in sorted(result.sensors.items()):
        rows.append(
            [
                _e(tracksys),
                _e(s.device),
                _e(s.placement.text() if s.placement else "none"),
                _e(s.placement_source or ""),
                _e(s.magnetometer),
                _e(s.rest_note),
            ]
        )
    parts.append(
        "<h2>Sensors</h2>"
        + _table(["sensor", "device", "placement", "from", "magnetometer", "rest"], rows, numeric_from=99)
    )
    for chain in result.chains:
        parts.append(f"<h2>Joint angles: {_e(chain.label)} ({_e(chain.side)} arm)</h2>")
        parts.append(angle_figure(chain))
        parts.append(_repetition_table(chain))
        parts.append(_alignment_table(chain))
        parts.append(_transfer_table(chain))
        if chain.notes:
            parts.append('<p class="note">' + "<br>".join(_e(n) for n in chain.notes) + "</p>")
    if not result.chains:
        parts.append("<h2>Joint angles</h2><p>None: see below.</p>")
    parts.append("<h2>Quality flags</h2>" + _flags_table(flags))
    if result.skipped:
        parts.append(
            "<h2>Left out</h2><ul>" + "".join(f"<li><b>{_e(w)}</b>: {_e(r)}</li>" for w, r in result.skipped) + "</ul>"
        )
    parts.append("<h2>Files</h2><ul>" + "".join(f"<li>{_e(f)}</li>" for f in files) + "</ul>")
    return _page(f"limbkit session report {stem}", "\n".join(parts))


def index_html(rows: list[dict], *, title: str = "limbkit process") -> str:
    """The index over sessions: ``rows`` hold ``stem``, ``report`` (relative link), ``task``, ``status``,
    ``arms``, ``repetitions``, ``warnings`` and ``note``.
    """
    table_rows = []
    for row in rows:
        link = f'<a href="{_e(row["report"])}">{_e(row["stem"])}</a>' if row.get("report") else _e(row["stem"])
        warnings = row.get("warnings", 0)
        table_rows.append(
            [
                link,
                _e(row.get("task", "")),
                _e(row.get("status", "")),
                _e(row.get("arms", "")),
                _e(row.get("repetitions", "")),
                f'<span class="{"warning" if warnings else "ok"}">{warnings}</span>',
                _e(row.get("note", "")),
            ]
        )
    synthetic = any(row.get("synthetic") for row in rows)
    body = [f"<h1>{_e(title)}</h1>"]
    if synthetic:
        body.append('<p class="synthetic">Some sessions hold SIMULATED data (marked in their reports).</p>')
    body.append(
        _table(
            ["session", "task", "status", "arms", "repetitions (main angle: mean peak)", "quality warnings", "note"],
            table_rows,
            numeric_from=99,
        )
    )
    return _page(title, "\n".join(body))
