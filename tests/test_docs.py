"""The documentation: README, CHANGELOG, the API reference's coverage, the built site, the wheel's names.

Default tests (fast): every public name has a docstring and an entry in the generated API sources,
the README keeps its two commands and links only to files that exist, the CHANGELOG keeps the Keep a
Changelog form.

Slow tests (``python -m pytest -m slow tests/test_docs.py``): the site is built with warnings as errors
(into a temporary folder, or the build named by ``MM_DYN_DOCS_HTML`` is checked, as ``.ci/run`` does
after its build step); every internal link and image of every page resolves; every public name is in
the built reference with its docstring; headless Chromium opens the home page, the API index and a
notebook, and their screenshots show the title and the figure. (The wheel's names: tests/test_wheel.py.)

The list of public names is computed here from the package itself (``mm_dyn.__all__`` and the
``__all__`` of every subpackage found on disk or declared in ``pyproject.toml``), not taken from the
generator, so a subpackage the generator missed fails the test.
"""

from __future__ import annotations

import html
import importlib
import importlib.util
import inspect
import json
import os
import re
import shutil
import subprocess
import sys
import tomllib
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
README = ROOT / "README.md"
CHANGELOG = ROOT / "CHANGELOG.md"
BUILD_COMMAND = 'pip install ".[docs]" && sphinx-build -W --keep-going -b html docs docs/_build/html'
INSTALL_COMMAND = "pip install . && mm-dyn reproduce all --out results"
TEST_COMMAND = 'pip install ".[test]" && python -m pytest'


def _apigen():
    sys.path.insert(0, str(DOCS))
    try:
        return importlib.import_module("apigen")
    finally:
        sys.path.remove(str(DOCS))


# --- what must be documented, found independently of docs/apigen.py ---


def expected_namespaces() -> dict[str, object]:
    """``mm_dyn`` and each subpackage (a folder of ``mm_dyn/`` with ``__init__.py``, or a package of
    ``pyproject.toml``) that imports and defines ``__all__``, by name."""
    import mm_dyn

    names = {d.name for d in (ROOT / "mm_dyn").iterdir() if (d / "__init__.py").is_file()}
    declared = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["setuptools"]["packages"]
    names |= {p.split(".")[1] for p in declared if p.count(".") == 1}
    found = {"mm_dyn": mm_dyn}
    for name in sorted(n for n in names if not n.startswith("_")):
        try:
            module = importlib.import_module(f"mm_dyn.{name}")
        except ImportError:
            continue  # a data folder (mm_dyn.urdf is a mapped folder of URDF files)
        if hasattr(module, "__all__"):
            found[f"mm_dyn.{name}"] = module
    return found


def _is_documentable(obj) -> bool:
    return inspect.isclass(obj) or inspect.isroutine(obj)


def test_every_public_class_and_function_has_a_docstring():
    missing = [
        f"{ns}.{name}"
        for ns, module in expected_namespaces().items()
        for name in module.__all__
        if _is_documentable(getattr(module, name)) and not (inspect.getdoc(getattr(module, name)) or "").strip()
    ]
    assert not missing, f"public names without a docstring (the API reference shows it): {missing}"


def test_generated_api_sources_document_every_public_name(tmp_path):
    apigen = _apigen()
    entries = apigen.write_api(tmp_path)
    expected = expected_namespaces()
    assert set(expected) <= set(entries), f"namespaces missing from the API reference: {set(expected) - set(entries)}"
    index = (tmp_path / "_summary.rst").read_text(encoding="utf-8")
    directive = re.compile(r"^\.\. (autoclass|autoexception|autofunction|py:\w+):: ([\w.]+)", re.M)
    for ns, module in expected.items():
        page = (tmp_path / f"{ns}.rst").read_text(encoding="utf-8")
        assert f".. currentmodule:: {ns}\n" in page
        # autodoc takes full paths; the py: directives' names are relative to the current module
        documented = {name if kind.startswith("auto") else f"{ns}.{name}" for kind, name in directive.findall(page)}
        table = re.search(r"\.\. autosummary::\n   :nosignatures:\n\n((?:   \w+\n)+)", page)
        assert table, f"{ns}: no summary table"
        listed = table.group(1).split()
        assert listed == list(module.__all__), f"{ns}: the summary table is not its __all__"
        missing = [name for name in module.__all__ if f"{ns}.{name}" not in documented]
        assert not missing, f"{ns}: no entry for {missing}"
        assert f":doc:`/api/generated/{ns}`" in index, f"{ns} is not on the API index"
    # a name exported twice is documented in full once, and the other entry links there
    canonical = {}
    for ns, module in expected.items():
        for name in module.__all__:
            obj = getattr(module, name)
            if _is_documentable(obj):
                canonical.setdefault(id(obj), f"{ns}.{name}")
    for chosen in entries.values():
        for e in chosen:
            if e.kind != "data":
                obj = getattr(importlib.import_module(e.namespace), e.name)
                first = canonical.get(id(obj), e.target)
                assert (e.alias_of or e.target) == first, e


