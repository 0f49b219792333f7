"""The static book (``make book``): every notebook has a page, every page's images exist, the
search index covers every page, code cells are highlighted and every internal link resolves.

The build reuses the notebooks executed once in this session for tests/test_notebooks.py (the
``executed`` fixture), so the course runs once; the Jupyter Book build itself takes seconds. The search index is queried
with Node and MiniSearch as the pages load it, and once through the search box in Chromium
(skipped without Debian's /usr/bin/chromium, failed then when CI is set).
"""

from __future__ import annotations

import base64
import importlib.util
import json
import re
import subprocess
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlsplit

import nbformat
import pytest

from notebook_client import NOTEBOOKS
from test_browser import CHROMIUM, CHROMIUM_ARGS, _require_chromium

pytestmark = pytest.mark.integration

ROOT = Path(__file__).resolve().parents[1]
PNG = b"\x89PNG\r\n\x1a\n"
VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track", "wbr"}
SEARCH = """
import fs from 'node:fs';
import vm from 'node:vm';
import { createRequire } from 'node:module';
const [site, template] = process.argv.slice(1);
const MiniSearch = createRequire(`${template}/`)('minisearch');
const page = vm.createContext({});
page.window = page;
for (const name of ['search-terms.js', 'search-index.js']) {
  vm.runInContext(fs.readFileSync(`${site}/${name}`, 'utf8'), page);
}
const { options, index } = page.skinlabSearch;
const engine = MiniSearch.loadJS(index, { ...options, processTerm: page.skinlabSearchTerm });
const queries = JSON.parse(fs.readFileSync(0, 'utf8'));
console.log(JSON.stringify(queries.map((query) => engine.search(query).map((hit) => hit.url))));
"""


