"""limbkit.reports: the results registry, the summary, and executing/rendering notebooks."""

import json
import os
import re
import struct
import zlib
from html.parser import HTMLParser
from pathlib import Path

import pytest

from limbkit import reports, summary
from limbkit.paper import PAPER_RESULTS
from limbkit.reports import NotebookExecutionError, record, write_summary


def turntable_result(reports_dir, **overrides):
    arguments = dict(
        experiment="E2",
        metric="turntable_rate_45rpm",
        device="psmove",
        value=4.7131,
        unit="rad/s",
        data_source="limbkit twin, seed 0",
        paper="auto",
        synthetic=True,
        reports_dir=reports_dir,
    )
    arguments.update(overrides)
    return record("02_turntable_gyro", **arguments)


def stored_rows(reports_dir, notebook="02_turntable_gyro"):
    document = json.loads((Path(reports_dir) / "results" / f"{notebook}.json").read_text(encoding="utf-8"))
    return document["results"]


# --- record -------------------------------------------------------------------------------------------------


def test_record_stores_the_full_value_and_the_papers(tmp_path):
    row = turntable_result(tmp_path, value=1 / 3 + 4.4)
    rows = stored_rows(tmp_path)
    assert len(rows) == 1
    assert rows[0]["value"] == 1 / 3 + 4.4  # full precision survives the JSON round trip
    assert rows[0]["value_display"] == "4.733"
    assert rows[0]["paper_value"] == 4.71 and rows[0]["paper_sd"] == 0.01  # Sec. IV.B: Move 4.71 +- 0.01 rad/s
    assert rows[0]["synthetic"] is True and rows[0]["data_source"] == "limbkit twin, seed 0"
    assert row["value"] == rows[0]["value"]
    assert "4.733 rad/s" in repr(row) and "paper 4.71" in repr(row) and "synthetic" in repr(row)


def test_recording_the_same_key_again_replaces_the_row(tmp_path):
    turntable_result(tmp_path, value=4.70)
    turntable_result(tmp_path, value=4.72)
    rows = stored_rows(tmp_path)
    assert [r["value"] for r in rows] == [4.72]


def test_another_data_source_or_device_is_another_row(tmp_path):
    turntable_result(tmp_path, value=4.70)
    turntable_result(tmp_path, value=4.69, data_source="my recording", synthetic=False)
    turntable_result(tmp_path, value=4.73, device="wiimote")
    rows = stored_rows(tmp_path)
    assert sorted((r["device"], r["data_source"], r["value"]) for r in rows) == [
        ("psmove", "limbkit twin, seed 0", 4.70),
        ("psmove", "my recording", 4.69),
        ("wiimote", "limbkit twin, seed 0", 4.73),
    ]


def test_result_without_a_paper_value(tmp_path):
    row = record(
        "10_broad",
        experiment="V1",
        metric="total_rmse",
        device="broad-imu",
        value=3.21,
        unit="deg",
        data_source="BROAD trials 01-23",
        synthetic=False,
        reports_dir=tmp_path,
    )
    assert row["paper_value"] is None and row["synthetic"] is False


@pytest.mark.parametrize(
    "overrides, error",
    [
        (dict(unit="deg/s"), ValueError),  # the paper gives rad/s: no silent unit mix-up
        (dict(metric="turntable_rate_99rpm"), KeyError),  # the paper has no such number
        (dict(paper="4.71"), ValueError),  # paper numbers come from limbkit.paper only
        (dict(value=float("nan")), ValueError),
        (dict(value="fast"), TypeError),
        (dict(synthetic=None), TypeError),
        (dict(data_source=""), ValueError),
    ],
)
def test_bad_records_are_refused(tmp_path, overrides, error):
    with pytest.raises(error):
        turntable_result(tmp_path, **overrides)
    assert not (tmp_path / "results" / "02_turntable_gyro.json").exists()


