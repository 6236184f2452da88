"""The judging summary (limbkit.summary) and the seed study's distributions (limbkit.study)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from limbkit import paper, study, summary


def reference(experiment, metric, device):
    return paper.paper_value(experiment, metric, device)


def test_a_value_within_the_papers_sd_is_inside_and_one_beyond_it_outside():
    turntable = reference("E2", "turntable_rate_45rpm", "psmove")  # 4.71 +- 0.01 rad/s
    assert summary.judge(turntable, [4.715, 4.716, 4.714], synthetic=True).verdict == summary.INSIDE
    # the paper's 4.71 +- 0.01 (+- 0.005 rounding) ends at 4.725: an interval from 4.73 up does not reach it
    far = summary.judge(turntable, [4.73, 4.74, 4.735], synthetic=True, explanations={turntable.key: "because"})
    assert far.verdict == summary.OUTSIDE and far.reason == "because"


def test_a_bound_is_met_when_the_whole_interval_is_within_it():
    bound = reference("E6", "elbow_extension_rom_difference", "phone")  # within 5 deg
    assert summary.judge(bound, [1.0, 2.0, 4.9], synthetic=True).verdict == summary.INSIDE
    assert summary.judge(bound, [1.0, 2.0, 9.0], synthetic=True).verdict == summary.OUTSIDE


def test_by_construction_is_never_counted_as_agreement():
    planned = reference("E5", "shoulder_abduction_rom_healthy", "mtx")
    row = summary.judge(planned, [140.0, 140.1], synthetic=True)
    assert row.verdict == summary.BY_CONSTRUCTION_VERDICT and not row.counts_as_test and "input" in row.reason
    counts = summary.agreement_counts([row])
    assert counts.get(summary.INSIDE, 0) == 0
    assert "0 of the 0 paper numbers" in summary.headline([row])


def test_every_paper_number_gets_exactly_one_judgement_per_data_kind():
    rows = summary.judgements([], [], explanations={})
    assert [r.key for r in rows] == [r.key for r in paper.PAPER_RESULTS]
    assert {r.verdict for r in rows} == {summary.NOT_REPRODUCED}


def test_the_rounding_tolerance_is_half_the_last_printed_digit():
    assert summary.rounding_tolerance(0.997) == pytest.approx(0.0005)
    assert summary.rounding_tolerance(2.35) == pytest.approx(0.005)
    assert summary.rounding_tolerance(140.0) == pytest.approx(0.5)


def test_the_seed_distribution_interval_is_the_central_95_percent():
    values = tuple(float(v) for v in range(1, 41))  # 1 .. 40
    d = study.Distribution("E1", "m", "mtx", "1", values, tuple(range(40)))
    assert d.mean == pytest.approx(20.5) and d.sd == pytest.approx(np.std(values, ddof=1))
    low, high = d.interval
    assert low == pytest.approx(np.percentile(values, 2.5)) and high == pytest.approx(np.percentile(values, 97.5))
    assert d.contains(20.0) and not d.contains(100.0) and d.contains(41.0, sd=2.0)


def test_summarise_joins_each_seeds_row_and_skips_missing_values():
    documents = [
        {"seed": s, "rows": [{"experiment": "E1", "metric": "m", "device": "mtx", "unit": "rad/s", "value": float(s)}]}
        for s in range(3)
    ]
    documents.append(
        {"seed": 3, "rows": [{"experiment": "E1", "metric": "m", "device": "mtx", "unit": "rad/s", "value": math.nan}]}
    )
    (d,) = study.summarise(documents).values()
    assert d.values == (0.0, 1.0, 2.0) and d.seeds == (0, 1, 2) and d.unit == "rad/s"


def test_every_outside_row_of_the_published_summary_is_explained():
    # The committed results and seed study, judged by the committed code: an 'outside' row needs its reason.
    from pathlib import Path

    from limbkit.reports import collect_results

    results_dir = Path(__file__).resolve().parents[1] / "reports" / "results"
    rows = summary.judgements(collect_results(results_dir), study.load_seed_results(results_dir))
    unexplained = [r.key for r in rows if r.verdict == summary.OUTSIDE and not r.reason]
    assert not unexplained, f"outside rows without an explanation in limbkit/paper_explanations.json: {unexplained}"


def test_the_published_synthetic_rows_are_distributions_over_at_least_20_seeds():
    from pathlib import Path

    from limbkit.reports import collect_results

    results_dir = Path(__file__).resolve().parents[1] / "reports" / "results"
    rows = summary.judgements(collect_results(results_dir), study.load_seed_results(results_dir))
    thin = [(r.key, len(r.values)) for r in rows if r.synthetic and len(r.values) < 20]
    assert not thin, f"synthetic paper rows with fewer than 20 seeds (run `limbkit reproduce`): {thin}"


def _store_seed(folder, seed, value, code_version="old"):
    path = study.study_folder(folder) / f"seed-{seed}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    row = {"experiment": "E1", "metric": "m", "device": "mtx", "unit": "rad/s", "value": value, "synthetic": True}
    path.write_text(json.dumps({"seed": seed, "rows": [row], "failed": {}, "code_version": code_version}))
    return row


def test_stored_seeds_of_other_code_stand_only_while_seed_0_still_finds_the_same(tmp_path, monkeypatch):
    sentinel = _store_seed(tmp_path, 0, 4.7131)
    _store_seed(tmp_path, 1, 4.72)
    ran = []
    monkeypatch.setattr(study, "run_seed", lambda seed, *a, **k: ran.append(seed))  # must not be called
    documents = study.run_study(
        tmp_path, tmp_path, seeds=[1], code_version="new", progress=False, seed0_rows=[dict(sentinel)]
    )
    assert ran == [] and [d["seed"] for d in documents] == [1]
    assert study.sentinel_agrees(tmp_path, [dict(sentinel, value=4.7131 * (1 + 1e-9))])  # another CPU's last bits
    assert not study.sentinel_agrees(tmp_path, [dict(sentinel, value=4.72)])  # the code changed a result
    assert not study.sentinel_agrees(tmp_path, [dict(sentinel), dict(sentinel, metric="other")])  # a new row
