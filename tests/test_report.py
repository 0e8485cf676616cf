"""The per-run HTML report and the index over runs: every claim, figure and case present."""

import base64
import json
import re
import shutil
from html.parser import HTMLParser

import matplotlib.pyplot as plt
import pytest
from matplotlib.figure import Figure

from interact import ConfigurationError
from interact.cli import main
from interact.experiment import Result, SeedClaim, write_result
from interact.report import docs_page, markdown_html, write_index, write_report

SEED_CASES = {seed: {"grip": {"slip_mm": 4.0 + seed, "force_n": 2.0}} for seed in range(5)}
CLAIMS = [
    SeedClaim.at_most("the slip stays below 10 mm (mm)", lambda c: c["grip"]["slip_mm"], 10.0),
    SeedClaim.at_most(
        "the slip stays below 5 mm (mm)",
        lambda c: c["grip"]["slip_mm"],
        5.0,
        reason="the catch needs that much finger travel",
    ),
]
DOCSTRING = """Grip: a synthetic experiment for the report's tests.

Parameters and sources:
    slip gain 0.7: Table 3.
        (a continuation line)

What the simulation shows: the second claim fails by design.
"""


class _Page(HTMLParser):
    """The parts of a page the tests look at: text, images, iframes, table rows."""

    def __init__(self) -> None:
        super().__init__()
        self.text: list[str] = []
        self.images: list[dict[str, str]] = []
        self.frames: list[dict[str, str]] = []
        self.failing_rows = 0
        self.links: list[str] = []

    def handle_starttag(self, tag, attrs):
        attributes = {k: v or "" for k, v in attrs}
        if tag == "img":
            self.images.append(attributes)
        elif tag == "iframe":
            self.frames.append(attributes)
        elif tag == "tr" and attributes.get("class") == "fail":
            self.failing_rows += 1
        elif tag == "a":
            self.links.append(attributes.get("href", ""))

    def handle_data(self, data):
        self.text.append(data)


def _parsed(path) -> _Page:
    page = _Page()
    page.feed(path.read_text(encoding="utf-8"))
    return page


def _result(name="grip") -> Result:
    claims = [claim.judge(list(SEED_CASES.values())) for claim in CLAIMS]
    figure = Figure(figsize=(3, 2))
    figure.subplots().plot([0, 1], [0, 1])
    return Result(
        name,
        cases={"grip": {"slip_mm": 6.0, "force_n": 2.0}},
        claims=claims,
        figures={"fig1_slip": figure},
        parameters={"gain": 0.7},
        seed_cases=SEED_CASES,
        showcase_seed=0,
    )


def test_the_report_holds_every_claim_figure_case_and_parameter(tmp_path):
    write_result(_result(), tmp_path)
    write_report(tmp_path, DOCSTRING)
    page = _parsed(tmp_path / "index.html")
    text = " ".join(page.text)
    for claim in CLAIMS:
        assert claim.text in text
    assert "the catch needs that much finger travel" in text  # the failing claim's reason
    assert page.failing_rows == 1 and "1 of 2 claims hold" in text
    assert "slip_mm" in text and "force_n" in text and "gain" in text
    assert "slip gain 0.7: Table 3." in text and "(a continuation line)" in text
    assert "the second claim fails by design." in text
    (image,) = page.images
    png = (tmp_path / "fig1_slip.png").read_bytes()
    assert image["src"] == "data:image/png;base64," + base64.b64encode(png).decode("ascii")
    assert page.frames == []  # no replay was written


def test_the_replay_is_embedded_as_the_frames_own_document(tmp_path):
    write_result(_result(), tmp_path)
    replay = "<html><body><script>var scene = 'a & b';</script></body></html>"
    (tmp_path / "replay.html").write_text(replay, encoding="utf-8")
    write_report(tmp_path, DOCSTRING)
    (frame,) = _parsed(tmp_path / "index.html").frames
    assert frame["srcdoc"] == replay  # the parser unescapes the attribute


def test_every_run_writes_its_report(tmp_path):
    write_result(_result(), tmp_path)
    page = _parsed(tmp_path / "index.html")
    assert "the slip stays below 10 mm (mm)" in " ".join(page.text)


def test_the_index_lists_each_run_with_its_claim_count(tmp_path):
    first, second = tmp_path / "a", tmp_path / "b"
    write_result(_result("grip"), first)
    write_result(_result("press"), second)
    index = write_index([first, second], tmp_path / "index.html")
    page = _parsed(index)
    text = " ".join(page.text)
    assert "grip" in text and "press" in text and text.count("1/2") == 2
    assert page.links == [(first / "index.html").as_uri(), (second / "index.html").as_uri()]


