"""One self-contained HTML page per run, readable offline, and an index over runs.

:func:`write_report` turns a results folder (what :func:`interact.experiment.write_result`
writes: ``metrics.json``, the PNG figures, ``replay.html``) into ``index.html``: the
experiment and what it reproduces (its module docstring's summary), the claims table
(claim, statistic, value, comparison sign, bound, how many seeds it held on, and the
reason the experiment gives where it does not hold), the parameters with the sources
the docstring states, the per-case metrics (median over the seeds and the 5-95 %
band), every figure, the meshcat replay, and the experiment's documentation page
(``docs/experiments/NAME.md``: its reasoning, tuning history, deviations and findings).
Figures are embedded as PNG data, the replay as the iframe's own document and the
documentation page as HTML (:func:`markdown_html`), so the page is one file with nothing
fetched, readable offline wherever the results folder is moved.

:func:`write_index` writes one page over several results folders: each experiment with
its claim count, linked to its report.
"""

from __future__ import annotations

import base64
import html
import importlib.util
import json
import math
import posixpath
import re
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from interact._io import atomic_write_text
from interact.errors import ConfigurationError

__all__ = ["REPORT_NAME", "docs_page", "markdown_html", "write_index", "write_report"]

REPORT_NAME = "index.html"
"""The report's file name in a results folder."""

