"""The summary that judges: every number of the paper beside limbkit's interval, with a verdict.

``reports/summary.md`` and ``reports/index.html`` (:func:`write_summary`) hold one compact table with a row per
number of the paper (:mod:`limbkit.paper`): the experiment, where in the paper, the metric, the paper's value,
limbkit's result and its 95 % interval, the verdict, the kind of data and its provenance. A synthetic result is a
distribution over the seeds of the twin (:mod:`limbkit.study`: seed 0 is the published notebooks' run, the others
the seed study); a real result is one value.

The verdict (:func:`judge`) is one of:

* ``inside``: the paper's value, widened by its printed SD and by the row's tolerance, overlaps limbkit's 95 %
  interval; for a bound of the paper ("within 5 deg"), limbkit's upper end is within the bound;
* ``outside``: not inside; the row links to its explanation (:data:`EXPLANATIONS`);
* ``by construction``: the twin was given the paper's number as an input (a target angle, a layout), so the row
  measures nothing of the paper: it is shown, never counted as agreement (:data:`BY_CONSTRUCTION`);
* ``different experiment``: limbkit's number comes from another experiment than the paper's (other data,
  another motion), so agreement is not expected (:data:`DIFFERENT_EXPERIMENT`);
* ``not reproduced``: nothing recorded.

The tolerance of a row is half a unit of the paper's last printed digit (the paper's rounding), unless
:data:`TOLERANCES` states another with its reason.
"""

from __future__ import annotations

import base64
import html
import io
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

from limbkit import paper as _paper
from limbkit import study as _study
from limbkit.provenance import provenance, provenance_line
from limbkit.results import collect_results, format_value, output_path, results_provenance

INSIDE, OUTSIDE, BY_CONSTRUCTION_VERDICT, DIFFERENT, NOT_REPRODUCED = (
    "inside",
    "outside",
    "by construction",
    "different experiment",
    "not reproduced",
)
VERDICTS = (INSIDE, OUTSIDE, BY_CONSTRUCTION_VERDICT, DIFFERENT, NOT_REPRODUCED)

Key = tuple[str, str, str]

BOUNDS: frozenset[Key] = frozenset(
    {
        # The MTx's datasheet accuracies the paper quotes are maxima ("static error <= 0.5 deg roll/pitch, 1 deg yaw").
        ("E3", "static_error_roll", "mtx"),
        ("E3", "static_error_pitch", "mtx"),
        ("E3", "static_error_yaw", "mtx"),
        ("E6", "elbow_extension_rom_difference", "phone"),
        ("E6", "orientation_error_roll_pitch", "phone"),
        ("E6", "orientation_error_yaw", "phone"),
        ("E7", "baseline_wander", "mtx"),
        ("E7", "baseline_wander", "psmove"),
        ("E7", "position_error_over_10cm", "psmove"),
        ("E8", "bag_transfer_difference", "psmove"),
    }
)
"""Numbers the paper gives as bounds ("within 5 deg", "+-1 cm"): limbkit agrees when it stays within them."""

BY_CONSTRUCTION: dict[Key, str] = {
    (
        "E5",
        "shoulder_abduction_rom_healthy",
        "mtx",
    ): "input, not a test: the twin's healthy abduction is planned to the paper's 140 deg (sim/arm.py), each cycle "
    "drawn around it with the cycle-to-cycle spread measured on WISE (3.5 deg); the row measures how well the "
    "MTx and the two-segment model recover the plan, not the paper's subject",
    (
        "E5",
        "shoulder_abduction_rom_healthy",
        "psmove",
    ): "input, not a test: the Move reads the twin's planned 140 deg; its agreement with the paper's 138 deg "
    "follows from the input. The test is the Move-MTx difference (shoulder_abduction_rom_difference)",
    (
        "E5",
        "shoulder_abduction_rom_patient",
        "mtx",
    ): "input, not a test: the twin's patient is planned to about 29 deg, read off the paper's Fig. 6(c)",
    (
        "E6",
        "elbow_extension_rom",
        "mtx",
    ): "input, not a test: the twin's elbow is planned to the paper's 150 deg (cycles drawn around it with the "
    "spread measured on WISE, 1.8 deg)",
    (
        "E8",
        "bag_transfer_distance",
        "truth",
    ): "input, not a test: the twin's bag layout is the paper's 30 cm; the row checks the twin's own truth",
}
"""Rows where the twin's input is the paper's result, with the reason. Shown, never counted as agreement."""

