"""Self-contained report pages: what a rendered notebook loads is bundled beside it, and a check proves it.

:func:`limbkit.reports.render_html` renders with :func:`html_exporter` (nbconvert's lab template without
require.js, mermaid and the widget loader, which no report uses, and MathJax from ``assets/mathjax/`` next to the
page), post-processes the page with :func:`make_offline` (matplotlib's animation controls get inline SVG icons
instead of font-awesome from a CDN) and copies the assets with :func:`copy_assets`. A page so made opens from disk
with no network: :data:`ALLOWED_EXTERNAL_URLS` is empty.

MathJax 2.7 comes from the PyPI package ``jupyter-server-mathjax`` (pinned in ``environment.txt``); only what the
pages use is copied (:data:`MATHJAX_FILES`: the combined TeX + HTML-CSS configuration, the TeX extensions, the
HTML-CSS output with its STIX-Web fonts), about 2 MB.

:func:`check_pages` checks pages by their text (no load from http(s), no ``cdn.``, every relative asset present);
:func:`check_pages_in_browser` opens each page from disk in headless Chromium with the network off and reports
every console error, failed or external request, font that did not load, formula left untypeset and blank
icon. From the shell::

    python -m limbkit.report_assets --check reports
"""

from __future__ import annotations

import argparse
import fnmatch
import importlib.util
import os
import re
import shutil
import sys
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from html.parser import HTMLParser
from pathlib import Path

from limbkit.results import output_path

ALLOWED_EXTERNAL_URLS: tuple[str, ...] = ()
"""URL prefixes a report page may load from the network: none."""

ASSETS_DIR = "assets"
"""The folder, beside the pages, holding what they load."""

MATHJAX_PACKAGE = "jupyter_server_mathjax"
"""The Python package (PyPI ``jupyter-server-mathjax``) whose ``static/`` folder is a MathJax 2.7 distribution."""

MATHJAX_DIR = f"{ASSETS_DIR}/mathjax"
MATHJAX_CONFIG = "TeX-AMS-MML_HTMLorMML-full,Safe"
"""The combined configuration (TeX input, HTML-CSS output) plus the Safe extension that nbconvert's default loads
too. (nbconvert's default, ``TeX-AMS_CHTML-full``, needs the CommonHTML output, which the package does not ship.)"""
MATHJAX_URL = f"{MATHJAX_DIR}/MathJax.js?config={MATHJAX_CONFIG}"
"""Relative to the page."""

MATHJAX_FILES: tuple[str, ...] = (
    "LICENSE",
    "MathJax.js",
    "config/TeX-AMS-MML_HTMLorMML-full.js",
    "config/Safe.js",
    "extensions/*.js",
    "extensions/TeX/**",
    "extensions/HTML-CSS/**",
    "jax/input/TeX/**",
    "jax/element/mml/**",
    "jax/output/HTML-CSS/**",
    "fonts/HTML-CSS/STIX-Web/woff/*.woff",
)
"""Patterns (``*`` within a folder, ``**`` below it) of the MathJax files copied; no SVG output, MathML input,
accessibility extensions or translations."""

MATHJAX_PAGE_CONFIG = """<script type="text/x-mathjax-config">
MathJax.Hub.Config({
    "HTML-CSS": {availableFonts: [], preferredFont: null, webFont: "STIX-Web", imageFont: null,
                 linebreaks: {automatic: true},
                 styles: {"@font-face": {"font-family": "MathJax_Blank", src: "local('MathJax_Blank')"}}}
});
</script>"""
"""The bundled MathJax has STIX-Web web fonts only (no TeX fonts, no image fonts): tell HTML-CSS to use them.
HTML-CSS's glyph-less fallback face ``MathJax_Blank`` loads ``url('about:blank')``, which a page opened from disk
may not fetch (Chromium logs a CORS error); ``local()`` names no file, so the face is empty all the same and
nothing is requested."""