def make_repo(tmp_path):
    repo = tmp_path / "repo"
    (repo / "notebooks").mkdir(parents=True)
    (repo / "pyproject.toml").write_text("[project]\nname = 'x'\n")
    return repo


def test_reports_folder_from_environment_and_from_the_repository(tmp_path, monkeypatch):
    monkeypatch.setenv(reports.REPORTS_ENV_VAR, str(tmp_path / "elsewhere"))
    turntable_result(None)
    assert (tmp_path / "elsewhere" / "results" / "02_turntable_gyro.json").is_file()

    monkeypatch.delenv(reports.REPORTS_ENV_VAR)
    repo = make_repo(tmp_path)
    monkeypatch.chdir(repo / "notebooks")  # where a notebook runs
    assert reports.reports_folder() == repo / "reports"
    assert reports.results_path("02_turntable_gyro") == repo / "reports" / "results" / "02_turntable_gyro.json"


def test_the_published_reports_are_written_only_while_publishing(tmp_path, monkeypatch):
    monkeypatch.delenv(reports.REPORTS_ENV_VAR, raising=False)
    monkeypatch.delenv(reports.PUBLISH_ENV_VAR, raising=False)
    monkeypatch.setenv(reports.SCRATCH_ENV_VAR, str(tmp_path / "scratch"))
    repo = make_repo(tmp_path)
    published = repo / "reports" / "results" / "02_turntable_gyro.json"
    published.parent.mkdir(parents=True)
    published.write_text('{"notebook": "02_turntable_gyro", "results": []}\n')
    committed = published.read_bytes()
    monkeypatch.chdir(repo / "notebooks")

    turntable_result(None, value=4.70)  # a notebook run by hand or by the tests
    turntable_result(repo / "reports", value=4.69)  # the folder named explicitly: the same rule
    assert published.read_bytes() == committed
    assert [r["value"] for r in stored_rows(tmp_path / "scratch")] == [4.69]
    assert reports.output_path(published) == tmp_path / "scratch" / "results" / "02_turntable_gyro.json"
    assert reports.output_path(tmp_path / "elsewhere.json") == tmp_path / "elsewhere.json"  # not a reports folder

    with reports.publishing(repo / "reports") as folder:
        assert folder == (repo / "reports").resolve()
        assert reports.output_path(published) == published
        turntable_result(None, value=4.71)
    assert [r["value"] for r in stored_rows(repo / "reports")] == [4.71]
    assert reports.PUBLISH_ENV_VAR not in os.environ  # restored after the block


def test_reading_sees_what_this_process_wrote_in_place_of_a_published_file(tmp_path, monkeypatch):
    monkeypatch.delenv(reports.PUBLISH_ENV_VAR, raising=False)
    monkeypatch.setenv(reports.SCRATCH_ENV_VAR, str(tmp_path / "scratch"))
    repo = make_repo(tmp_path)
    stored = repo / "reports" / "results" / "broad_tuned_parameters.json"
    stored.parent.mkdir(parents=True)
    stored.write_text('{"committed": true}\n')
    stand_in = tmp_path / "scratch" / "results" / stored.name
    stand_in.parent.mkdir(parents=True)
    stand_in.write_text('{"committed": false}\n')
    assert reports.input_path(stored) == stored  # a scratch file of an earlier process is not read

    from limbkit import benchmark

    benchmark.write_json(stored, {"committed": False, "recomputed": True})
    assert json.loads(stored.read_text()) == {"committed": True}
    assert reports.input_path(stored) == stand_in
    assert json.loads(stand_in.read_text()) == {"committed": False, "recomputed": True}