DIFFERENT_EXPERIMENT: dict[Key, str] = {
    (
        "E6",
        "orientation_error_roll_pitch",
        "phone",
    ): "another experiment: real Nexus 5 recordings of the tyrex dataset (a phone carried by a walking person, "
    "Qualisys reference), not the paper's phone on a forearm against the MTx",
    (
        "E6",
        "orientation_error_yaw",
        "phone",
    ): "another experiment: real Nexus 5 recordings of the tyrex dataset (a phone carried by a walking person, "
    "Qualisys reference), not the paper's phone on a forearm against the MTx",
}
"""Rows whose limbkit number comes from another experiment than the paper's."""

TOLERANCES: dict[Key, tuple[float, str]] = {
    ("E3", "static_error_roll", "psmove"): (0.25, "the goniometer's stated accuracy (0.25 deg)"),
    ("E3", "static_error_pitch", "psmove"): (0.25, "the goniometer's stated accuracy (0.25 deg)"),
    ("E3", "static_error_yaw", "psmove"): (0.25, "the goniometer's stated accuracy (0.25 deg)"),
    ("E3", "static_error_roll", "mtx"): (0.25, "the goniometer's stated accuracy (0.25 deg)"),
    ("E3", "static_error_pitch", "mtx"): (0.25, "the goniometer's stated accuracy (0.25 deg)"),
    ("E3", "static_error_yaw", "mtx"): (0.25, "the goniometer's stated accuracy (0.25 deg)"),
    ("E4", "roll_error_acc_mag", "mtx"): (0.1, "read off Fig. 5(b) to about 0.1 deg"),
    ("E4", "roll_error_gyro", "mtx"): (0.1, "read off Fig. 5(b) to about 0.1 deg"),
    ("E4", "roll_error_complementary", "mtx"): (0.1, "read off Fig. 5(b) to about 0.1 deg"),
    ("E4", "roll_error_kalman", "mtx"): (0.1, "read off Fig. 5(b) to about 0.1 deg"),
    ("E4", "roll_error_acc_mag", "psmove"): (0.1, "read off Fig. 5(c) to about 0.1 deg"),
    ("E4", "roll_error_gyro", "psmove"): (0.1, "read off Fig. 5(c) to about 0.1 deg"),
    ("E4", "roll_error_complementary", "psmove"): (0.1, "read off Fig. 5(c) to about 0.1 deg"),
    ("E4", "roll_error_kalman", "psmove"): (0.1, "read off Fig. 5(c) to about 0.1 deg"),
    ("E5", "shoulder_abduction_rom_difference", "psmove"): (
        1.0,
        "the paper's 140 and 138 deg are read off Fig. 6(b) to about 1 deg",
    ),
    ("E8", "bag_transfer_distance", "mtx"): (1.0, "approximate ('~27 cm'), read off Fig. 9(c) to about 1 cm"),
    ("E8", "bag_transfer_distance", "psmove"): (1.0, "approximate ('~26 cm'), read off Fig. 9(c) to about 1 cm"),
}
"""Tolerances other than the paper's rounding, with their reason (in the row's unit)."""

EXPLANATIONS: dict[Key, str] = {}
"""Why a row is outside the paper's spread; filled from :func:`load_explanations` (``paper_explanations.json``)."""

EXPLANATIONS_FILE = Path(__file__).with_name("paper_explanations.json")


def load_explanations(path: Path | str = EXPLANATIONS_FILE) -> dict[Key, str]:
    """``key -> explanation`` of the rows outside the paper's spread (a JSON list of objects with ``experiment``,
    ``metric``, ``device``, ``explanation``).
    """
    path = Path(path)
    if not path.is_file():
        return {}
    return {
        (e["experiment"], e["metric"], e["device"]): e["explanation"]
        for e in json.loads(path.read_text(encoding="utf-8"))
    }