_COMPARISON_SIGNS = {"at_most": "&le;", "at_least": "&ge;"}
_STYLE = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 72em; color: #222; }
h1 { font-size: 1.6em; } h2 { font-size: 1.25em; margin-top: 2em; }
table { border-collapse: collapse; margin: 0.5em 0; font-size: 0.92em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.5em; text-align: left; vertical-align: top; }
th { background: #f3f3f3; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
tr.fail td { background: #fdecea; } tr.ok td.mark { color: #1b7a1b; }
tr.fail td.mark { color: #b00020; font-weight: bold; }
pre { background: #f7f7f7; padding: 0.8em; overflow-x: auto; font-size: 0.88em; }
figure { margin: 1em 0; } figure img { max-width: 100%; border: 1px solid #ddd; }
iframe { width: 100%; height: 36em; border: 1px solid #ccc; }
.scroll { overflow-x: auto; }
.docs { border-left: 3px solid #ddd; padding-left: 1em; }
.docs h3 { font-size: 1.1em; } .docs h4, .docs h5 { font-size: 1em; }
"""


def write_report(results: str | Path, docstring: str | None = None) -> Path:
    """Write ``index.html`` into a results folder; return its path.

    Args:
        results: The folder with ``metrics.json`` (and the figures and replay, if any).
        docstring: The experiment module's docstring (its summary, parameter sources and
            findings); None looks the experiment up in :mod:`interact.experiments`.

    Raises:
        ConfigurationError: No readable ``metrics.json`` in ``results``.
    """
    folder = Path(results)
    metrics = _read_metrics(folder)
    if docstring is None:
        docstring = _experiment_docstring(str(metrics.get("experiment", "")))
    page = _page(folder, metrics, docstring or "")
    path = folder / REPORT_NAME
    atomic_write_text(path, page)
    return path


def write_index(folders: Sequence[str | Path], path: str | Path) -> Path:
    """Write one page listing each results folder's experiment and claim count; return it.

    Args:
        folders: Results folders (each with ``metrics.json``; its report is linked).
        path: The index file to write.

    Raises:
        ConfigurationError: A folder without a readable ``metrics.json``.
    """
    target = Path(path)
    rows = []
    for folder in folders:
        metrics = _read_metrics(Path(folder))
        claims = metrics.get("claims", [])
        held = sum(bool(c.get("holds")) for c in claims)
        link = Path(folder).resolve() / REPORT_NAME
        name = html.escape(str(metrics.get("experiment", "?")))
        summary = html.escape(_summary_line(_experiment_docstring(str(metrics.get("experiment")))))
        seeds = len(metrics.get("seeds", []))
        rows.append(
            f'<tr class="{"ok" if held == len(claims) else "fail"}">'
            f'<td><a href="{html.escape(link.as_uri())}">{name}</a></td>'
            f'<td class="num">{held}/{len(claims)}</td><td class="num">{seeds}</td>'
            f"<td>{summary}</td></tr>"
        )
    body = (
        "<h1>interact: results</h1>"
        "<table><tr><th>experiment</th><th>claims holding</th><th>seeds</th>"
        "<th>what it runs</th></tr>" + "".join(rows) + "</table>"
    )
    atomic_write_text(target, _document("interact: results", body))
    return target


# ------------------------------------------------------------------ the page


def _page(folder: Path, metrics: Mapping[str, Any], docstring: str) -> str:
    name = str(metrics.get("experiment", "?"))
    claims = metrics.get("claims", [])
    held = sum(bool(c.get("holds")) for c in claims)
    seeds = metrics.get("seeds", [])
    parts = [
        f"<h1>{html.escape(name)}</h1>",
        f"<p>{html.escape(_summary_line(docstring))}</p>",
        f"<p><b>{held} of {len(claims)} claims hold</b> over {len(seeds)} seeds "
        f"({html.escape(_seed_text(seeds))}; the figures and the replay show seed "
        f"{html.escape(str(metrics.get('showcase_seed', '?')))}).</p>",
        "<h2>Claims</h2>",
        _claims_table(claims, len(seeds)),
    ]
    findings = _section(docstring, "What the simulation shows")
    if findings:
        parts += [
            "<h2>What the simulation shows</h2>",
            f"<p>{html.escape(findings)}</p>",
            '<p>The reasoning and the full findings: <a href="#docs">documentation</a> '
            "(below).</p>",
        ]
    parts += ["<h2>Per-case metrics</h2>", _cases_table(metrics)]
    figures = sorted(folder.glob("*.png"))
    if figures:
        parts.append("<h2>Figures</h2>")
        parts += [_figure(path) for path in figures]
    replay = folder / "replay.html"
    if replay.exists():
        parts += [
            "<h2>Replay</h2>",
            "<p>The showcase seed's run in 3-D (meshcat; drag to turn, scroll to zoom).</p>",
            f'<iframe title="replay" srcdoc="{html.escape(replay.read_text(encoding="utf-8"))}">'
            "</iframe>",
        ]
    parts += ["<h2>Parameters</h2>", _parameters_table(metrics.get("parameters", {}))]
    sources = _section(docstring, "Parameters and sources")
    if sources:
        parts += ["<p>Their sources, as the experiment states them:</p>"]
        parts.append(f"<pre>{html.escape(sources)}</pre>")
    parts += _docs_section(name)
    return _document(f"interact: {name}", "\n".join(parts))


def _docs_section(name: str) -> list[str]:
    """Return the experiment's documentation page, embedded, or a note that it is missing."""
    relative = f"docs/experiments/{name}.md"
    heading = '<h2 id="docs">Documentation: reasoning, tuning history, deviations</h2>'
    page = docs_page(name)
    if page is None or not page.is_file():
        where = "no docs folder beside the experiments" if page is None else str(page)
        return [
            heading,
            f"<p>No documentation page for {html.escape(name)}: {html.escape(relative)} "
            f"was not found ({html.escape(where)}). A source checkout of interact has "
            "one per experiment.</p>",
        ]
    return [
        heading,
        f"<p>The page {html.escape(relative)} of the interact sources, embedded so that "
        "this report stands alone (the files it names are paths in the sources).</p>",
        f'<div class="docs">{markdown_html(page.read_text(encoding="utf-8"), "docs/experiments")}'
        "</div>",
    ]


def _claims_table(claims: Iterable[Mapping[str, Any]], seeds: int) -> str:
    rows = []
    for claim in claims:
        holds = bool(claim.get("holds"))
        sign = _COMPARISON_SIGNS.get(str(claim.get("comparison")), "vs")
        fraction = claim.get("fraction_holding")
        on = "" if fraction is None else f"{round(fraction * seeds)} of {seeds}"
        reason = "" if holds else html.escape(str(claim.get("reason") or ""))
        rows.append(
            f'<tr class="{"ok" if holds else "fail"}"><td class="mark">'
            f"{'holds' if holds else 'fails'}</td><td>{html.escape(str(claim['claim']))}</td>"
            f"<td>{html.escape(str(claim.get('statistic') or ''))}</td>"
            f'<td class="num">{_number(claim.get("value"))}</td><td>{sign}</td>'
            f'<td class="num">{_number(claim.get("bound"))}</td><td>{on}</td>'
            f"<td>{reason}</td></tr>"
        )
    return (
        '<div class="scroll"><table><tr><th></th><th>claim</th><th>statistic</th>'
        "<th>value</th><th></th><th>bound</th><th>held on</th><th>why not</th></tr>"
        + "".join(rows)
        + "</table></div>"
    )


def _cases_table(metrics: Mapping[str, Any]) -> str:
    """One row per case, one column per metric: the median, its 5-95 % band on hover."""
    cases: Mapping[str, Mapping[str, Any]] = metrics.get("cases", {})
    spread = metrics.get("case_spread", {})
    names: list[str] = []
    for values in cases.values():
        names += [name for name in values if name not in names]
    header = "".join(f"<th>{html.escape(name)}</th>" for name in names)
    rows = []
    for case, values in cases.items():
        cells = []
        for name in names:
            if name not in values:
                cells.append("<td></td>")
                continue
            band = spread.get(case, {}).get(name, {})
            low, high = band.get("p05"), band.get("p95")
            tip = (
                ""
                if low is None or high is None
                else f"5-95 %: {_plain_number(low)} to {_plain_number(high)}"
            )
            cells.append(f'<td class="num" title="{tip}">{_number(values[name])}</td>')
        rows.append(f"<tr><th>{html.escape(case)}</th>{''.join(cells)}</tr>")
    note = "<p>Medians over the seeds; hover a number for its 5-95 % band.</p>"
    return (
        note
        + f'<div class="scroll"><table><tr><th>case</th>{header}</tr>{"".join(rows)}</table></div>'
    )


def _parameters_table(parameters: Mapping[str, Any]) -> str:
    rows = [
        f"<tr><td>{html.escape(key)}</td><td><code>"
        f"{html.escape(json.dumps(value, default=str))}</code></td></tr>"
        for key, value in parameters.items()
    ]
    return "<table><tr><th>parameter</th><th>value</th></tr>" + "".join(rows) + "</table>"


def _figure(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode("ascii")
    stem = html.escape(path.stem)
    return (
        f'<figure><img alt="{stem}" src="data:image/png;base64,{data}">'
        f"<figcaption>{stem}.png</figcaption></figure>"
    )


def _document(title: str, body: str) -> str:
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f"<title>{html.escape(title)}</title><style>{_STYLE}</style></head>"
        f"<body>\n{body}\n</body></html>\n"
    )


# ------------------------------------------------------------------ reading


def _read_metrics(folder: Path) -> dict[str, Any]:
    path = folder / "metrics.json"
    try:
        metrics = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as error:
        raise ConfigurationError(
            "results", str(folder), f"needs a readable metrics.json ({error})"
        ) from error
    if not isinstance(metrics, dict) or "claims" not in metrics:
        raise ConfigurationError("results", str(folder), "metrics.json has no claims")
    return metrics


def _experiment_docstring(name: str) -> str:
    """Return the docstring of ``interact.experiments.NAME``, or "" if there is none."""
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
        return ""
    import importlib

    try:
        module = importlib.import_module(f"interact.experiments.{name}")
    except ImportError:
        return ""
    return module.__doc__ or ""


def docs_page(name: str) -> Path | None:
    """Return the path of experiment ``name``'s page, ``docs/experiments/NAME.md``.

    The ``docs`` folder sits beside the ``experiments`` folder that
    :mod:`interact.experiments` is loaded from: the repository's root in a source
    checkout (and an editable install), ``interact/`` in a wheel, which ships it. The
    path is returned whether or not the file exists; None when the experiments package
    cannot be located or ``name`` is not a module name.
    """
    if not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name):
        return None
    spec = importlib.util.find_spec("interact.experiments")
    locations = list(spec.submodule_search_locations or []) if spec else []
    if not locations:
        return None
    return Path(locations[0]).resolve().parent / "docs" / "experiments" / f"{name}.md"


def markdown_html(text: str, base: str = "") -> str:
    """Render the Markdown of a docs page as simple HTML, with no dependency.

    What the pages use: ATX headings (``#`` renders as ``h3``, two levels below the
    report's own), paragraphs, ``*``/``-`` and numbered lists (indented continuation
    lines), fenced code blocks, tables, and inline code, bold and links. Everything else
    is text, escaped. A link is written as text, not as a hyperlink (its target is a
    file of the sources, which a moved results folder cannot reach): its text followed
    by its target's path from the repository's root, ``base`` being the page's folder
    there (``"docs/experiments"``); the path alone when it ends with the text.
    """
    out: list[str] = []
    lines = text.splitlines()
    index = 0
    while index < len(lines):
        line = lines[index]
        stripped = line.strip()
        if not stripped:
            index += 1
        elif stripped.startswith("```"):
            end = next(
                (k for k in range(index + 1, len(lines)) if lines[k].strip().startswith("```")),
                len(lines),
            )
            code = "\n".join(lines[index + 1 : end])
            out.append(f"<pre><code>{html.escape(code)}</code></pre>")
            index = end + 1
        elif heading := re.fullmatch(r"(#{1,6})\s+(.*?)\s*#*", stripped):
            level = min(len(heading.group(1)) + 2, 6)
            out.append(f"<h{level}>{_inline(heading.group(2), base)}</h{level}>")
            index += 1
        elif stripped.startswith("|"):
            end = index
            while end < len(lines) and lines[end].strip().startswith("|"):
                end += 1
            out.append(_table_html(lines[index:end], base))
            index = end
        elif _list_item(line):
            ordered = bool(re.match(r"\s*\d+[.)]\s", line))
            items: list[str] = []
            while index < len(lines) and lines[index].strip():
                item = _list_item(lines[index])
                if item is not None:
                    items.append(item)
                else:
                    items[-1] += " " + lines[index].strip()
                index += 1
            tag = "ol" if ordered else "ul"
            body = "".join(f"<li>{_inline(item, base)}</li>" for item in items)
            out.append(f"<{tag}>{body}</{tag}>")
        else:
            paragraph: list[str] = []
            while index < len(lines) and lines[index].strip():
                following = lines[index].strip()
                if paragraph and (following.startswith(("#", "```", "|")) or _list_item(following)):
                    break
                paragraph.append(following)
                index += 1
            out.append(f"<p>{_inline(' '.join(paragraph), base)}</p>")
    return "\n".join(out)


def _list_item(line: str) -> str | None:
    """Return the text of a list item starting on ``line`` (indented <= 3), else None."""
    match = re.match(r" {0,3}(?:[*-]|\d+[.)])\s+(.*)", line)
    return match.group(1) if match else None


def _table_html(rows: Sequence[str], base: str) -> str:
    cells = [
        [cell.strip() for cell in row.strip().strip("|").split("|")]
        for row in rows
        if not re.fullmatch(r"\|?[\s:|-]+\|?", row.strip())
    ]
    if not cells:
        return ""
    header = "".join(f"<th>{_inline(cell, base)}</th>" for cell in cells[0])
    body = "".join(
        "<tr>" + "".join(f"<td>{_inline(cell, base)}</td>" for cell in row) + "</tr>"
        for row in cells[1:]
    )
    return f'<div class="scroll"><table><tr>{header}</tr>{body}</table></div>'


def _inline(text: str, base: str) -> str:
    """Escape ``text``; render its inline code, bold and links (as text and path)."""
    parts = re.split(r"(`+)(.+?)\1", text)
    out = []
    for index in range(0, len(parts), 3):
        plain = html.escape(parts[index])
        plain = re.sub(r"\*\*(.+?)\*\*", r"<b>\1</b>", plain)
        plain = re.sub(
            r"\[([^\]]+)\]\(([^)\s]+)\)", lambda m: _link(m.group(1), m.group(2), base), plain
        )
        out.append(plain)
        if index + 2 < len(parts):
            out.append(f"<code>{html.escape(parts[index + 2])}</code>")
    return "".join(out)


def _link(text: str, target: str, base: str) -> str:
    """Return a link as text: ``text (path)``, or the path alone when it ends with ``text``."""
    if re.match(r"[A-Za-z][A-Za-z0-9+.-]*:", target) or target.startswith("#"):
        path = target  # a URL or an anchor: kept as written
    else:
        path = posixpath.normpath(posixpath.join(base, target))
    return path if path.endswith(text) else f"{text} ({path})"


def _summary_line(docstring: str) -> str:
    return docstring.strip().splitlines()[0] if docstring.strip() else ""


def _section(docstring: str, heading: str) -> str:
    """Return the docstring's block that starts with ``heading`` (the heading left out).

    The block runs to the first blank line after which the text goes on unindented (a
    new paragraph): a heading's indented list, or one paragraph.
    """
    lines = docstring.splitlines()
    for start, line in enumerate(lines):
        if not line.startswith(heading):
            continue
        block = [line[len(heading) :].lstrip(" :")]
        rest = lines[start + 1 :]
        for index, following in enumerate(rest):
            if not following.strip():
                upcoming = next((text for text in rest[index + 1 :] if text.strip()), "")
                if not upcoming.startswith((" ", "\t")):
                    break
            block.append(following)
        return "\n".join(block).strip()
    return ""


def _number(value: Any) -> str:
    if value is None:
        return "&infin;"  # metrics.json writes infinities as null
    if isinstance(value, bool):
        return str(value)
    if isinstance(value, (int, float)):
        if not math.isfinite(value):
            return "&infin;" if value > 0 else ("&minus;&infin;" if value < 0 else "NaN")
        return f"{value:.4g}"
    return html.escape(str(value))


def _plain_number(value: Any) -> str:
    return "inf" if value is None else f"{value:.4g}"


def _seed_text(seeds: Sequence[Any]) -> str:
    if not seeds:
        return "no seeds"
    if list(seeds) == list(range(seeds[0], seeds[0] + len(seeds))):
        return f"seeds {seeds[0]}-{seeds[-1]}"
    return "seeds " + ", ".join(str(s) for s in seeds)