_TEMPLATE_NAME = "limbkit_offline.html.j2"
_TEMPLATE = (
    "{%- extends 'index.html.j2' -%}\n"
    "{%- block html_head_js_requirejs -%}{%- endblock html_head_js_requirejs -%}\n"
    "{%- block jupyter_widgets -%}{%- endblock jupyter_widgets -%}\n"
    "{%- block html_head_js_mermaidjs -%}{%- endblock html_head_js_mermaidjs -%}\n"
    "{%- block html_head_js_mathjax -%}\n" + MATHJAX_PAGE_CONFIG + "\n{{ super() }}\n"
    "{%- endblock html_head_js_mathjax -%}\n"
)
"""nbconvert's lab template without require.js, the widget loader and mermaid (no report has a widget or a
diagram; :func:`check_pages` fails a page that has one), and with MathJax told about its fonts."""

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = (
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
)
"""Headless Chromium as root, with nothing of its own going to the network (the user data folder is a new empty
one of the driver's)."""

_LOCAL_SCHEMES = ("file:", "data:", "blob:", "about:")


# ---------------------------------------------------------------------------------------------------------------
# Rendering.
# ---------------------------------------------------------------------------------------------------------------


def html_exporter():
    """Nbconvert's ``HTMLExporter`` (lab template) for an offline page: images embedded, MathJax from
    :data:`MATHJAX_URL`, no require.js, mermaid or widget loader.
    """
    # nbconvert is heavy and only rendering needs it.
    from jinja2 import DictLoader
    from nbconvert import HTMLExporter

    exporter = HTMLExporter(
        mathjax_url=MATHJAX_URL, extra_loaders=[DictLoader({_TEMPLATE_NAME: _TEMPLATE})], template_file=_TEMPLATE_NAME
    )
    exporter.embed_images = True  # markdown images become data: URIs, so the page stands alone
    return exporter


def _svg(path: str, mirror: bool) -> str:
    shape = f'<path d="{path}"/>'
    if mirror:
        shape = f'<g transform="matrix(-1 0 0 1 16 0)">{shape}</g>'
    return (
        '<svg class="limbkit-icon" viewBox="0 0 16 16" width="1em" height="1em" fill="currentColor" '
        f'aria-hidden="true" focusable="false" style="vertical-align:-0.125em">{shape}</svg>'
    )


_PLAY = "M3 1.5l11 6.5-11 6.5z"
_STEP = "M2 2l8.5 6-8.5 6zM11 2h3v12h-3z"
_FAST = "M1 2l6 6-6 6zM7 2l6 6-6 6zM13 2h2.5v12H13z"
ICON_PATHS: dict[str, tuple[str, bool]] = {
    "play": (_PLAY, False),
    "pause": ("M3 2h4v12H3zM9 2h4v12H9z", False),
    "step-forward": (_STEP, False),
    "step-backward": (_STEP, True),
    "fast-forward": (_FAST, False),
    "fast-backward": (_FAST, True),
    "minus": ("M2 6.75h12v2.5H2z", False),
    "plus": ("M6.75 2h2.5v4.75H14v2.5H9.25V14h-2.5V9.25H2v-2.5h4.75z", False),
}
"""The font-awesome 4 icons of matplotlib's animation controls (``to_jshtml``), as SVG paths in a 16 x 16 box
(and whether to mirror them)."""

_FA_ICON = re.compile(r'<i class="fa((?: fa-[\w-]+)+)"\s*>\s*</i>')
_FA_LINK = re.compile(r'<link\b[^>]*\bhref="(?:https?:)?//[^"]*font-awesome[^"]*"[^>]*>\n?', re.IGNORECASE)


def _icon(match: re.Match) -> str:
    names = [name[len("fa-") :] for name in match.group(1).split()]
    mirror = "flip-horizontal" in names
    shapes = [ICON_PATHS[name] for name in names if name in ICON_PATHS]
    if len(shapes) != 1:
        return match.group(0)  # unknown icon: left for check_pages to report
    path, mirrored = shapes[0]
    return _svg(path, mirrored != mirror)