def rounding_tolerance(value: float) -> float:
    """Half a unit of the last digit of ``value`` as limbkit prints the paper's numbers (at most 4 significant)."""
    text = format_value(value)
    decimals = len(text.split(".", 1)[1]) if "." in text and "e" not in text else 0
    return 0.5 * 10.0**-decimals


@dataclass(frozen=True)
class Judgement:
    """One row of the judging table.

    Attributes
    ----------
    paper : PaperResult
        The paper's number.
    values : tuple of float
        limbkit's values: one per seed (synthetic) or one (real); empty when not reproduced.
    synthetic : bool
        Whether the values come from the twin.
    data_source, notebook, note : str
        As recorded (of the seed-0 or real row).
    verdict : str
        One of :data:`VERDICTS`.
    tolerance : float
        In the paper's unit.
    tolerance_reason : str
    reason : str
        Why the verdict is what it is (the by-construction or different-experiment reason, the explanation of an
        outside row).
    """

    paper: _paper.PaperResult
    values: tuple[float, ...]
    synthetic: bool
    data_source: str
    notebook: str
    note: str
    verdict: str
    tolerance: float
    tolerance_reason: str
    reason: str

    @property
    def key(self) -> Key:
        """``(experiment, metric, device)`` of the paper's number."""
        return self.paper.key

    @property
    def distribution(self) -> _study.Distribution:
        """The values of limbkit as a distribution over the seeds."""
        return _study.Distribution(
            *self.key, unit=self.paper.unit, values=self.values, seeds=tuple(range(len(self.values)))
        )

    @property
    def counts_as_test(self) -> bool:
        """Whether the row counts towards agreement (inside or outside)."""
        return self.verdict in (INSIDE, OUTSIDE)

    def interval_text(self) -> str:
        """The result of limbkit as shown in the table (mean ± SD [interval] n, or the one value)."""
        return distribution_text(self.distribution, single="{} (one value)") if self.values else NOT_REPRODUCED


def distribution_text(distribution: _study.Distribution, single: str = "{}") -> str:
    """``mean ± SD [2.5 %, 97.5 %] n=N``, or the one value (formatted into ``single``)."""
    if distribution.n == 1:
        return single.format(format_value(distribution.mean))
    low, high = distribution.interval
    return (
        f"{format_value(distribution.mean)} ± {format_value(distribution.sd, 2)} "
        f"[{format_value(low)}, {format_value(high)}] n={distribution.n}"
    )


def judge(
    reference: _paper.PaperResult,
    values: Sequence[float],
    *,
    synthetic: bool,
    data_source: str = "",
    notebook: str = "",
    note: str = "",
    explanations: Mapping[Key, str] | None = None,
) -> Judgement:
    """The verdict for one paper number given limbkit's values (see the module docstring)."""
    key = reference.key
    explanations = EXPLANATIONS if explanations is None else explanations
    tolerance, tolerance_reason = TOLERANCES.get(
        key, (rounding_tolerance(reference.value), "the paper's rounding (half a unit of its last digit)")
    )
    values = tuple(float(v) for v in values if v is not None and math.isfinite(float(v)))
    common = dict(
        paper=reference,
        values=values,
        synthetic=synthetic,
        data_source=data_source,
        notebook=notebook,
        note=note,
        tolerance=tolerance,
        tolerance_reason=tolerance_reason,
    )
    if not values:
        return Judgement(**common, verdict=NOT_REPRODUCED, reason="")
    if key in BY_CONSTRUCTION:
        return Judgement(**common, verdict=BY_CONSTRUCTION_VERDICT, reason=BY_CONSTRUCTION[key])
    if key in DIFFERENT_EXPERIMENT:
        return Judgement(**common, verdict=DIFFERENT, reason=DIFFERENT_EXPERIMENT[key])
    distribution = _study.Distribution(*key, unit=reference.unit, values=values, seeds=tuple(range(len(values))))
    high = distribution.interval[1]
    if key in BOUNDS:
        inside = high <= reference.value + tolerance
    else:
        inside = distribution.contains(reference.value, (reference.sd or 0.0) + tolerance)
    verdict = INSIDE if inside else OUTSIDE
    reason = "" if inside else explanations.get(key, "")
    return Judgement(**common, verdict=verdict, reason=reason)


