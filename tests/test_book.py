"""The static book (``make book``): every notebook has a page, every page's images exist.

The build reuses the notebooks that tests/test_notebooks.py executed in this session (its cache),
so the course runs once; the Jupyter Book build itself takes seconds.
"""

from __future__ import annotations

import base64
import importlib.util
import re
from html.parser import HTMLParser
from pathlib import Path

import nbformat
import pytest

from test_notebooks import NOTEBOOKS, _run

ROOT = Path(__file__).resolve().parents[1]
PNG = b"\x89PNG\r\n\x1a\n"


def _builder():
    spec = importlib.util.spec_from_file_location("book_build", ROOT / "book" / "build.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


class _Page(HTMLParser):
    def __init__(self):
        super().__init__()
        self.images, self.h1, self._in_h1 = [], "", False

    def handle_starttag(self, tag, attrs):
        if tag == "img":
            self.images.append(dict(attrs).get("src", ""))
        self._in_h1 = self._in_h1 or tag == "h1"

    def handle_endtag(self, tag):
        if tag == "h1":
            self._in_h1 = False

    def handle_data(self, data):
        if self._in_h1:
            self.h1 += data


def _parse(path: Path) -> _Page:
    page = _Page()
    page.feed(path.read_text(encoding="utf-8"))
    return page


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    executed = tmp_path_factory.mktemp("executed")
    for path in NOTEBOOKS:
        nb, _, _ = _run(path)
        nbformat.write(nb, executed / path.name)
    return _builder().build(tmp_path_factory.mktemp("book"), executed)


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
