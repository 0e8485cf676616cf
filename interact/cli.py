"""The ``interact`` command: list and run the experiments, and report on their results.

    interact list
    interact run NAME [--out DIR] [--quick] [--seed N] [--seeds N|A:B|A,B,..]
                      [--workers N] [--no-replay] [--progress | --quiet]
    interact run NAME --help
    interact sweep NAME [--seeds N|A:B|A,B,..] [--quick] [--param KEY=V1,V2 ...]
                        [--out DIR] [--scheduler tcp://HOST:PORT] [--workers N] [--batch N]
    interact report DIR [DIR ...] [--index FILE]

Experiments are the modules of ``interact.experiments`` (the ``experiments/`` folder
of the project) that define ``run`` and ``main``. Each claim is judged over seeds:
``--seeds`` is a count (from ``--seed``, default 0), a range ``A:B`` or a list (default
5 with ``--quick``, 20 without), run in ``--workers`` processes (default: the machine's
cores); ``--seed`` also names the seed whose logs, figures and replay are written.
Progress lines go to stderr when it is a terminal (``--progress`` forces them,
``--quiet`` silences them).
Every run writes ``DIR/index.html``, its report (claims, metrics, figures, replay, in
one offline page); ``interact report`` rewrites it and, over several folders, writes an
index of the experiments with their claim counts.
Exit codes: 0 every claim holds, 3 some do not, 2 bad usage (refused before running).
"""

from __future__ import annotations

import argparse
import ast
import importlib
import importlib.util
import os
import pkgutil
import sys
from collections.abc import Sequence
from pathlib import Path
from types import ModuleType

__all__ = ["discover_experiments", "experiment_summaries", "main"]

_PACKAGE = "interact.experiments"


def discover_experiments() -> dict[str, ModuleType]:
    """Import and return every experiment module by name (those with ``run`` and ``main``)."""
    return {name: _load(name) for name in experiment_summaries()}


def experiment_summaries() -> dict[str, str]:
    """Return every experiment's name and the first line of its docstring, sorted by name.

    Read from the sources without importing them (``interact list`` stays fast): an
    experiment is a module of ``interact.experiments`` whose top level binds both
    ``run`` and ``main``.
    """
    spec = importlib.util.find_spec(_PACKAGE)
    locations = list(spec.submodule_search_locations or []) if spec else []
    found: dict[str, str] = {}
    for info in pkgutil.iter_modules(locations):
        if info.name.startswith("_") or info.ispkg:
            continue
        source = Path(info.module_finder.path) / f"{info.name}.py"  # type: ignore[union-attr]
        if not source.is_file():
            continue
        tree = ast.parse(source.read_text(encoding="utf-8"), str(source))
        if {"run", "main"} <= _top_level_names(tree):
            doc = (ast.get_docstring(tree) or "").strip()
            found[info.name] = _plain(doc.splitlines()[0]) if doc else ""
    return dict(sorted(found.items()))


def _top_level_names(tree: ast.Module) -> set[str]:
    names: set[str] = set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names.add(node.name)
        elif isinstance(node, ast.Assign):
            names.update(t.id for t in node.targets if isinstance(t, ast.Name))
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
    return names


def _load(name: str) -> ModuleType:
    return importlib.import_module(f"{_PACKAGE}.{name}")