def judgements(
    results: Sequence[dict],
    seed_documents: Sequence[dict] = (),
    *,
    explanations: Mapping[Key, str] | None = None,
    distributions: Mapping | None = None,
) -> list[Judgement]:
    """One :class:`Judgement` per paper number and data kind.

    ``results`` are the published rows (seed 0 and the real-data rows, :func:`limbkit.results.collect_results`);
    ``seed_documents`` the seed study's (:func:`limbkit.study.load_seed_results`), whose synthetic rows join seed
    0's into one distribution per number.
    """
    explanations = load_explanations() if explanations is None else explanations
    distributions = seed_distributions(results, seed_documents) if distributions is None else distributions
    out = []
    for reference in _paper.PAPER_RESULTS:
        recorded = [r for r in results if (r["experiment"], r["metric"], r["device"]) == reference.key]
        synthetic = [r for r in recorded if r.get("synthetic")]
        real = [r for r in recorded if not r.get("synthetic")]
        if synthetic:
            first = synthetic[0]
            values = distributions[reference.key].values if reference.key in distributions else ()
            out.append(
                judge(
                    reference,
                    values,
                    synthetic=True,
                    data_source=first.get("data_source", ""),
                    notebook=first.get("notebook", ""),
                    note=first.get("note", ""),
                    explanations=explanations,
                )
            )
        for row in real:
            out.append(
                judge(
                    reference,
                    [row["value"]],
                    synthetic=False,
                    data_source=row.get("data_source", ""),
                    notebook=row.get("notebook", ""),
                    note=row.get("note", ""),
                    explanations=explanations,
                )
            )
        if not recorded:
            out.append(
                judge(
                    reference,
                    (),
                    synthetic=False,
                    notebook=_paper.EXPERIMENT_NOTEBOOKS.get(reference.experiment, ""),
                    note=reference.note,
                    explanations=explanations,
                )
            )
    return out


def seed_distributions(results: Sequence[dict], seed_documents: Sequence[dict] = ()) -> dict:
    """``key -> Distribution`` of every synthetic row: seed 0 from the published ``results``, the others from the
    seed study's documents (its own seed-0 run is the sentinel, not a draw).
    """
    seeds = [{"seed": 0, "rows": [r for r in results if r.get("synthetic")]}]
    seeds += [d for d in seed_documents if int(d["seed"]) != 0]
    return _study.summarise(seeds)


def extras(
    results: Sequence[dict], seed_documents: Sequence[dict] = (), *, distributions: Mapping | None = None
) -> list[tuple[dict, _study.Distribution]]:
    """The recorded rows the paper has no number for, each with its distribution over the seeds (synthetic) or
    its one value (real).
    """
    paper_keys = {r.key for r in _paper.PAPER_RESULTS}
    distributions = seed_distributions(results, seed_documents) if distributions is None else distributions
    out = []
    for row in results:
        key = (row["experiment"], row["metric"], row["device"])
        if key in paper_keys:
            continue
        if row.get("synthetic") and key in distributions:
            out.append((row, distributions[key]))
        else:
            out.append(
                (row, _study.Distribution(*key, unit=row.get("unit", ""), values=(float(row["value"]),), seeds=(0,)))
            )
    return out


def agreement_counts(rows: Sequence[Judgement]) -> dict[str, int]:
    """How many rows have each verdict, split synthetic/real (``"inside"``, ``"inside synthetic"``, ...)."""
    counts: dict[str, int] = {}
    for row in rows:
        counts[row.verdict] = counts.get(row.verdict, 0) + 1
        kind = f"{row.verdict} {'synthetic' if row.synthetic else 'real'}"
        counts[kind] = counts.get(kind, 0) + 1
    return counts