def make_offline(page: str) -> str:
    """A rendered page without font-awesome: the CDN stylesheet link dropped, each ``<i class="fa fa-…">`` icon of
    :data:`ICON_PATHS` replaced by an inline SVG (no font needed; an unknown one is left as it is).
    """
    return _FA_ICON.sub(_icon, _FA_LINK.sub("", page))


def mathjax_source() -> Path:
    """The MathJax distribution of the installed ``jupyter-server-mathjax``."""
    spec = importlib.util.find_spec(MATHJAX_PACKAGE)
    if spec is None or not spec.submodule_search_locations:
        raise ModuleNotFoundError(
            "the reports need MathJax from the package jupyter-server-mathjax (pinned in environment.txt); "
            "it is not installed: pip install -r environment.txt"
        )
    static = Path(next(iter(spec.submodule_search_locations))) / "static"
    if not (static / "MathJax.js").is_file():
        raise FileNotFoundError(f"{static}: no MathJax.js in the installed {MATHJAX_PACKAGE}")
    return static


def _matches(relative: str, pattern: str) -> bool:
    if pattern.endswith("/**"):
        return relative.startswith(pattern[:-2])
    return relative.count("/") == pattern.count("/") and fnmatch.fnmatchcase(relative, pattern)


def mathjax_files(source: Path | None = None) -> list[str]:
    """The files (relative, forward slashes, sorted) of :data:`MATHJAX_FILES` in the MathJax distribution."""
    source = mathjax_source() if source is None else Path(source)
    found = sorted(
        relative
        for relative in (p.relative_to(source).as_posix() for p in source.rglob("*"))
        if (source / relative).is_file() and any(_matches(relative, pattern) for pattern in MATHJAX_FILES)
    )
    missing = [p for p in MATHJAX_FILES if "*" not in p and p not in found]
    if missing:
        raise FileNotFoundError(f"{source}: MathJax file(s) missing: {', '.join(missing)}")
    return found


def copy_assets(reports_dir: Path | str) -> Path:
    """Put the pages' assets into ``<reports_dir>/assets/`` (a published reports folder only while publishing, see
    :func:`limbkit.results.output_path`) and return that folder.

    A file is written only when its bytes differ; files in ``assets/mathjax/`` that are not in
    :data:`MATHJAX_FILES` are removed, so the folder holds exactly what the pages use.
    """
    target = output_path(Path(reports_dir) / MATHJAX_DIR)
    source = mathjax_source()
    wanted = mathjax_files(source)
    for relative in wanted:
        data = (source / relative).read_bytes()
        destination = target / relative
        if not destination.is_file() or destination.read_bytes() != data:
            destination.parent.mkdir(parents=True, exist_ok=True)
            destination.write_bytes(data)
    keep = set(wanted)
    for path in sorted(target.rglob("*"), reverse=True):  # files before their folders
        relative = path.relative_to(target).as_posix()
        if path.is_file() and relative not in keep:
            path.unlink()
        elif path.is_dir() and not any(path.iterdir()):
            path.rmdir()
    return target.parent


def assets_size(reports_dir: Path | str) -> int:
    """Bytes in ``<reports_dir>/assets/``."""
    return sum(p.stat().st_size for p in (Path(reports_dir) / ASSETS_DIR).rglob("*") if p.is_file())


# ---------------------------------------------------------------------------------------------------------------
# Checking pages by their text.
# ---------------------------------------------------------------------------------------------------------------


@dataclass
class PageReport:
    """What a check found in one page: ``errors`` (empty when it is fine) and, in a browser, ``formulas`` (how
    many MathJax typeset; None when not checked in a browser).
    """

    page: Path
    errors: list[str] = field(default_factory=list)
    formulas: int | None = None

    @property
    def ok(self) -> bool:
        """Whether the page has no error."""
        return not self.errors


def _is_external(url: str) -> bool:
    url = url.strip().lower()
    return url.startswith(("http:", "https:", "//", "ftp:", "ws:", "wss:")) and not any(
        url.startswith(allowed.lower()) for allowed in ALLOWED_EXTERNAL_URLS
    )


