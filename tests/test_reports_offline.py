"""The rendered reports open offline: nothing comes from the network, MathJax is bundled beside the pages and
typesets, the animation controls show their icons (:mod:`limbkit.report_assets`)."""

import re
from pathlib import Path

import pytest

from limbkit import report_assets, reports

ROOT = Path(__file__).resolve().parents[1]
REPORTS = ROOT / "reports"
PAGES = report_assets.report_pages(REPORTS)

_EXTERNAL_LOADS = (
    re.compile(r"""<script\b[^>]*\bsrc\s*=\s*["']?\s*(?:https?:)?//""", re.IGNORECASE),
    re.compile(r"""<link\b[^>]*\bhref\s*=\s*["']?\s*(?:https?:)?//""", re.IGNORECASE),
    re.compile(r"""@import\s+(?:url\()?\s*["']?\s*(?:https?:)?//""", re.IGNORECASE),
    re.compile(r"""url\(\s*["']?\s*(?:https?:)?//""", re.IGNORECASE),
)


def _has_maths(notebook: Path) -> bool:
    import nbformat

    cells = nbformat.read(notebook, as_version=4).cells
    return any(re.search(r"\$\$.+?\$\$|\$[^$\n]+\$", c.source, re.S) for c in cells if c.cell_type == "markdown")


def test_the_reports_folder_has_the_pages():
    names = {p.name for p in PAGES}
    assert "index.html" in names
    notebooks = sorted(p.stem for p in (ROOT / "notebooks").glob(reports.NOTEBOOK_PATTERN))
    assert notebooks and {f"{n}.html" for n in notebooks} <= names


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_page_loads_nothing_from_the_network(page):
    text = page.read_text(encoding="utf-8")
    for pattern in _EXTERNAL_LOADS:
        match = pattern.search(text)
        assert match is None, f"{page.name} loads from the network: {text[match.start() : match.start() + 120]}"
    assert "cdn." not in text.lower() and "cdnjs." not in text.lower()
    found = report_assets.check_page(page)  # the same, plus: every relative asset is there
    assert found.ok, "\n".join(found.errors)


def test_the_committed_assets_are_the_pinned_mathjax_and_no_more():
    source = report_assets.mathjax_source()
    bundled = REPORTS / report_assets.MATHJAX_DIR
    committed = sorted(p.relative_to(bundled).as_posix() for p in bundled.rglob("*") if p.is_file())
    assert committed == report_assets.mathjax_files(source)
    assert all((bundled / f).read_bytes() == (source / f).read_bytes() for f in committed)
    assert report_assets.assets_size(REPORTS) < 4_000_000


def test_copying_assets_outside_publishing_lands_in_the_scratch_folder():
    target = report_assets.copy_assets(REPORTS)
    assert target.resolve() != (REPORTS / report_assets.ASSETS_DIR).resolve()
    assert target.resolve().is_relative_to(reports.scratch_folder().resolve())
    assert (target / "mathjax" / "MathJax.js").is_file()


def test_render_html_writes_an_offline_page_with_its_assets(tmp_path):
    import nbformat

    notebook = nbformat.v4.new_notebook()
    notebook.cells = [
        nbformat.v4.new_markdown_cell("# Maths\n\nThe rate $\\omega = 2\\pi f$ and\n\n$$x^2$$"),
        nbformat.v4.new_code_cell("print(1)"),
    ]
    path = tmp_path / "01_maths.ipynb"
    nbformat.write(notebook, path)
    page = reports.render_html(path, tmp_path / "out")
    text = page.read_text(encoding="utf-8")
    assert f'src="{report_assets.MATHJAX_URL}"' in text
    assert "require.js" not in text and "mermaid" not in text
    assert (tmp_path / "out" / report_assets.MATHJAX_DIR / "MathJax.js").is_file()
    found = report_assets.check_page(page)
    assert found.ok, "\n".join(found.errors)


def test_make_offline_gives_the_animation_buttons_svg_icons():
    page = (
        '<link href="https://maxcdn.bootstrapcdn.com/font-awesome/4.4.0/css/font-awesome.min.css" '
        'rel="stylesheet"/>\n<button title="Play backwards">\n<i class="fa fa-play fa-flip-horizontal"></i>'
        '</button><button title="Play"><i class="fa fa-play"></i></button>'
    )
    offline = report_assets.make_offline(page)
    assert "font-awesome" not in offline and 'class="fa' not in offline
    assert offline.count("<svg") == 2 and offline.count("matrix(-1 0 0 1 16 0)") == 1
    unknown = '<i class="fa fa-rocket"></i>'
    assert report_assets.make_offline(unknown) == unknown  # left for the check to report


def test_the_text_check_finds_what_a_page_would_load(tmp_path):
    page = tmp_path / "bad.html"
    page.write_text(
        '<script src="https://cdnjs.cloudflare.com/x.js"></script><script src="assets/missing.js"></script>'
        '<style>@import url("https://fonts.example/a.css"); .a {background: url(//img.example/b.png)}</style>'
        '<i class="fa fa-play"></i><pre class="mermaid">graph TD</pre>',
        encoding="utf-8",
    )
    errors = "\n".join(report_assets.check_page(page).errors)
    for expected in (
        "https://cdnjs.cloudflare.com/x.js",
        "assets/missing.js, which is not there",
        "fonts.example",
        "//img.example/b.png",
        "CDN",
        "font-awesome",
        "mermaid",
    ):
        assert expected in errors


def test_the_command_line_check_passes_on_the_committed_reports(capsys):
    assert report_assets.main(["--check", str(REPORTS), "--no-browser"]) == 0
    out = capsys.readouterr().out
    assert f"{len(PAGES)} of {len(PAGES)} pages OK" in out


def _chromium():
    if report_assets.find_chromium() is None:
        pytest.skip(
            f"no Chromium ({report_assets.CHROMIUM}): install Debian's chromium (.ci/run does) "
            "to open the reports offline"
        )
    pytest.importorskip("playwright.sync_api", reason="playwright (pinned in environment.txt) is not installed")


def test_the_browser_check_reports_a_page_that_needs_the_network(tmp_path):
    _chromium()
    page = tmp_path / "bad.html"
    page.write_text(
        '<!DOCTYPE html><html><head><script src="https://cdnjs.cloudflare.com/x.js"></script></head>'
        "<body><p>Untypeset $x^2$ here</p></body></html>",
        encoding="utf-8",
    )
    [found] = report_assets.check_pages_in_browser([page])
    errors = "\n".join(found.errors)
    assert "external request: https://cdnjs.cloudflare.com/x.js" in errors
    assert "TeX left untypeset" in errors


@pytest.mark.slow
def test_every_page_opens_offline_in_chromium_and_typesets_its_maths():
    _chromium()
    found = report_assets.check_pages_in_browser(PAGES)
    errors = [f"{r.page.name}: {e}" for r in found for e in r.errors]
    assert not errors, "\n".join(errors)
    for r in found:
        notebook = ROOT / "notebooks" / f"{r.page.stem}.ipynb"
        if notebook.is_file() and _has_maths(notebook):
            assert r.formulas, f"{r.page.name}: MathJax typeset nothing, yet the notebook has maths"
    assert sum(r.formulas or 0 for r in found) > 0