def headline(rows: Sequence[Judgement]) -> str:
    """One sentence: how many paper numbers lie inside, outside, and how many are not counted."""
    counts = agreement_counts(rows)
    tested = counts.get(INSIDE, 0) + counts.get(OUTSIDE, 0)
    return (
        f"{counts.get(INSIDE, 0)} of the {tested} paper numbers that limbkit tests lie inside the paper's spread "
        f"or bound ({counts.get('inside synthetic', 0)} synthetic, {counts.get('inside real', 0)} real); "
        f"{counts.get(OUTSIDE, 0)} lie outside, each explained. Not counted: "
        f"{counts.get(BY_CONSTRUCTION_VERDICT, 0)} by construction (the twin was given the paper's number), "
        f"{counts.get(DIFFERENT, 0)} from a different experiment, "
        f"{counts.get(NOT_REPRODUCED, 0)} not reproduced."
    )


def metric_label(row: Judgement) -> str:
    """``metric (device)``."""
    return f"{row.paper.metric} ({row.paper.device})"


def _anchor(row: Judgement) -> str:
    return "why-" + "-".join(row.key).replace("_", "-")


def forest_plot_png(rows: Sequence[Judgement], n_seeds: int = 20) -> bytes:
    """The forest plot: every paper number, limbkit's mean and 95 % interval as a ratio to the paper's value
    (log axis; 1 = the paper), the paper's spread and tolerance as a grey bar; synthetic blue, real orange, rows
    not counted (by construction, different experiment) hollow.
    """
    # matplotlib only for the figure: the tables need none of it.
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    shown = [r for r in rows if r.values and r.paper.value > 0]
    fig, ax = plt.subplots(figsize=(9.0, 0.26 * len(shown) + 1.2))
    for y, row in enumerate(reversed(shown)):
        value, spread = row.paper.value, (row.paper.sd or 0.0) + row.tolerance
        low_band = max(value - spread, value * 1e-3) / value
        high_band = (value + spread) / value
        if row.key in BOUNDS:
            low_band = min(low_band, 1e-2)
        ax.plot([low_band, high_band], [y, y], color="0.8", lw=6, solid_capstyle="butt", zorder=1)
        d = row.distribution
        low, high = d.interval
        colour = "C0" if row.synthetic else "C1"
        counted = row.counts_as_test
        ax.plot([max(low, 1e-9) / value, max(high, 1e-9) / value], [y, y], color=colour, lw=1.6, zorder=2)
        ax.plot(
            [max(d.mean, 1e-9) / value],
            [y],
            "o",
            ms=5,
            zorder=3,
            color=colour,
            markerfacecolor=colour if counted else "white",
        )
    ax.axvline(1.0, color="k", lw=0.8)
    ax.set_xscale("log")
    ax.set_yticks(range(len(shown)), [f"{r.paper.experiment} {metric_label(r)}" for r in reversed(shown)], fontsize=7)
    ax.set_ylim(-0.7, len(shown) - 0.3)
    ax.set_xlabel("limbkit / paper (log scale); grey: the paper's SD + tolerance (bounds: anything below)")
    ax.set_title(
        f"Paper vs limbkit: mean and 95 % interval (blue: twin, {n_seeds} seeds, SIMULATED; orange: real "
        "data; hollow: not a test)",
        fontsize=8,
    )
    fig.tight_layout()
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110, metadata={"Software": None})
    plt.close(fig)
    return buffer.getvalue()


_COLUMNS = (
    "Experiment",
    "Paper §",
    "Metric (device)",
    "Paper",
    "limbkit: mean ± SD [95 % interval] n",
    "Verdict",
    "Data",
    "Provenance",
)


def _provenance_text(row: Judgement, stamps: Mapping[str, dict | None], seeds: int, study_commits: str = "") -> str:
    stamp = stamps.get(row.notebook)
    commit = (stamp or {}).get("git_commit", "?")
    if row.synthetic:
        study = f" (1-{seeds - 1}: commit {study_commits})" if seeds > 1 and study_commits else ""
        return f"twin seeds 0-{seeds - 1}, {row.notebook}, seed 0: commit {commit}{study}"
    return f"{row.data_source}, {row.notebook}, commit {commit}"


def _paper_text(reference: _paper.PaperResult) -> str:
    text = ("≤ " if reference.key in BOUNDS else "") + format_value(reference.value)
    if reference.sd is not None:
        text += f" ± {format_value(reference.sd)}"
    return text if reference.unit == "1" else f"{text} {reference.unit}"