class _Loads(HTMLParser):
    """The URLs a page's tags load (``script src``, ``link href``, ``img``/``iframe``/``source`` ... ``src``)."""

    _ATTRIBUTES = {
        "script": "src",
        "link": "href",
        "img": "src",
        "iframe": "src",
        "source": "src",
        "audio": "src",
        "video": "src",
        "embed": "src",
        "object": "data",
        "track": "src",
        "input": "src",
    }

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.urls: list[tuple[str, str]] = []
        self.classes: set[str] = set()
        self.script_types: set[str] = set()

    def handle_starttag(self, tag, attrs):
        values = dict(attrs)
        name = self._ATTRIBUTES.get(tag)
        if name and values.get(name):
            self.urls.append((tag, values[name]))
        if tag == "script" and values.get("type"):
            self.script_types.add(values["type"])
        self.classes.update((values.get("class") or "").split())

    handle_startendtag = handle_starttag


_CSS_URL = re.compile(r"""url\(\s*['"]?([^'")\s]+)""", re.IGNORECASE)
_CSS_IMPORT = re.compile(r"""@import\s+(?:url\()?\s*['"]?([^'")\s;]+)""", re.IGNORECASE)
_JS_IMPORT = re.compile(r"""\bimport\(\s*['"]([^'"]+)['"]""")


def check_page(page: Path | str) -> PageReport:
    """Check one page by its text: nothing loaded from http(s) (tags, CSS ``url()`` and ``@import``, a script's
    ``import()``), no ``cdn.`` (nor ``cdnjs.``) anywhere, every relative asset present, no font-awesome icon,
    mermaid diagram or widget (which would need a script from elsewhere).
    """
    page = Path(page)
    report = PageReport(page)
    text = page.read_text(encoding="utf-8")
    parser = _Loads()
    parser.feed(text)
    parser.close()
    loads = [(f"<{tag}>", url) for tag, url in parser.urls]
    loads += [("CSS url()", url) for url in _CSS_URL.findall(text)]
    loads += [("CSS @import", url) for url in _CSS_IMPORT.findall(text)]
    loads += [("script import()", url) for url in _JS_IMPORT.findall(text)]
    for what, url in loads:
        if _is_external(url):
            report.errors.append(f"{what} loads {url}")
        elif not url.lower().startswith(_LOCAL_SCHEMES) and not url.startswith("#") and "${" not in url:
            local = page.parent / url.split("#")[0].split("?")[0]
            if not local.is_file():
                report.errors.append(f"{what} loads {url}, which is not there")
    match = re.search(r"cdn\w*\.", text, re.IGNORECASE)  # cdn., cdnjs., maxcdn.
    if match:
        around = " ".join(text[max(match.start() - 40, 0) : match.end() + 40].split())
        report.errors.append(f"mentions a CDN: ...{around}...")
    mathjax = [url for tag, url in parser.urls if tag == "script" and "MathJax.js" in url]
    for url in mathjax:
        configs = re.search(r"config=([^&#]+)", url)
        for name in configs.group(1).split(",") if configs else ():
            if not (page.parent / url.split("?")[0]).parent.joinpath("config", f"{name}.js").is_file():
                report.errors.append(f"MathJax configuration {name} is not in the assets")
    if "fa" in parser.classes:
        report.errors.append("a font-awesome icon (class 'fa') with no font to show it")
    if "jp-Mermaid" in parser.classes or "mermaid" in parser.classes:
        report.errors.append("a mermaid diagram, which the offline page has no script to draw")
    if any("jupyter.widget" in kind for kind in parser.script_types):
        report.errors.append("a Jupyter widget, which the offline page has no script to show")
    return report


def report_pages(folder: Path | str) -> list[Path]:
    """The HTML pages of a reports folder, in name order."""
    return sorted(Path(folder).glob("*.html"))


def check_pages(pages: Iterable[Path | str]) -> list[PageReport]:
    """:func:`check_page` for each page."""
    return [check_page(page) for page in pages]


# ---------------------------------------------------------------------------------------------------------------
# Checking pages in a browser.
# ---------------------------------------------------------------------------------------------------------------