def _plain(text: str) -> str:
    """Help text without reStructuredText's inline-literal quotes."""
    return text.replace("``", "")


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``interact`` console script."""
    try:
        return _main(list(sys.argv[1:] if argv is None else argv))
    except BrokenPipeError:
        # The reader went away (``interact list | head``): stop quietly, as ls does.
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())
        return 0


def _main(args: list[str]) -> int:
    parser = argparse.ArgumentParser(
        prog="interact",
        description=_plain(__doc__ or ""),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="list the experiments")
    run_parser = sub.add_parser(
        "run", help="run an experiment (interact run NAME --help for its options)", add_help=False
    )
    run_parser.add_argument("name", nargs="?")
    sweep_parser = sub.add_parser(
        "sweep",
        help="run an experiment over seeds and parameter values as Dask tasks (a resumable store)",
    )
    sweep_parser.add_argument("name", help="the experiment")
    sweep_parser.add_argument(
        "--seeds", default="0:20", help="a count N, a range A:B or a list 1,4,9 (default 0:20)"
    )
    sweep_parser.add_argument("--quick", action="store_true", help="the experiment's short run")
    sweep_parser.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=V1,V2",
        help="a swept parameter and its values (repeatable; the experiment's SWEEP_PARAMETERS)",
    )
    sweep_parser.add_argument(
        "--out", default=None, help="output folder (default results/sweep-NAME)"
    )
    sweep_parser.add_argument(
        "--scheduler", default=None, help="a running Dask scheduler, tcp://HOST:PORT"
    )
    sweep_parser.add_argument(
        "--workers", type=int, default=None, help="local worker processes (default: the cores)"
    )
    sweep_parser.add_argument(
        "--batch",
        type=int,
        default=None,
        help="seeds per task for an experiment with batched trials (default: its SWEEP_BATCH)",
    )
    sweep_parser.add_argument("--quiet", action="store_true", help="no progress line")
    report_parser = sub.add_parser(
        "report",
        help="write the HTML report (index.html) of results folders, and an index over them",
    )
    report_parser.add_argument("folders", nargs="+", help="results folders (interact run --out)")
    report_parser.add_argument(
        "--index",
        default=None,
        help="the page over several folders (default: index.html in their common parent)",
    )
    if not args:
        parser.print_help()
        return 2
    try:
        known, rest = parser.parse_known_args(args)
    except SystemExit as stop:  # argparse's usage errors (2) and --help (0)
        return int(stop.code or 0)
    if known.command == "sweep":
        if rest:
            parser.parse_args(args)  # reports the unknown arguments, exit code 2
        return _sweep(known)
    if known.command == "report":
        if rest:
            parser.parse_args(args)  # reports the unknown arguments, exit code 2
        return _report(known.folders, known.index)
    summaries = experiment_summaries()
    if known.command == "list":
        width = max((len(name) for name in summaries), default=0)
        for name, line in summaries.items():
            print(f"{name:<{width}}  {line}")
        sys.stdout.flush()  # a closed pipe shows here, inside main's handler
        return 0
    if known.name is None or known.name.startswith("-"):
        asked = bool({"-h", "--help"} & {known.name, *rest})
        return _run_usage(summaries, asked)
    if known.name not in summaries:
        names = ", ".join(summaries)
        print(f"interact: unknown experiment {known.name!r} (available: {names})", file=sys.stderr)
        return 2
    return int(_load(known.name).main(rest))


def _sweep(arguments: argparse.Namespace) -> int:
    """``interact sweep NAME ...``: check everything, then run; the summary's path."""
    from interact.errors import ConfigurationError
    from interact.experiment import parse_seeds
    from interact.sweep import check_batch, check_grid, experiment_module, parse_parameter, sweep

    try:
        module = experiment_module(arguments.name)
        seeds = parse_seeds(arguments.seeds)
        chosen = list(range(seeds)) if isinstance(seeds, int) else seeds
        grid = check_grid(module, dict(parse_parameter(text) for text in arguments.param))
        if arguments.workers is not None and arguments.workers < 1:
            raise ConfigurationError("--workers", arguments.workers, "must be >= 1")
        check_batch(module, arguments.batch)
    except ConfigurationError as error:
        print(f"interact sweep: {error}", file=sys.stderr)
        return 2
    progress = not arguments.quiet and sys.stderr.isatty()
    result = sweep(
        arguments.name,
        chosen,
        grid,
        quick=arguments.quick,
        out=arguments.out,
        scheduler=arguments.scheduler,
        workers=arguments.workers,
        batch=arguments.batch,
        progress=progress,
    )
    print(f"sweep {result.experiment}: {len(result.records)} tasks ({result.computed} run now)")
    for claim in result.summary["claims"]:
        fraction = claim["fraction_holding"]
        share = "n/a" if fraction is None else f"{100 * fraction:.0f} %"
        print(f"  holds on {share} of the tasks: {claim['claim']}")
    print(f"summary: {result.folder / 'summary.json'}, records: {result.folder / 'records.jsonl'}")
    return 0


def _report(folders: list[str], index: str | None) -> int:
    """``interact report DIR [DIR ...]``: each folder's index.html, and one over them."""
    from interact.errors import ConfigurationError
    from interact.report import write_index, write_report

    try:
        for folder in folders:
            print(f"report: {write_report(folder)}")
        if len(folders) > 1 or index is not None:
            parents = [str(Path(folder).resolve().parent) for folder in folders]
            target = index or str(Path(os.path.commonpath(parents)) / "index.html")
            print(f"index: {write_index(folders, target)}")
    except ConfigurationError as error:
        print(f"interact report: {error}", file=sys.stderr)
        return 2
    return 0


def _run_usage(summaries: dict[str, str], asked: bool) -> int:
    """``interact run`` without a name: say how to call it and list the names."""
    stream = sys.stdout if asked else sys.stderr
    usage = "usage: interact run NAME [options]  (its options: interact run NAME --help)"
    print(usage, file=stream)
    print("experiments:", file=stream)
    width = max((len(name) for name in summaries), default=0)
    for name, line in summaries.items():
        print(f"  {name:<{width}}  {line}", file=stream)
    return 0 if asked else 2


if __name__ == "__main__":
    raise SystemExit(main())