def _cells(row: Judgement, stamps, seeds, study_commits: str = "") -> list[str]:
    return [
        row.paper.experiment,
        row.paper.where,
        metric_label(row),
        _paper_text(row.paper),
        row.interval_text(),
        row.verdict,
        ("synthetic" if row.synthetic else "real") if row.values else "",
        _provenance_text(row, stamps, seeds, study_commits) if row.values else "",
    ]


_CSS = """
body { font-family: system-ui, -apple-system, "Segoe UI", sans-serif; margin: 1.5em auto; max-width: 1360px;
       padding: 0 1em; color: #222; line-height: 1.35; }
h1, h2 { font-weight: 600; }
table { border-collapse: collapse; font-size: 0.82em; margin-bottom: 1.5em; width: 100%; table-layout: fixed; }
th, td { border: 1px solid #ccc; padding: 0.2em 0.4em; text-align: left; vertical-align: top;
         overflow-wrap: anywhere; }
th { background: #f0f0f0; }
col.e { width: 4.5em; } col.w { width: 9em; } col.m { width: 17em; } col.p { width: 8em; } col.l { width: 19em; }
col.v { width: 9em; } col.d { width: 5.5em; }
td.inside { background: #e6f4e6; } td.outside { background: #fbe3e3; }
td.construction, td.different { background: #eeeeee; color: #555; }
tr.missing td { color: #888; font-style: italic; }
img.forest { max-width: 100%; }
footer { border-top: 1px solid #ccc; color: #555; font-size: 0.85em; margin-top: 2em; padding-top: 0.5em; }
details { margin-bottom: 1em; }
""".strip()

_VERDICT_CSS = {
    INSIDE: "inside",
    OUTSIDE: "outside",
    BY_CONSTRUCTION_VERDICT: "construction",
    DIFFERENT: "different",
    NOT_REPRODUCED: "missing",
}


def _html_table(rows: Sequence[Judgement], stamps, seeds, rendered: set[str], study_commits: str = "") -> str:
    cols = "".join(f'<col class="{c}">' for c in ("e", "w", "m", "p", "l", "v", "d", "r"))
    out = [
        f"<table><colgroup>{cols}</colgroup>",
        "<thead><tr>" + "".join(f"<th>{html.escape(c)}</th>" for c in _COLUMNS) + "</tr></thead>",
        "<tbody>",
    ]
    for row in rows:
        cells = [html.escape(c) for c in _cells(row, stamps, seeds, study_commits)]
        if row.notebook in rendered:
            cells[7] = cells[7].replace(
                html.escape(row.notebook), f'<a href="{html.escape(row.notebook)}.html">{html.escape(row.notebook)}</a>'
            )
        if row.reason:
            cells[5] += f' (<a href="#{_anchor(row)}">why</a>)'
        title = html.escape(row.note, quote=True)
        css = ' class="missing"' if row.verdict == NOT_REPRODUCED else ""
        tds = [
            f'<td title="{title}">{c}</td>'
            if i == 2
            else (f'<td class="{_VERDICT_CSS[row.verdict]}">{c}</td>' if i == 5 else f"<td>{c}</td>")
            for i, c in enumerate(cells)
        ]
        out.append(f"<tr{css}>" + "".join(tds) + "</tr>")
    out += ["</tbody>", "</table>"]
    return "\n".join(out)


def _markdown_table(header: Sequence[str], lines: Sequence[Sequence[str]]) -> str:
    def escape(text: str) -> str:
        return str(text).replace("|", "\\|").replace("\n", " ")

    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(escape(c) for c in line) + " |" for line in lines]
    return "\n".join(out)


def _extras_cells(row: dict, distribution: _study.Distribution) -> list[str]:
    return [
        row["experiment"],
        f"{row['metric']} ({row['device']})",
        distribution_text(distribution),
        row.get("unit", ""),
        "synthetic" if row.get("synthetic") else "real",
        row.get("data_source", ""),
        row.get("notebook", ""),
        row.get("note", ""),
    ]


_EXTRAS_COLUMNS = ("Experiment", "Metric (device)", "limbkit", "Unit", "Data", "Data source", "Notebook", "Note")