def find_chromium() -> Path | None:
    """Chromium: ``$LIMBKIT_CHROMIUM``, else ``chromium`` on the PATH, else Debian's; None when there is none."""
    for candidate in (os.environ.get("LIMBKIT_CHROMIUM"), shutil.which("chromium"), CHROMIUM):
        if candidate and Path(candidate).is_file() and os.access(candidate, os.X_OK):
            return Path(candidate)
    return None


_WAIT_FOR_MATHJAX = "() => !!(window.MathJax && window.MathJax.isReady)"
_AFTER_MATHJAX = "() => new Promise(done => MathJax.Hub.Queue(() => done(MathJax.Hub.getAllJax().length)))"
_INSPECT = r"""async () => {
  await document.fonts.ready;
  const found = {fonts: [], rawTex: [], texErrors: [], blankIcons: []};
  // MathJax_Blank (see MATHJAX_PAGE_CONFIG) is meant to be empty: its failing to load is no error.
  document.fonts.forEach(f => {
    if (f.status === "error" && f.family.replace(/["']/g, "") !== "MathJax_Blank") found.fonts.push(f.family);
  });
  const skip = "pre, code, script, style, textarea, .jp-CodeCell .jp-InputArea, "
    + "[class^='MathJax'], [class*=' MathJax']";
  const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
  const tex = /\$\$|\\\(|\\\[|\\begin\{|\$[^$\s][^$]*\$/;
  for (let node = walker.nextNode(); node; node = walker.nextNode()) {
    const parent = node.parentElement;
    const match = parent && !parent.closest(skip) && node.textContent.match(tex);
    if (match) found.rawTex.push(node.textContent.slice(Math.max(match.index - 20, 0), match.index + 60).trim());
  }
  document.querySelectorAll(".noError, .merror, .MathJax_Error").forEach(
    e => found.texErrors.push(e.textContent.trim().slice(0, 80)));
  document.querySelectorAll(".anim-buttons button").forEach(b => {
    const icon = b.firstElementChild;
    const box = icon ? icon.getBoundingClientRect() : {width: 0, height: 0};
    if (!(box.width > 0 && box.height > 0)) found.blankIcons.push(b.title || b.textContent.trim());
  });
  return found;
}"""


def _check_in_browser(browser, page_path: Path, timeout_s: float) -> PageReport:
    report = PageReport(page_path)
    context = browser.new_context(offline=True)
    try:
        context.route(lambda url: not url.lower().startswith(_LOCAL_SCHEMES), lambda route: route.abort())
        page = context.new_page()

        def on_request(request):
            if not request.url.lower().startswith(_LOCAL_SCHEMES):
                report.errors.append(f"external request: {request.url}")

        def on_console(message):
            if message.type == "error":
                where = message.location.get("url", "") if message.location else ""
                report.errors.append(f"console error: {message.text}" + (f" ({where})" if where else ""))

        def on_failed(request):
            if request.url.lower().startswith(_LOCAL_SCHEMES):  # external ones are reported as requests
                report.errors.append(f"failed request: {request.url} ({request.failure})")

        page.on("request", on_request)
        page.on("console", on_console)
        page.on("pageerror", lambda error: report.errors.append(f"script error: {error}"))
        page.on("requestfailed", on_failed)

        def on_response(response):
            if response.status >= 400:
                report.errors.append(f"HTTP {response.status}: {response.url}")

        page.on("response", on_response)
        timeout_ms = timeout_s * 1000
        try:
            page.goto(page_path.resolve().as_uri(), wait_until="load", timeout=timeout_ms)
        except Exception as exc:  # the driver's TimeoutError or a navigation error
            report.errors.append(f"the page did not load within {timeout_s:g} s: {exc}")
            return report
        if page.query_selector('script[src*="MathJax.js"]') is not None:
            try:
                page.wait_for_function(_WAIT_FOR_MATHJAX, timeout=timeout_ms)
                report.formulas = page.evaluate(_AFTER_MATHJAX)
            except Exception as exc:  # the driver's TimeoutError, or MathJax itself broken
                report.errors.append(f"MathJax did not start or finish within {timeout_s:g} s ({type(exc).__name__})")
        else:
            report.formulas = 0
        found = page.evaluate(_INSPECT)
        report.errors += [f"font did not load: {name}" for name in found["fonts"]]
        report.errors += [f"TeX left untypeset: {text!r}" for text in found["rawTex"]]
        report.errors += [f"TeX error: {text!r}" for text in found["texErrors"]]
        report.errors += [f"animation button without a visible icon: {name}" for name in found["blankIcons"]]
        page.close()
    finally:
        context.close()
    return report