def _builder():
    spec = importlib.util.spec_from_file_location("book_build", ROOT / "book" / "build.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class _Page(HTMLParser):
    """A built page: its images, links and element ids, its h1, its code blocks ([class, text,
    folded in a <details>]), and the words of its article that the search indexes (not outputs,
    math or the sidebar)."""

    def __init__(self):
        super().__init__()
        self.images, self.links, self.ids, self.codes, self.words = [], [], set(), [], []
        self.h1, self._in_h1, self._open, self._skip, self._code = "", False, [], None, None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if tag == "img":
            self.images.append(attrs.get("src", ""))
        if tag in ("a", "link") and "href" in attrs:
            self.links.append(attrs["href"])
        if tag in ("img", "script") and "src" in attrs:
            self.links.append(attrs["src"])
        if "id" in attrs:
            self.ids.add(attrs["id"])
        if tag == "code" and self._open and self._open[-1][0] == "pre":
            self._code = [attrs.get("class", ""), "", any(t == "details" for t, _ in self._open)]
            self.codes.append(self._code)
        self._in_h1 = self._in_h1 or tag == "h1"
        if tag in VOID:
            return
        classes = attrs.get("class", "").split()
        if self._skip is None and ({"outputs", "katex", "math-display"} & set(classes)):
            self._skip = len(self._open)
        self._open.append((tag, "article" in [t for t, _ in self._open] or tag == "article"))

    def handle_endtag(self, tag):
        if tag == "h1":
            self._in_h1 = False
        if tag == "code":
            self._code = None
        open_tags = [t for t, _ in self._open]
        if tag in VOID or tag not in open_tags:
            return
        del self._open[len(open_tags) - 1 - open_tags[::-1].index(tag) :]
        if self._skip is not None and len(self._open) <= self._skip:
            self._skip = None

    def handle_data(self, data):
        if self._in_h1:
            self.h1 += data
        if self._code is not None:
            self._code[1] += data
        if self._skip is None and self._open and self._open[-1][1]:
            self.words += re.findall(r"[A-Za-z]+", data)


def _parse(path: Path) -> _Page:
    page = _Page()
    page.feed(path.read_text(encoding="utf-8"))
    return page


@pytest.fixture(scope="module")
def site(tmp_path_factory, executed):
    folder = tmp_path_factory.mktemp("executed")
    for path in NOTEBOOKS:
        nbformat.write(executed(path).notebook, folder / path.name)
    return _builder().build(tmp_path_factory.mktemp("book"), folder)


def _plain(title: str) -> str:
    """A title without MyST's typographic quotes (it renders ' as ’)."""
    return title.strip().translate(str.maketrans("‘’“”", "''\"\""))


def _pages(site: Path) -> dict[str, _Page]:
    return {path.name: _parse(path) for path in sorted(site.glob("*.html"))}


def test_every_notebook_has_a_page_with_its_outputs(site):
    pages = _pages(site)
    by_title = {_plain(page.h1): name for name, page in pages.items()}
    for path in NOTEBOOKS:
        title = _plain(nbformat.read(path, as_version=4).cells[0].source.splitlines()[0].removeprefix("# "))
        if title not in by_title:
            pytest.fail(f"{path.name} ({title!r}) has no page; pages: {sorted(by_title)}")
        name = by_title[title]
        if not pages[name].images:
            pytest.fail(f"{name} ({path.name}) shows no image")
        text = (site / name).read_text(encoding="utf-8")
        if "a live widget: open the notebook" in text:
            pytest.fail(f"{name} has a widget view that was not turned into its state")
        assert f'href="{name}"' in (site / "index.html").read_text(encoding="utf-8")


def test_every_image_of_every_page_exists(site):
    checked = 0
    for name, page in _pages(site).items():
        for src in page.images:
            if re.match(r"^[a-z]+:", src) or src.startswith("/"):
                pytest.fail(f"{name}: image {src!r} is not a relative path inside the site")
            file = (site / src).resolve()
            if not (file.is_file() and file.is_relative_to(site.resolve())):
                pytest.fail(f"{name}: image {src!r} is missing from the build")
            if file.suffix == ".png" and file.read_bytes()[:8] != PNG:
                pytest.fail(f"{name}: {src} is not a PNG")
            checked += 1
    assert checked > len(NOTEBOOKS)


def _search(site: Path, queries: list[str]) -> list[list[str]]:
    """The URLs that the site's search index returns for each query, best first (MiniSearch in Node)."""
    env = _builder()._jupyter_book_env()
    command = ["node", "--input-type=module", "-e", SEARCH, str(site), str(ROOT / "book" / "template")]
    done = subprocess.run(command, input=json.dumps(queries), capture_output=True, text=True, env=env, check=True)
    return json.loads(done.stdout)


def test_solutions_stay_folded_and_other_code_open(site):
    pages = _pages(site)
    for path in NOTEBOOKS:
        name = next(n for n, p in pages.items() if _plain(p.h1).startswith(path.name[:2] + " "))
        cells = [c for c in nbformat.read(path, as_version=4).cells if c.cell_type == "code" and c.source.strip()]
        hidden = [c.source.strip() for c in cells if c.metadata.get("jupyter", {}).get("source_hidden")]
        folded = [text.strip() for _, text, in_details in pages[name].codes if in_details]
        if folded != hidden:
            pytest.fail(f"{name}: {len(folded)} folded code blocks, {len(hidden)} cells hidden in {path.name}")
        if any(text.strip() in hidden for _, text, in_details in pages[name].codes if not in_details):
            pytest.fail(f"{name} shows a solution unfolded")
    assert "<summary>show the solution</summary>" in (site / "keyframe-animation.html").read_text(encoding="utf-8")


def test_the_search_index_holds_a_word_from_every_page(site):
    pages = _pages(site)
    words = {name: max(page.words, key=lambda w: (len(w), w)) for name, page in pages.items()}
    for (name, word), urls in zip(words.items(), _search(site, list(words.values()))):
        if name not in {url.split("#")[0] for url in urls}:
            pytest.fail(f"searching {word!r} (from {name}) does not find {name}: {urls[:5]}")


def test_the_search_finds_known_terms_in_their_sections(site):
    queries = {
        "candy wrapper": "artifacts.html",
        "gimbal lock": "quaternions.html#euler-angles-and-gimbal-lock",
        "kvaternion": "glossary.html",  # the glossary's "kvaternión", without its accent
        "rotateVector": "the-shader.html",
        "FABRIK": "inverse-kinematics.html",
    }
    for (query, expected), urls in zip(queries.items(), _search(site, list(queries))):
        if not any(url.startswith(expected) for url in urls[:5]):
            pytest.fail(f"searching {query!r} does not find {expected} in the first five: {urls[:5]}")
    assert _search(site, ["xylophonequartz"]) == [[]]


def test_code_cells_are_highlighted_as_python_and_the_shaders_as_glsl(site):
    pages = _pages(site)
    for path in NOTEBOOKS:
        name = next(n for n, p in pages.items() if _plain(p.h1).startswith(path.name[:2] + " "))
        python = any("language-python" in classes.split() for classes, _, _ in pages[name].codes)
        if not python or '<span class="hljs-keyword">import</span>' not in (site / name).read_text(encoding="utf-8"):
            pytest.fail(f"{name} ({path.name}) has no code block highlighted as Python")
    shader = (site / "the-shader.html").read_text(encoding="utf-8")
    glsl = [text for classes, text, _ in pages["the-shader.html"].codes if "language-glsl" in classes.split()]
    assert any("uniform vec4 boneRotation[MAX_BONES];" in text for text in glsl)
    assert '<span class="hljs-type">vec4</span>' in shader
    assert '<span class="hljs-keyword">def</span>' in shader


def test_every_internal_link_resolves(site):
    pages, checked = _pages(site), 0
    for name, page in pages.items():
        for link in page.links:
            parts = urlsplit(link)
            if parts.scheme or parts.netloc:
                continue
            target = unquote(parts.path) or name
            if not (site / target).is_file():
                pytest.fail(f"{name}: {link!r} points at a file that is not in the site")
            if parts.fragment:
                ids = pages[target].ids if target in pages else set()
                if unquote(parts.fragment) not in ids:
                    pytest.fail(f"{name}: {link!r} points at an id that {target} does not have")
            checked += 1
    assert checked > 20 * len(pages)


def test_a_notebook_or_doc_named_in_the_prose_links_to_its_page(site):
    quaternions = (site / "quaternions.html").read_text(encoding="utf-8")
    assert '(<a href="keyframe-animation.html">notebook 06</a> uses it for key frames)' in quaternions
    start = (site / "start-here.html").read_text(encoding="utf-8")
    assert '<a href="binding-weights.html">notebooks 04</a> and <a href="the-shader.html">05</a>' in start
    assert "Notebooks 00–03 need" in start  # not a link to the page itself
    assert 'full list is in <a href="conventions.html"><code>docs/conventions.md</code></a>.' in quaternions


def test_every_page_links_the_table_of_contents_and_its_neighbours(site):
    pages = _pages(site)
    order = list(dict.fromkeys(["index.html", *(link for link in pages["index.html"].links if link in pages)]))
    assert sorted(order) == sorted(pages)
    for number, name in enumerate(order):
        text = (site / name).read_text(encoding="utf-8")
        for neighbour, rel in ((number - 1, "prev"), (number + 1, "next")):
            if 0 <= neighbour < len(order) and f'href="{order[neighbour]}" rel="{rel}"' not in text:
                pytest.fail(f"{name} has no {rel} link to {order[neighbour]}")
        if not set(order[1:]) <= set(pages[name].links):
            pytest.fail(f"{name}'s sidebar misses {sorted(set(order[1:]) - set(pages[name].links))}")


@pytest.mark.browser
def test_the_search_box_finds_terms_and_opens_their_sections(site):
    _require_chromium()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as driver:
        browser = driver.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        try:
            page = browser.new_page()
            errors = []
            page.on("pageerror", lambda error: errors.append(str(error)))
            page.goto((site / "index.html").as_uri())
            assert page.locator("#search-results").is_hidden()
            page.keyboard.press("/")
            page.keyboard.type("gimbal lock")
            first = page.locator("#search-results a").first
            first.wait_for()
            assert "gimbal" in first.inner_text().lower() and page.locator("#toc").is_hidden()
            assert page.locator("#search-results mark").count() >= 2
            page.keyboard.press("Enter")
            page.wait_for_url("**/quaternions.html#euler-angles-and-gimbal-lock")
            assert page.locator("#euler-angles-and-gimbal-lock").is_visible()
            page.fill("#search", "candy wrapper")
            page.locator("#search-results a").first.wait_for()
            second = page.locator("#search-results a").nth(1).get_attribute("href")
            for key in ("ArrowDown", "ArrowDown", "ArrowDown", "ArrowUp"):
                page.keyboard.press(key)
            page.keyboard.press("Enter")
            page.wait_for_url(f"**/{second}")
            page.set_viewport_size({"width": 1280, "height": 560})
            page.goto((site / "real-rigs.html").as_uri())  # the last chapter: below the sidebar's fold
            entry = page.locator(".sidebar li.current > a").bounding_box()
            assert entry["y"] >= 0 and entry["y"] + entry["height"] <= 560
            assert errors == []
        finally:
            browser.close()


def test_a_name_that_myst_reads_as_a_citation_stays_as_written(site):
    # notebook 10 credits the Fox's animation to "@tomkranis"; the book has no bibliography
    assert "animation CC-BY 4.0 by @tomkranis;" in (site / "real-rigs.html").read_text(encoding="utf-8")
    assert _search(site, ["tomkranis"])[0][0].startswith("real-rigs.html")


def test_glossary_conventions_and_architecture_pages(site):
    titles = {_plain(page.h1): name for name, page in _pages(site).items()}
    glossary = (site / titles["Glossary: English and the thesis's Slovak"]).read_text(encoding="utf-8")
    assert "<table" in glossary and "kvaternión" in glossary
    for doc in ("conventions.md", "architecture.md"):
        title = _plain((ROOT / "docs" / doc).read_text(encoding="utf-8").splitlines()[0].removeprefix("# "))
        if title not in titles:
            pytest.fail(f"docs/{doc} ({title!r}) has no page")
    assert (site / "katex" / "katex.min.css").is_file() and (site / "site.css").is_file()


# ----------------------------------------------------------- widget state, without a build
def _state(models: dict) -> dict:
    return {"application/vnd.jupyter.widget-state+json": {"state": models, "version_major": 2, "version_minor": 0}}


def test_a_widget_view_becomes_the_images_outputs_and_values_of_its_state():
    png = base64.b64encode(PNG + b"rest").decode()
    figure = {"output_type": "display_data", "metadata": {}, "data": {"image/png": png, "text/plain": "fig"}}
    models = {
        "box": {"model_name": "VBoxModel", "state": {"children": ["IPY_MODEL_s1", "IPY_MODEL_s2", "IPY_MODEL_img"]}},
        "s1": {"model_name": "FloatSliderModel", "state": {"description": "bend", "value": 90.0}},
        "s2": {
            "model_name": "DropdownModel",
            "state": {"description": "method", "index": 1, "_options_labels": ["lbs", "dqs"]},
        },
        "img": {
            "model_name": "ImageModel",
            "state": {"format": "jpeg"},
            "buffers": [{"path": ["value"], "encoding": "base64", "data": png}],
        },
        "out": {"model_name": "OutputModel", "state": {"outputs": [figure]}},
        "canvas": {"model_name": "RendererModel", "state": {}},
    }
    nb = nbformat.v4.new_notebook(metadata={"widgets": _state(models)})
    view = "application/vnd.jupyter.widget-view+json"
    for model_id in ("box", "out", "canvas"):
        cell = nbformat.v4.new_code_cell("x")
        cell.outputs = [nbformat.v4.new_output("display_data", data={view: {"model_id": model_id}, "text/plain": "w"})]
        nb.cells.append(cell)

    assert _builder().staticize(nb) == 3
    nbformat.validate(nb)
    assert "widgets" not in nb.metadata
    box, out, canvas = ([o.data for o in cell.outputs] for cell in nb.cells)
    assert all(view not in data for data in box + out + canvas)
    assert "bend = 90.0 · method = dqs" in box[1]["text/html"]
    assert box[2]["image/jpeg"] == png
    assert out[1]["image/png"] == png
    assert "no picture" in canvas[1]["text/html"]