def write_summary(
    results_dir: Path | str, out_dir: Path | str, *, provenance_record: dict | None = None
) -> tuple[Path, Path]:
    """Write ``summary.md``, ``index.html`` and ``summary_forest.png`` (see the module docstring).

    Parameters
    ----------
    results_dir : path
        Folder of the notebooks' results files and of the seed study (``seed_study/``).
    out_dir : path
        Where to write (a published reports folder only while publishing, :func:`limbkit.results.output_path`);
        rendered notebooks ``<name>.html`` there are linked.
    provenance_record : dict, optional
        This run's :func:`limbkit.provenance.provenance` (default: gathered now), shown at the end of both files
        and embedded in them (``<meta name="limbkit-provenance">``; an HTML comment in the markdown).

    Returns
    -------
    (summary_md_path, index_html_path)
    """
    results_dir = Path(results_dir)
    out_dir = output_path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    stamp = provenance_record if provenance_record is not None else provenance()
    stamp_json = json.dumps(stamp, sort_keys=True, ensure_ascii=False)
    stamp_line = f"Produced by {provenance_line(stamp)}."
    stamps = results_provenance(results_dir)
    results = collect_results(results_dir)
    seed_documents = _study.load_seed_results(results_dir) if _study.study_folder(results_dir).is_dir() else []
    n_seeds = 1 + len([d for d in seed_documents if int(d["seed"]) != 0])
    study_commits = ", ".join(
        sorted({str(d.get("git_commit", "unknown")) for d in seed_documents if int(d["seed"]) != 0})
    )
    distributions = seed_distributions(results, seed_documents)
    rows = judgements(results, seed_documents, distributions=distributions)
    extra_rows = extras(results, seed_documents, distributions=distributions)
    rendered = {p.stem for p in out_dir.glob("*.html") if p.name != "index.html"}
    forest = forest_plot_png(rows, n_seeds)
    (out_dir / "summary_forest.png").write_bytes(forest)
    line = headline(rows)
    intro = (
        f"Reproduction of {_paper.PAPER_CITATION}. Each row is a number of the paper beside limbkit's. "
        f"Synthetic rows (limbkit's digital twin, SIMULATED data) are distributions over {n_seeds} seeds of "
        "the twin: mean ± SD and the 95 % interval of the seeds; seed 0 is the tour dataset in data/raw. Real "
        "rows are one value from public recordings. The verdict compares the paper's value (with its printed "
        "SD and the row's tolerance) with limbkit's interval."
    )
    ran = (
        "What ran where: experiments E1-E9 ran on the twin (simulated PS Move, Wii Remote + MotionPlus, "
        "smartphone and Xsens MTx, the MTx's on-board orientation as the reference); the real-data rows are "
        "the tyrex smartphone recordings (Nexus 5 against Qualisys), and in the second table BROAD (real IMUs "
        "against optical motion capture), WISE (real IMU jacket against Kinect) and imucal (a real NilsPod's "
        "six-position calibration). No row comes from a real Xsens MTx, PS Move or Wii Remote."
    )
    explained = [r for r in rows if r.reason]

    md = [
        "# limbkit: paper vs limbkit",
        "",
        intro,
        "",
        ran,
        "",
        f"**{line}**",
        "",
        "## Paper vs limbkit",
        "",
        _markdown_table(_COLUMNS, [_cells(r, stamps, n_seeds, study_commits) for r in rows]),
        "",
        "![Forest plot: limbkit / paper per row](summary_forest.png)",
        "",
        "## Why",
        "",
    ]
    md += [f"- **{r.paper.experiment} {metric_label(r)}** ({r.verdict}): {r.reason}" for r in explained]
    md += ["", "## Tolerances", ""]
    md += [
        f"- {r.paper.experiment} {metric_label(r)}: {r.tolerance:g} {r.paper.unit}, {r.tolerance_reason}"
        for r in rows
        if r.counts_as_test
    ]
    md += ["", "## Results not in the paper (real-data validations and extras)", ""]
    md.append(
        _markdown_table(_EXTRAS_COLUMNS, [_extras_cells(r, d) for r, d in extra_rows])
        if extra_rows
        else "None recorded yet."
    )
    md += ["", "## Experiments", ""]
    md += [f"- {e}: {t} (notebook `{_paper.EXPERIMENT_NOTEBOOKS[e]}`)" for e, t in _paper.EXPERIMENTS.items()]
    md += ["", "## Provenance", "", stamp_line, ""]
    md += [
        f"- `{name}`: results of commit {(s or {}).get('git_commit', 'unknown')}"
        f"{' (uncommitted changes)' if (s or {}).get('git_dirty') else ''}, {(s or {}).get('date_utc', 'unknown')}"
        for name, s in stamps.items()
    ]
    md += ["", f"<!-- limbkit-provenance: {stamp_json.replace('--', '- -')} -->"]
    summary_md = out_dir / "summary.md"
    summary_md.write_text("\n".join(md) + "\n", encoding="utf-8")

    why = "".join(
        f'<li id="{_anchor(r)}"><b>{html.escape(r.paper.experiment)} {html.escape(metric_label(r))}'
        f"</b> ({html.escape(r.verdict)}): {html.escape(r.reason)}</li>"
        for r in explained
    )
    tolerances = "".join(
        f"<li>{html.escape(r.paper.experiment)} {html.escape(metric_label(r))}: "
        f"{r.tolerance:g} {html.escape(r.paper.unit)}, {html.escape(r.tolerance_reason)}</li>"
        for r in rows
        if r.counts_as_test
    )
    extras_table = (
        (
            "<table><thead><tr>"
            + "".join(f"<th>{html.escape(c)}</th>" for c in _EXTRAS_COLUMNS)
            + "</tr></thead><tbody>"
            + "".join(
                "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in _extras_cells(r, d)) + "</tr>"
                for r, d in extra_rows
            )
            + "</tbody></table>"
        )
        if extra_rows
        else "<p>None.</p>"
    )

    def results_of(name: str) -> str:
        s = stamps.get(name)
        if name not in stamps:
            return ""
        if s is None:
            return " <small>(results without provenance)</small>"
        dirty = " (uncommitted changes)" if s.get("git_dirty") else ""
        return (
            f" <small>(results of commit {html.escape(str(s.get('git_commit', 'unknown')))}{dirty}, "
            f"{html.escape(str(s.get('date_utc', 'unknown')))})</small>"
        )

    notebooks = "".join(
        (
            f'<li><a href="{html.escape(n)}.html">{html.escape(n)}</a>'
            if n in rendered
            else f"<li>{html.escape(n)} (not rendered)"
        )
        + results_of(n)
        + "</li>"
        for n in sorted(rendered | {r["notebook"] for r in results})
    )
    forest_uri = "data:image/png;base64," + base64.b64encode(forest).decode("ascii")
    page = [
        "<!DOCTYPE html>",
        '<html lang="en">',
        "<head>",
        '<meta charset="utf-8">',
        "<title>limbkit: paper vs limbkit</title>",
        f'<meta name="limbkit-provenance" content="{html.escape(stamp_json, quote=True)}">',
        f"<style>\n{_CSS}\n</style>",
        "</head>",
        "<body>",
        "<h1>limbkit: paper vs limbkit</h1>",
        f"<p>{html.escape(intro)}</p>",
        f"<p>{html.escape(ran)}</p>",
        f"<p><b>{html.escape(line)}</b></p>",
        "<h2>Paper vs limbkit</h2>",
        _html_table(rows, stamps, n_seeds, rendered, study_commits),
        f'<img class="forest" alt="Forest plot: limbkit / paper per row" src="{forest_uri}">',
        "<h2>Why</h2>",
        f"<ul>{why}</ul>",
        "<details><summary>Tolerances</summary>",
        f"<ul>{tolerances}</ul>",
        "</details>",
        "<details><summary>Results not in the paper (real-data validations and extras)</summary>",
        extras_table,
        "</details>",
        "<h2>Notebooks</h2>",
        f"<ul>{notebooks}</ul>",
        f'<footer id="provenance"><p>{html.escape(stamp_line)}</p></footer>',
        "</body>",
        "</html>",
    ]
    index_html = out_dir / "index.html"
    index_html.write_text("\n".join(page) + "\n", encoding="utf-8")
    return summary_md, index_html