def test_constant_docs_come_from_their_comments():
    apigen = _apigen()
    from mm_dyn import studies

    # REFERENCES has a #: comment in mm_dyn/studies/spec.py
    assert apigen.constant_doc("mm_dyn.studies", "REFERENCES", studies.REFERENCES).startswith("References by name")
    assert apigen.escape_bars("|x| and ``a|b``") == r"\|x\| and ``a|b``"
    lines = ["(23) and (27) for one task.", "", "(1) first", "(2) second"]
    apigen.escape_equation_starts(lines)
    assert lines == [r"\(23) and (27) for one task.", "", "(1) first", "(2) second"]


# --- README and CHANGELOG ---

_LINK = re.compile(r"(?<!!)\[[^\]]*\]\(([^)\s]+)\)|!\[[^\]]*\]\(([^)\s]+)\)")


def _relative_targets(text: str) -> list[str]:
    targets = [a or b for a, b in _LINK.findall(text)]
    return [t for t in targets if not re.match(r"^[a-z]+:", t) and not t.startswith("#")]


def test_readme_opens_with_the_two_commands_and_stays_short():
    text = README.read_text(encoding="utf-8")
    blocks = re.findall(r"^```bash\n(.*?)^```", text, re.S | re.M)
    assert [b.strip() for b in blocks[:2]] == [INSTALL_COMMAND, TEST_COMMAND]
    assert text.index(INSTALL_COMMAND) < text.index("## Quickstart")
    assert "python -m pytest -m slow" in text and BUILD_COMMAND in text
    assert "## Tests" in text  # tests/test_viz.py's skip message points there
    lines = text.count("\n")
    assert lines <= 150, f"README.md has {lines} lines: keep the details on the documentation site"


def test_site_repeats_the_readme_commands_and_quickstart():
    readme = README.read_text(encoding="utf-8")
    quick = re.search(r"## Quickstart\n\n```python\n(.*?)^```", readme, re.S | re.M).group(1)
    for page in ("index.md", "getting-started.md"):
        text = (DOCS / page).read_text(encoding="utf-8")
        assert INSTALL_COMMAND in text and TEST_COMMAND in text, page
    assert quick in (DOCS / "getting-started.md").read_text(encoding="utf-8"), "the quickstarts differ"


def test_readme_and_docs_links_point_to_existing_files():
    pages = [README, *DOCS.rglob("*.md")]
    pages = [p for p in pages if "_build" not in p.parts and "notebooks" not in p.relative_to(ROOT).parts[1:2]]
    broken = []
    for page in pages:
        for target in _relative_targets(page.read_text(encoding="utf-8")):
            path = target.split("#")[0]
            if path and not (page.parent / unquote(path)).exists():
                broken.append(f"{page.relative_to(ROOT)} -> {target}")
    assert not broken, broken


def test_changelog_keeps_the_keep_a_changelog_form():
    text = CHANGELOG.read_text(encoding="utf-8")
    releases = re.findall(r"^## (.+)$", text, re.M)
    assert releases[0] == "[Unreleased]", "the first section is [Unreleased]"
    assert any(r.startswith("[0.1.0]") for r in releases)
    kinds = set(re.findall(r"^### (.+)$", text, re.M))
    assert kinds <= {"Added", "Changed", "Deprecated", "Removed", "Fixed", "Security"}, kinds
    import mm_dyn

    assert any(r.startswith(f"[{mm_dyn.__version__}]") for r in releases), "the installed version has a section"