def check_pages_in_browser(
    pages: Sequence[Path | str], *, chromium: Path | str | None = None, timeout_s: float = 20
) -> list[PageReport]:
    """Open each page from disk in headless Chromium with the network off (the context offline, any request
    other than ``file:``/``data:``/``blob:`` aborted and reported) and report what went wrong.

    Errors: a console error, a script error, a failed or external request, a font that did not load, TeX left
    as text or shown as an error, an animation button without a visible icon; and MathJax not finishing within
    ``timeout_s`` on a page that loads it. ``formulas`` is how many formulas MathJax typeset.

    Raises
    ------
    FileNotFoundError
        When there is no Chromium (see :func:`find_chromium`).
    """
    from playwright.sync_api import sync_playwright  # optional: only the browser check drives Chromium

    executable = Path(chromium) if chromium is not None else find_chromium()
    if executable is None or not executable.is_file():
        raise FileNotFoundError(f"no Chromium (set $LIMBKIT_CHROMIUM, or install Debian's chromium: {CHROMIUM})")
    reports = []
    with sync_playwright() as driver:
        browser = driver.chromium.launch(executable_path=str(executable), headless=True, args=list(CHROMIUM_ARGS))
        try:
            for page in pages:
                reports.append(_check_in_browser(browser, Path(page), timeout_s))
        finally:
            browser.close()
    return reports


# ---------------------------------------------------------------------------------------------------------------
# Command line.
# ---------------------------------------------------------------------------------------------------------------


def check_folder(folder: Path | str, *, browser: bool = True, out=None) -> bool:
    """Check every page of a reports folder (by text, then in Chromium when ``browser`` and Chromium is there),
    printing one line per page (``OK`` or its errors); True when all are fine.
    """
    out = sys.stdout if out is None else out
    pages = report_pages(folder)
    if not pages:
        print(f"{folder}: no HTML pages", file=out)
        return False
    reports = {r.page: r for r in check_pages(pages)}
    if browser:
        if find_chromium() is None:
            print("browser check skipped: no Chromium (install Debian's chromium, or set $LIMBKIT_CHROMIUM)", file=out)
        else:
            for found in check_pages_in_browser(pages):
                reports[found.page].errors += found.errors
                reports[found.page].formulas = found.formulas
    for report in reports.values():
        formulas = "" if not report.formulas else f" ({report.formulas} formulas typeset)"
        print(f"{report.page}: " + ("OK" + formulas if report.ok else f"{len(report.errors)} error(s)"), file=out)
        for error in report.errors:
            print(f"  {error}", file=out)
    bad = sum(not r.ok for r in reports.values())
    size = assets_size(folder) / 1e6
    print(f"{len(pages) - bad} of {len(pages)} pages OK; assets {size:.2f} MB", file=out)
    return bad == 0


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m limbkit.report_assets --check FOLDER [--no-browser]``; 0 when every page is fine."""
    parser = argparse.ArgumentParser(
        prog="python -m limbkit.report_assets",
        description="Check that rendered report pages load nothing from the network (by their text, then in "
        "headless Chromium with the network off).",
    )
    parser.add_argument("--check", metavar="FOLDER", required=True, type=Path, help="reports folder, e.g. reports")
    parser.add_argument("--no-browser", action="store_true", help="check the pages' text only")
    args = parser.parse_args(argv)
    return 0 if check_folder(args.check, browser=not args.no_browser) else 1


if __name__ == "__main__":
    sys.exit(main())
