"""Conventions the experiments' figures share: layout, legends, a true signal behind its estimate.

Every figure is laid out by Matplotlib's constrained layout, so that titles, labels and
legends placed outside the axes are never clipped nor drawn over data. A true or ideal
signal is drawn as a thick light line behind the measured or estimated one (thin and
dark), so that both show where they agree.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

BEHIND_STYLE = {"color": "0.75", "lw": 3.0, "zorder": 1, "solid_capstyle": "butt"}
"""Keywords of a true or ideal signal's line: thick, light grey, behind everything else."""


def new_figure(width: float, height: float) -> Any:
    """Return a figure of ``width`` x ``height`` inches under constrained layout."""
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), layout="constrained")


def plot_behind(axis: Any, x: np.ndarray, y: np.ndarray, label: str, **style: Any) -> None:
    """Draw a true or ideal signal in :data:`BEHIND_STYLE` (the measured one goes on top).

    ``style`` overrides it (a colour that stands out where the estimate is dense).
    """
    axis.plot(x, y, label=label, **{**BEHIND_STYLE, **style})


def legend_below(figure: Any, ncols: int = 4, axes: Sequence[Any] | None = None) -> None:
    """One legend for the whole figure, under its axes (of ``axes``: default all)."""
    handles = _first_handles(axes if axes is not None else figure.axes)
    figure.legend(
        handles.values(), handles.keys(), loc="outside lower center", ncols=ncols, fontsize=8
    )


def legend_right(axis: Any) -> None:
    """Place the legend of one panel beside it, on the right (outside its data)."""
    handles = _first_handles([axis])
    axis.legend(
        handles.values(), handles.keys(), loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8
    )


def _first_handles(axes: Sequence[Any]) -> dict[str, Any]:
    """Return each label of ``axes`` once, with its first line, in drawing order."""
    handles: dict[str, Any] = {}
    for axis in axes:
        for handle, label in zip(*axis.get_legend_handles_labels(), strict=True):
            handles.setdefault(label, handle)
    return handles