def test_results_files_with_and_without_provenance_load(tmp_path):
    old = tmp_path / "results" / "02_turntable_gyro.json"
    turntable_result(tmp_path)
    assert reports.load_provenance(old) is None
    rows = reports.load_results(old)
    document = json.loads(old.read_text(encoding="utf-8"))
    stamped = tmp_path / "results" / "03_stamped.json"
    stamped.write_text(json.dumps({**document, "provenance": {"git_commit": "abc1234"}}), encoding="utf-8")
    assert reports.load_results(stamped) == rows
    assert reports.load_provenance(stamped) == {"git_commit": "abc1234"}
    assert len(reports.collect_results(tmp_path / "results")) == 2


def test_malformed_results_file_is_named(tmp_path):
    (tmp_path / "results").mkdir()
    (tmp_path / "results" / "02_turntable_gyro.json").write_text('{"results": [\n{"value": 1}\n]}')
    with pytest.raises(ValueError, match=r"02_turntable_gyro\.json.*results\[0\].*experiment"):
        turntable_result(tmp_path)


@pytest.mark.parametrize(
    "value, text",
    [(3.48791, "3.488"), (140.0, "140"), (0.30, "0.3"), (-0.00231, "-0.00231"), (4.71e-5, "0.0000471"), (0.0, "0")],
)
def test_display_rounding(value, text):
    assert reports.format_value(value) == text


# --- summary ------------------------------------------------------------------------------------------------


def table_rows(markdown, heading):
    section = markdown.split(f"## {heading}\n", 1)[1].split("\n## ", 1)[0]
    return [line for line in section.splitlines() if line.startswith("| ") and not line.startswith("| Experiment")]


def test_empty_summary_lists_every_paper_number_as_not_reproduced(tmp_path):
    summary_md, index_html = write_summary(tmp_path / "results", tmp_path)
    rows = table_rows(summary_md.read_text(encoding="utf-8"), "Paper vs limbkit")
    assert len(rows) == len(PAPER_RESULTS)
    assert all(summary.NOT_REPRODUCED in row for row in rows)
    for result in PAPER_RESULTS:
        assert any(
            f"| {result.experiment} | {result.where} | {result.metric} ({result.device}) |" in row for row in rows
        )
    assert index_html.read_text(encoding="utf-8").count('<tr class="missing">') == len(PAPER_RESULTS)


def test_summary_joins_results_and_separates_the_extras(tmp_path):
    turntable_result(tmp_path, value=4.7131)
    record(
        "10_broad",
        experiment="V1",
        metric="total_rmse",
        device="broad-imu",
        value=3.21,
        unit="deg",
        data_source="BROAD trials 01-23",
        synthetic=False,
        note="a | b",
        reports_dir=tmp_path,
    )
    (tmp_path / "02_turntable_gyro.html").write_text("<html></html>")
    summary_md, index_html = write_summary(tmp_path / "results", tmp_path)
    markdown = summary_md.read_text(encoding="utf-8")

    paper_rows = table_rows(markdown, "Paper vs limbkit")
    assert len(paper_rows) == len(PAPER_RESULTS)  # one recorded result for one paper number: still one row each
    move = [r for r in paper_rows if "| E2 | Sec. IV.B | turntable_rate_45rpm (psmove) |" in r]
    assert len(move) == 1
    # 4.7131 against 4.71 +- 0.01: inside; one seed only, so one value
    assert "4.713 (one value)" in move[0] and "4.71 ± 0.01 rad/s" in move[0] and "| inside |" in move[0]
    assert "synthetic" in move[0] and "twin seeds 0-0" in move[0]
    assert sum(summary.NOT_REPRODUCED in r for r in paper_rows) == len(PAPER_RESULTS) - 1

    extras = table_rows(markdown, "Results not in the paper (real-data validations and extras)")
    assert len(extras) == 1 and "V1" in extras[0] and "| real |" in extras[0] and "a \\| b" in extras[0]

    page = index_html.read_text(encoding="utf-8")
    assert '<a href="02_turntable_gyro.html">' in page
    assert "10_broad (not rendered)" in page
    assert "<script" not in page and "<link" not in page and "http" not in page  # no external assets
    assert page.count('src="data:image/png;base64,') == 1  # the forest plot, embedded
    assert (tmp_path / "summary_forest.png").read_bytes().startswith(b"\x89PNG")