def test_the_report_embeds_the_experiments_docs_page(tmp_path):
    """An experiment with a page under docs/experiments/ gets it in its report, as HTML."""
    page = docs_page("hold_and_press")
    assert page is not None and page.is_file()
    write_result(_result("hold_and_press"), tmp_path)  # the report reads the real module
    report = (tmp_path / "index.html").read_text(encoding="utf-8")
    text = " ".join(_parsed(tmp_path / "index.html").text)
    assert "docs/experiments/hold_and_press.md" in text
    first_heading = next(
        line.lstrip("# ") for line in page.read_text().splitlines() if line.startswith("# ")
    )
    assert first_heading in text  # the page itself, not only a pointer to it
    assert '<div class="docs">' in report and '<a href="#docs">' in report
    assert "No documentation page" not in text
    # The module's own sections are still there: its findings and its parameters' sources.
    assert "What the simulation shows" in text and "Their sources" in text


def test_a_missing_docs_page_is_said_so_and_the_report_is_still_written(tmp_path):
    write_result(_result("grip"), tmp_path)  # no experiment, no page
    text = " ".join(_parsed(tmp_path / "index.html").text)
    assert "No documentation page for grip: docs/experiments/grip.md was not found" in text
    assert str(docs_page("grip")) in text  # where it looked
    assert "the slip stays below 10 mm (mm)" in text  # the rest of the report is whole


def test_docs_page_refuses_names_that_are_not_module_names():
    assert docs_page("../../etc/passwd") is None
    assert docs_page("") is None
    assert docs_page("hold_and_press").name == "hold_and_press.md"


def test_markdown_is_rendered_simply_and_escaped():
    text = """# Title <x>

A paragraph with `a < b` code, **bold**, a [link](../x.md), [x.md](../x.md)
and [a site](https://example.org/), continued on a second line.

* one item
  continued
* two

1. first
2. second

```
y = a & b
```

| a | b |
| --- | --- |
| 1 | 2 |
"""
    rendered = markdown_html(text, "docs/experiments")
    assert "<h3>Title &lt;x&gt;</h3>" in rendered
    assert (
        "<p>A paragraph with <code>a &lt; b</code> code, <b>bold</b>, a link (docs/x.md), "
        "docs/x.md and a site (https://example.org/), continued on a second line.</p>" in rendered
    )
    assert "<ul><li>one item continued</li><li>two</li></ul>" in rendered
    assert "<ol><li>first</li><li>second</li></ol>" in rendered
    assert "<pre><code>y = a &amp; b</code></pre>" in rendered
    assert "<tr><th>a</th><th>b</th></tr><tr><td>1</td><td>2</td></tr>" in rendered
    assert "href" not in rendered  # links name files of the sources, not targets


def test_a_folder_without_metrics_is_refused(tmp_path):
    with pytest.raises(ConfigurationError, match="metrics.json"):
        write_report(tmp_path)
    (tmp_path / "metrics.json").write_text(json.dumps({"experiment": "x"}))
    with pytest.raises(ConfigurationError, match="no claims"):
        write_report(tmp_path)


def test_the_command_writes_reports_and_an_index(tmp_path, capsys):
    first, second = tmp_path / "a", tmp_path / "b"
    write_result(_result("grip"), first)
    write_result(_result("press"), second)
    assert main(["report", str(first), str(second)]) == 0
    out = capsys.readouterr().out
    assert f"index: {tmp_path / 'index.html'}" in out
    assert (tmp_path / "index.html").exists()
    assert main(["report", str(tmp_path / "missing")]) == 2
    assert "metrics.json" in capsys.readouterr().err


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


@pytest.mark.skipif(CHROMIUM is None, reason="chromium is not installed")
def test_the_report_renders_offline_in_headless_chromium(tmp_path):
    """The page loads nothing from the network and its claims and figure are on screen."""
    from test_viz import run_chromium

    write_result(_result(), tmp_path)
    write_report(tmp_path, DOCSTRING)
    page = tmp_path / "index.html"
    text = page.read_text(encoding="utf-8")
    assert not re.search(r"""(src|href)\s*=\s*["']?(https?:)?//""", text), "a remote resource"
    dom = run_chromium("--virtual-time-budget=1000", "--dump-dom", page.as_uri()).stdout
    assert "the slip stays below 5 mm (mm)" in dom and 'class="fail"' in dom
    shot = tmp_path / "report.png"
    run_chromium("--window-size=1000,1400", f"--screenshot={shot}", page.as_uri())
    pixels = plt.imread(shot)[..., :3]
    assert (pixels < 0.5).any(axis=2).mean() > 0.01  # text and tables drawn on the white page
