"""The ``interact`` command: list and run the experiments.

    interact list
    interact run NAME [--out DIR] [--quick] [--seed N] [--seeds N|A:B|A,B,..]
                      [--workers N] [--no-replay] [--progress]

Experiments are the modules of ``interact.experiments`` (the ``experiments/`` folder
of the project) that define ``run`` and ``main``. Each claim is judged over seeds:
``--seeds`` is a count (from ``--seed``, default 0), a range ``A:B`` or a list (default
5 with ``--quick``, 20 without), run in ``--workers`` processes (default: the machine's
cores); ``--seed`` also names the seed whose logs, figures and replay are written.
Exit codes: 0 every claim holds, 3 some do not, 2 bad usage (refused before running).
"""

from __future__ import annotations

import argparse
import importlib
import pkgutil
import sys
from collections.abc import Sequence
from types import ModuleType

__all__ = ["discover_experiments", "main"]


def discover_experiments() -> dict[str, ModuleType]:
    """Every experiment module by name (those with ``run`` and ``main``)."""
    package = importlib.import_module("interact.experiments")
    found: dict[str, ModuleType] = {}
    for info in pkgutil.iter_modules(package.__path__):
        if info.name.startswith("_"):
            continue
        module = importlib.import_module(f"interact.experiments.{info.name}")
        if callable(getattr(module, "run", None)) and callable(getattr(module, "main", None)):
            found[info.name] = module
    return found


def _first_line(module: ModuleType) -> str:
    doc = (module.__doc__ or "").strip()
    return doc.splitlines()[0] if doc else ""


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``interact`` console script."""
    args = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(prog="interact", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("list", help="list the experiments")
    run_parser = sub.add_parser("run", help="run an experiment", add_help=False)
    run_parser.add_argument("name")
    if not args:
        parser.print_help()
        return 2
    known, rest = parser.parse_known_args(args)
    experiments = discover_experiments()
    if known.command == "list":
        width = max((len(name) for name in experiments), default=0)
        for name, module in sorted(experiments.items()):
            print(f"{name:<{width}}  {_first_line(module)}")
        return 0
    if known.name not in experiments:
        names = ", ".join(sorted(experiments))
        print(f"interact: unknown experiment {known.name!r} (available: {names})", file=sys.stderr)
        return 2
    return int(experiments[known.name].main(rest))


if __name__ == "__main__":
    raise SystemExit(main())