# --- the built site (slow) ---


def _build_site(out: Path) -> Path:
    if importlib.util.find_spec("sphinx") is None or importlib.util.find_spec("myst_nb") is None:
        message = 'the docs tests need the docs extra: pip install ".[docs]"'
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail(message + "; under CI it is required")
        pytest.skip(message)
    cmd = [sys.executable, "-m", "sphinx", "-W", "--keep-going", "-b", "html", str(DOCS), str(out)]
    proc = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=3600)
    assert proc.returncode == 0, f"the docs build failed or warned:\n{proc.stdout[-3000:]}\n{proc.stderr[-6000:]}"
    return out


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    """The built HTML: ``MM_DYN_DOCS_HTML`` if set (a build made beside the tests), else built here.

    Under pytest-xdist the workers of one run share one build (``docs/_build/test-html``, made by the
    first worker under a file lock): the builds would otherwise write the same generated sources and
    notebook cache at once.
    """
    given = os.environ.get("MM_DYN_DOCS_HTML")
    if given:
        path = Path(given).resolve()
        assert (path / "index.html").is_file(), f"MM_DYN_DOCS_HTML={given} holds no built site"
        return path
    run = os.environ.get("PYTEST_XDIST_TESTRUNUID")
    if run is None:
        return _build_site(tmp_path_factory.mktemp("docs") / "html")
    import fcntl

    out = DOCS / "_build" / "test-html"
    out.parent.mkdir(parents=True, exist_ok=True)
    with open(DOCS / "_build" / "test-html.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        marker = out / ".built-by-run"
        if not (marker.is_file() and marker.read_text() == run):
            shutil.rmtree(out, ignore_errors=True)
            _build_site(out)
            marker.write_text(run)
    return out


class _Links(HTMLParser):
    def __init__(self):
        super().__init__()
        self.links: list[tuple[str, str]] = []
        self.ids: set[str] = set()

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        for key in ("href", "src"):
            if a.get(key) and not (tag == "link" and a.get("rel") in ("canonical",)):
                self.links.append((tag, a[key]))


def _parse(path: Path) -> _Links:
    parser = _Links()
    parser.feed(path.read_text(encoding="utf-8"))
    return parser


def broken_internal_links(site: Path) -> list[str]:
    """Every href and src of every page that names a file of the site that is missing, or a missing id."""
    parsed: dict[Path, _Links] = {}

    def page(p: Path) -> _Links:
        if p not in parsed:
            parsed[p] = _parse(p)
        return parsed[p]

    broken = []
    for source in sorted(site.rglob("*.html")):
        for tag, link in page(source).links:
            parts = urlsplit(link)
            if parts.scheme or parts.netloc or link.startswith("//"):
                continue  # external (MathJax's CDN, Pinocchio's repository)
            target = (source.parent / unquote(parts.path)).resolve() if parts.path else source
            if target.is_dir():
                target = target / "index.html"
            if not target.is_file():
                broken.append(f"{source.relative_to(site)}: <{tag}> {link}")
            elif parts.fragment and target.suffix == ".html" and unquote(parts.fragment) not in page(target).ids:
                broken.append(f"{source.relative_to(site)}: <{tag}> {link} (no such anchor)")
    return broken


def _text(fragment: str) -> str:
    return re.sub(r"\s+", " ", html.unescape(re.sub(r"<[^>]+>", " ", fragment))).strip()


def _letters(text: str) -> str:
    return re.sub(r"[\W_]+", "", text).lower()


def _first_paragraph(body: str) -> str:
    """The letters of an entry's first paragraph, after the "Bases: ..." line of a class."""
    for paragraph in re.findall(r"<p>(.*?)</p>", body[:20000], re.S):
        text = _text(paragraph)
        if not text.startswith("Bases:"):
            return _letters(text)
    return ""


def _rendered_summary(doc: str) -> str:
    """A docstring's first paragraph as its words will read in HTML: roles reduced to their text."""
    first = doc.strip().split("\n\n")[0]
    first = re.sub(
        r":\w+:`(~?)([^`<]*?)(?:\s*<[^>]*>)?`",
        lambda m: m.group(2).rsplit(".", 1)[-1] if m.group(1) else m.group(2),
        first,
    )
    return first


@pytest.mark.slow
def test_site_links_and_images_resolve(site):
    pages = list(site.rglob("*.html"))
    assert len(pages) > 20
    broken = broken_internal_links(site)
    assert not broken, f"{len(broken)} broken internal links:\n" + "\n".join(broken[:40])


@pytest.mark.slow
def test_built_api_reference_has_every_name_with_its_docstring(site):
    missing, undocumented = [], []
    for ns, module in expected_namespaces().items():
        page = site / "api" / "generated" / f"{ns}.html"
        assert page.is_file(), f"no API page for {ns}"
        text = page.read_text(encoding="utf-8")
        for name in module.__all__:
            obj = getattr(module, name)
            anchor = f'id="{ns}.{name}"'
            if anchor not in text:
                missing.append(f"{ns}.{name}")
                continue
            if not _is_documentable(obj):
                continue
            after = text[text.index(anchor) :]
            body = after[after.index("<dd>") :]
            shown = _first_paragraph(body)
            alias = re.search(r'The same object as <a class="reference internal" href="([^"#]*)#([^"]+)"', body[:2000])
            if alias:  # documented in full at its first public name: check it there
                target = (page.parent / alias.group(1)).read_text(encoding="utf-8")
                after = target[target.index(f'id="{alias.group(2)}"') :]
                body = after[after.index("<dd>") :]
                shown = _first_paragraph(body)
            want = _letters(_rendered_summary(inspect.getdoc(obj)))[:40]
            if want not in shown:
                undocumented.append(f"{ns}.{name}: expected {want!r} in {shown[:80]!r}")
    assert not missing, f"not in the built API reference: {missing}"
    assert not undocumented, "docstrings not shown:\n" + "\n".join(undocumented)


_HARNESS = """<!DOCTYPE html><html><head><meta charset="utf-8"><style>
html, body {{ margin: 0; padding: 0; overflow: hidden; }} iframe {{ border: 0; display: block; }}
</style></head><body><iframe id="f" width="{w}" height="{h}" src="{url}"></iframe><pre id="result">pending</pre>
<script>
const frame = document.getElementById("f");
frame.addEventListener("load", () => setTimeout(() => {{
  const doc = frame.contentDocument, base = frame.contentWindow.location.href;
  const rect = el => {{ const r = el.getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom]; }};
  const imgs = Array.from(doc.images);
  const figure = imgs.find(i => i.naturalWidth >= 200 && i.getBoundingClientRect().width >= 200);
  const h1 = doc.querySelector("h1");
  const broken = [];
  const seen = new Set();
  for (const a of doc.querySelectorAll("a[href]")) {{
    const url = new URL(a.getAttribute("href"), base);
    if (url.protocol !== "file:") continue;
    const file = url.href.split("#")[0];
    if (seen.has(url.href)) continue;
    seen.add(url.href);
    const xhr = new XMLHttpRequest();
    try {{ xhr.open("GET", file, false); xhr.send(); }} catch (e) {{ broken.push(url.href + " " + e); continue; }}
    if (!xhr.responseText) {{ broken.push(url.href); continue; }}
    if (url.hash.length > 1 && file.endsWith(".html")) {{
      const other = new DOMParser().parseFromString(xhr.responseText, "text/html");
      if (!other.getElementById(decodeURIComponent(url.hash.slice(1)))) broken.push(url.href + " (anchor)");
    }}
  }}
  document.getElementById("result").textContent = JSON.stringify({{
    title: doc.title, h1: h1 ? h1.textContent : null, h1_rect: h1 ? rect(h1) : null,
    images: imgs.length, images_loaded: imgs.filter(i => i.complete && i.naturalWidth > 0).length,
    images_broken: imgs.filter(i => !(i.complete && i.naturalWidth > 0)).map(i => i.src),
    figure: figure ? figure.src : null, figure_rect: figure ? rect(figure) : null,
    stylesheets: doc.styleSheets.length, links: seen.size, broken: broken,
    height: doc.documentElement.scrollHeight,
  }});
}}, 500));
</script></body></html>
"""


def _chromium(args: list[str], timeout: float = 120) -> str:
    from mm_dyn import viz

    exe = viz.find_browser()
    if exe is None:
        message = (
            "headless Chromium not found on the PATH: the docs' browser test needs it (`apt-get install chromium`)"
        )
        if os.environ.get("CI", "").lower() in ("1", "true", "yes"):
            pytest.fail(message + "; under CI it is required (.ci/run installs it)")
        pytest.skip(message)
    flags = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--hide-scrollbars",
        "--allow-file-access-from-files",
        "--proxy-server=http://127.0.0.1:9",  # offline: an external resource fails instead of hanging
        "--proxy-bypass-list=<-loopback>",
    ]
    proc = subprocess.run([exe, *flags, *args], capture_output=True, text=True, timeout=timeout)
    return proc.stdout