class _Provenance(HTMLParser):
    """The embedded provenance (``<meta name="limbkit-provenance">``) and the footer's text of a page."""

    def __init__(self):
        super().__init__()
        self.embedded, self.footer, self._in_footer = None, "", False

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "meta" and attrs.get("name") == "limbkit-provenance":
            self.embedded = json.loads(attrs["content"])
        self._in_footer = self._in_footer or tag == "footer"

    def handle_endtag(self, tag):
        self._in_footer = self._in_footer and tag != "footer"

    def handle_data(self, data):
        if self._in_footer:
            self.footer += data


def test_summary_shows_and_embeds_its_provenance(tmp_path):
    stamp = {**reports.provenance(), "git_commit": "abc1234", "git_dirty": True}
    turntable_result(tmp_path)
    summary_md, index_html = write_summary(tmp_path / "results", tmp_path, provenance_record=stamp)
    page = _Provenance()
    page.feed(index_html.read_text(encoding="utf-8"))
    assert page.embedded == stamp
    assert "commit abc1234 (uncommitted changes)" in page.footer and stamp["date_utc"] in page.footer
    assert f"numpy {stamp['numpy']} (SIMD {stamp['numpy_simd']['highest']}" in page.footer
    assert "02_turntable_gyro" in index_html.read_text(encoding="utf-8").split("<h2>Notebooks</h2>")[1]

    markdown = summary_md.read_text(encoding="utf-8")
    assert "## Provenance" in markdown and "commit abc1234 (uncommitted changes)" in markdown
    embedded = re.search(r"<!-- limbkit-provenance: (.*) -->", markdown).group(1)
    assert json.loads(embedded) == stamp

    _, index_html = write_summary(tmp_path / "results", tmp_path)  # gathered when not given
    page = _Provenance()
    page.feed(index_html.read_text(encoding="utf-8"))
    assert page.embedded["limbkit"] and "limbkit " in page.footer


def test_two_data_sources_give_two_rows_for_one_paper_number(tmp_path):
    turntable_result(tmp_path, value=4.7131)
    turntable_result(tmp_path, value=4.705, data_source="recorded Move", synthetic=False)
    summary_md, _ = write_summary(tmp_path / "results", tmp_path)
    rows = table_rows(summary_md.read_text(encoding="utf-8"), "Paper vs limbkit")
    move = [r for r in rows if "| E2 | Sec. IV.B | turntable_rate_45rpm (psmove) |" in r]
    assert len(move) == 2 and {"synthetic" in r for r in move} == {True, False}


# --- executing and rendering notebooks ----------------------------------------------------------------------


def require_kernel():
    try:
        from jupyter_client.kernelspec import KernelSpecManager

        KernelSpecManager().get_kernel_spec("python3")
    except Exception as exc:  # NoSuchKernel, or jupyter_client missing
        pytest.skip(f"no 'python3' Jupyter kernel is installed ({exc}); install ipykernel to run this test")


def tiny_png():
    """A valid 1x1 PNG, built from the format's definition."""

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    header = struct.pack(">IIBBBBB", 1, 1, 8, 2, 0, 0, 0)
    return (
        b"\x89PNG\r\n\x1a\n"
        + chunk(b"IHDR", header)
        + chunk(b"IDAT", zlib.compress(b"\x00\xff\x00\x00"))
        + chunk(b"IEND", b"")
    )


def write_notebook(path, cells):
    import nbformat

    notebook = nbformat.v4.new_notebook()
    notebook.cells = [
        nbformat.v4.new_markdown_cell(c[3:]) if c.startswith("md:") else nbformat.v4.new_code_cell(c) for c in cells
    ]
    path.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(notebook, path)
    return path


