"""docs/: a page per experiment, links that resolve, and module docstrings kept to a contract.

The budgets. A library module's docstring states its contract (what it models, units,
frames, the paper's equations) and is read through ``help(module)``: 30 lines keep it on
one terminal screen with pydoc's header, as pink's and mink's modules are, and every
module fitted it once the reasoning moved to docs/. An experiment's docstring must also
list every parameter with its source (the project's rule), which is as long as the
experiment has parameters, so its budget leaves that section out: 40 lines for the
summary, what it reproduces, the findings and the pointer to its page.
"""

import ast
import re
from pathlib import Path

import pytest

from interact.cli import experiment_summaries
from interact.report import _section

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
LIBRARY_DOCSTRING_LINES = 30
EXPERIMENT_PROSE_LINES = 40
EXPERIMENTS = sorted(experiment_summaries())
LIBRARY_MODULES = sorted((ROOT / "interact").rglob("*.py"))
PAGES = sorted(DOCS.rglob("*.md"))
LINK = re.compile(r"\[[^\]]*\]\(([^)\s]+)\)")
DOCS_PATH = re.compile(r"docs/[\w./-]+\.md")  # a page a docstring names (not ``NAME.md``)


def _docstring(path: Path) -> str:
    return ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""


def test_the_experiments_are_found():
    assert {"capisani2012", "hold_and_press", "faults"} <= set(EXPERIMENTS)


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_every_experiment_has_a_docs_page_listed_in_the_index(name):
    page = DOCS / "experiments" / f"{name}.md"
    assert page.is_file(), f"{name} has no docs page {page.relative_to(ROOT)}"
    assert page.read_text(encoding="utf-8").startswith(f"# {name}: ")
    assert f"(experiments/{name}.md)" in (DOCS / "README.md").read_text(encoding="utf-8")


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_every_experiment_docstring_keeps_its_summary_sources_findings_and_pointer(name):
    doc = _docstring(ROOT / "experiments" / f"{name}.py")
    assert doc.splitlines()[0].strip(), "the summary line `interact list` reads"
    sources = _section(doc, "Parameters and sources")
    findings = _section(doc, "What the simulation shows")
    assert sources and findings, "the sections the report reads by name"
    assert f"docs/experiments/{name}.md" in doc
    prose = len(doc.splitlines()) - len(sources.splitlines())
    assert prose <= EXPERIMENT_PROSE_LINES, (
        f"{name}: {prose} lines besides its parameters; move the reasoning to its docs page"
    )


@pytest.mark.parametrize("path", LIBRARY_MODULES, ids=lambda p: str(p.relative_to(ROOT)))
def test_no_library_module_docstring_exceeds_its_budget(path):
    lines = len(_docstring(path).splitlines())
    assert lines <= LIBRARY_DOCSTRING_LINES, (
        f"{path.relative_to(ROOT)}: a {lines}-line module docstring; keep the contract "
        f"(<= {LIBRARY_DOCSTRING_LINES} lines) and move the reasoning to docs/design/"
    )


@pytest.mark.parametrize("page", [*PAGES, ROOT / "README.md"], ids=lambda p: p.name)
def test_every_relative_link_of_the_docs_resolves(page):
    text = page.read_text(encoding="utf-8")
    for target in LINK.findall(text):
        if re.match(r"[a-z]+:", target) or target.startswith("#"):
            continue  # a URL or an anchor in the page
        resolved = (page.parent / target.split("#")[0]).resolve()
        assert resolved.exists(), f"{page.relative_to(ROOT)}: the link {target} goes nowhere"


def test_every_docs_page_a_docstring_names_exists():
    named = set()
    for path in [*LIBRARY_MODULES, *sorted((ROOT / "experiments").glob("*.py"))]:
        text = path.read_text(encoding="utf-8")
        named |= {(path, found) for found in DOCS_PATH.findall(text) if "NAME" not in found}
    assert named, "no module points to docs/"
    missing = [
        f"{p.relative_to(ROOT)}: {found}" for p, found in named if not (ROOT / found).is_file()
    ]
    assert not missing, missing


def test_every_docs_page_is_reachable_from_the_index():
    index = (DOCS / "README.md").read_text(encoding="utf-8")
    linked = {(DOCS / target).resolve() for target in LINK.findall(index)}
    orphans = [
        str(p.relative_to(ROOT))
        for p in PAGES
        if p.name != "README.md" and p.resolve() not in linked
    ]
    assert not orphans, orphans