def _open_in_browser(site: Path, page: str, tmp_path: Path, width: int = 1280) -> tuple[dict, np.ndarray]:
    """What Chromium found on the page (title, images, links), and its screenshot (H, W, 3)."""
    from PIL import Image

    url = (site / page).as_uri()
    probe = tmp_path / f"probe_{page.replace('/', '_')}.html"
    probe.write_text(_HARNESS.format(w=width, h=900, url=url), encoding="utf-8")
    dom = _chromium(["--virtual-time-budget=15000", "--dump-dom", probe.as_uri()])
    match = re.search(r'<pre id="result">(.*?)</pre>', dom, re.S)
    assert match and match.group(1) != "pending", f"{page}: the page did not finish loading in Chromium"
    found = json.loads(html.unescape(match.group(1)))
    height = int(min(max(found["height"], 900), 6000))
    shot_page = tmp_path / f"shot_{page.replace('/', '_')}.html"
    shot_page.write_text(_HARNESS.format(w=width, h=height, url=url), encoding="utf-8")
    png = tmp_path / f"{page.replace('/', '_')}.png"
    _chromium(
        ["--virtual-time-budget=15000", f"--window-size={width},{height}", f"--screenshot={png}", shot_page.as_uri()]
    )
    assert png.is_file(), f"{page}: Chromium wrote no screenshot"
    return found, np.asarray(Image.open(png).convert("RGB"), dtype=float)