def test_execute_in_place_in_the_notebooks_folder_and_render(tmp_path):
    require_kernel()
    import nbformat

    folder = tmp_path / "notebooks"
    folder.mkdir()
    (folder / "pixel.png").write_bytes(tiny_png())
    path = write_notebook(
        folder / "01_tiny.ipynb",
        [
            "md:# Tiny\n\n![a pixel](pixel.png)",
            "import os\nopen('cwd.txt', 'w').write(os.getcwd())",
            "print(6 * 7)",
        ],
    )
    assert reports.execute_notebooks([path], progress=False) == [path]
    assert Path((folder / "cwd.txt").read_text()).resolve() == folder.resolve()
    executed = nbformat.read(path, as_version=4)
    assert executed.cells[2].outputs[0]["text"] == "42\n"
    assert "execution" not in executed.cells[2].metadata  # no timestamps to churn committed notebooks

    html_path = reports.render_html(path, tmp_path / "reports")
    assert html_path == tmp_path / "reports" / "01_tiny.html"
    page = html_path.read_text(encoding="utf-8")
    assert "42" in page and "Tiny" in page
    assert "data:image/png;base64" in page  # the markdown image is embedded, not linked


def test_failing_cell_names_the_notebook_and_the_cell(tmp_path):
    require_kernel()
    path = write_notebook(tmp_path / "03_broken.ipynb", ["md:intro", "x = 1", "raise ValueError('boom at 7')"])
    before = path.read_bytes()
    with pytest.raises(NotebookExecutionError) as info:
        reports.execute_notebooks([path], progress=False)
    message = str(info.value)
    assert "03_broken.ipynb" in message and "cell 2" in message and "boom at 7" in message
    assert info.value.cell_index == 2
    assert path.read_bytes() == before  # a failed run leaves the committed notebook alone


def test_missing_notebook_is_named(tmp_path):
    with pytest.raises(FileNotFoundError, match="nope.ipynb"):
        reports.execute_notebooks([tmp_path / "nope.ipynb"], progress=False)


def test_reproduce_runs_records_renders_and_summarises(tmp_path, monkeypatch):
    require_kernel()
    monkeypatch.delenv(reports.REPORTS_ENV_VAR, raising=False)
    repo = tmp_path / "repo"
    (repo / "pyproject.toml").parent.mkdir(parents=True)
    (repo / "pyproject.toml").write_text("[project]\nname = 'x'\n")
    write_notebook(
        repo / "notebooks" / "02_turntable_gyro.ipynb",
        [
            "from limbkit import reports\n"
            "reports.record('02_turntable_gyro', experiment='E2', metric='turntable_rate_45rpm', device='phone',\n"
            "               value=4.7126, unit='rad/s', data_source='twin', paper='auto', synthetic=True)",
        ],
    )
    write_notebook(repo / "notebooks" / "scratch.ipynb", ["raise RuntimeError('not a numbered notebook')"])
    result = reports.reproduce(repo, progress=False)
    assert [p.name for p in result.notebooks] == ["02_turntable_gyro.ipynb"]
    assert result.html == (repo / "reports" / "02_turntable_gyro.html",)
    assert result.html[0].is_file()
    markdown = result.summary_md.read_text(encoding="utf-8")
    phone = [
        r for r in table_rows(markdown, "Paper vs limbkit") if "| E2 | Sec. IV.B | turntable_rate_45rpm (phone) |" in r
    ]
    assert len(phone) == 1 and "4.713" in phone[0]  # 4.7126 to four significant digits
    assert '<a href="02_turntable_gyro.html">' in result.index_html.read_text(encoding="utf-8")
    stamp = reports.load_provenance(repo / "reports" / "results" / "02_turntable_gyro.json")
    assert stamp is not None and re.fullmatch(r"[0-9a-f]+|unknown", stamp["git_commit"])
    assert f"results of commit {stamp['git_commit']}" in result.index_html.read_text(encoding="utf-8")
    page = _Provenance()
    page.feed(result.index_html.read_text(encoding="utf-8"))
    assert page.embedded == stamp
    assert reports.PUBLISH_ENV_VAR not in os.environ and reports.REPORTS_ENV_VAR not in os.environ
    with pytest.raises(FileNotFoundError, match="02_turntable_gyro"):
        reports.reproduce(repo, notebooks=["99_missing"], progress=False)