def _region(shot: np.ndarray, rect) -> np.ndarray:
    x0, y0, x1, y1 = (round(c) for c in rect)
    return shot[max(y0, 0) : min(y1, shot.shape[0]), max(x0, 0) : min(x1, shot.shape[1])]


@pytest.mark.slow
@pytest.mark.parametrize(
    ("page", "title", "figure"),
    [
        ("index.html", "mm-dyn", True),
        ("api/index.html", "API reference", False),
        ("notebooks/01_modelling.html", "Modelling a mobile manipulator", True),
    ],
)
def test_pages_render_in_chromium(site, tmp_path, page, title, figure):
    found, shot = _open_in_browser(site, page, tmp_path)
    print(f"{page}: {json.dumps({k: v for k, v in found.items() if k != 'broken'})}")
    assert title in found["title"] and "mm-dyn" in found["title"]
    assert found["h1"] and title in found["h1"]
    assert found["stylesheets"] >= 2, "the theme's stylesheets did not load"
    assert not found["broken"], f"{page}: broken links {found['broken'][:10]}"
    assert not found["images_broken"], f"{page}: images that did not load {found['images_broken']}"
    assert found["links"] >= 10
    # the screenshot: the title is drawn (dark text on a light page) ...
    heading = _region(shot, found["h1_rect"])
    assert heading.size and (heading.mean(axis=2) < 110).mean() > 0.02, f"{page}: no title drawn"
    assert shot.mean() > 180, f"{page}: the page is not the light theme's"
    # ... and the figure is drawn where the page lays it out (a picture, not a blank box)
    if figure:
        assert found["figure"], f"{page}: no figure image"
        drawn = _region(shot, found["figure_rect"])
        assert drawn.shape[0] > 100 and drawn.shape[1] > 100
        assert drawn.std() > 15, f"{page}: the figure's area is blank (std {drawn.std():.1f})"