def test_reproduce_drops_rows_of_earlier_runs_and_keeps_them_when_a_notebook_fails(tmp_path, monkeypatch):
    require_kernel()
    monkeypatch.delenv(reports.REPORTS_ENV_VAR, raising=False)
    repo = make_repo(tmp_path)
    with reports.publishing(repo / "reports"):
        turntable_result(repo / "reports", data_source="an earlier run")
    assert [row["data_source"] for row in stored_rows(repo / "reports")] == ["an earlier run"]
    notebook = repo / "notebooks" / "02_turntable_gyro.ipynb"
    write_notebook(
        notebook,
        [
            "from limbkit import reports\n"
            "reports.record('02_turntable_gyro', experiment='E2', metric='turntable_rate_45rpm', device='phone',\n"
            "               value=4.7126, unit='rad/s', data_source='this run', paper='auto', synthetic=True)",
        ],
    )
    reports.reproduce(repo, progress=False)
    assert [row["data_source"] for row in stored_rows(repo / "reports")] == ["this run"]

    write_notebook(notebook, ["raise RuntimeError('broken')"])
    with pytest.raises(reports.NotebookExecutionError):
        reports.reproduce(repo, progress=False)
    assert [row["data_source"] for row in stored_rows(repo / "reports")] == ["this run"]


def test_use_style_sets_readable_defaults():
    pytest.importorskip("matplotlib")
    import matplotlib as mpl

    with mpl.rc_context():
        reports.use_style()
        assert mpl.rcParams["axes.grid"] is True
        assert mpl.rcParams["font.size"] >= 9
        assert len(mpl.rcParams["axes.prop_cycle"].by_key()["color"]) >= 6


@pytest.mark.slow
def test_a_rerun_that_finds_the_same_numbers_leaves_every_published_file_as_it_was(tmp_path, monkeypatch):
    require_kernel()
    monkeypatch.delenv(reports.REPORTS_ENV_VAR, raising=False)
    repo = make_repo(tmp_path)
    notebook = repo / "notebooks" / "02_turntable_gyro.ipynb"

    write_notebook(
        notebook,
        [
            "import os\n"
            "from limbkit import reports\n"
            "value = 4.71238898038469 * (1.0 + float(os.environ.get('LIMBKIT_TEST_LAST_DIGITS', '0')))\n"
            "reports.record('02_turntable_gyro', experiment='E2', metric='turntable_rate_45rpm', device='phone',\n"
            "               value=value, unit='rad/s', data_source='twin', paper='auto', synthetic=True)\n"
            "print(repr(value), 'rad/s')",
        ],
    )
    reports.reproduce(repo, progress=False)
    published = sorted(p for p in (repo / "reports").rglob("*") if p.is_file()) + [notebook]
    first = {p: p.read_bytes() for p in published}
    # Another processor: the same result but for its last digits. Nothing published changes, provenance included.
    monkeypatch.setenv("LIMBKIT_TEST_LAST_DIGITS", "3e-16")
    reports.reproduce(repo, progress=False)
    assert {p: p.read_bytes() for p in published} == first
    # A real change is published, with the new run's provenance.
    monkeypatch.setenv("LIMBKIT_TEST_LAST_DIGITS", "1e-3")
    reports.reproduce(repo, progress=False)
    assert stored_rows(repo / "reports")[0]["value"] == pytest.approx(4.71238898038469 * 1.001)
    assert (repo / "reports" / "index.html").read_bytes() != first[repo / "reports" / "index.html"]
    assert notebook.read_bytes() != first[notebook]
