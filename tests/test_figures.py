"""Every experiment's figures, built from small synthetic logs (no simulation).

Each experiment's showcase draws its figures from the showcase seed's logs; here it draws
them from a few rows of made-up signals, with the names and shapes the figures read. The
checks: the figure stems, each title names the paper figure or table it reproduces (or
says what it shows), every panel is titled, and every axis is labelled (an axis that
shares its x or y with a labelled one, e.g. stacked panels, counts as labelled).
"""

from __future__ import annotations

import importlib
import math
from collections.abc import Callable, Mapping

import matplotlib
import numpy as np
import pytest

from interact.experiment import SeedRun
from interact.log import Log

matplotlib.use("Agg")

ROWS = 40
"""Rows of every synthetic log: a smooth wave per signal over 1 s."""


def synthetic_log(signals: Mapping[str, int], metadata: Mapping | None = None) -> Log:
    """Return a log of ``signals`` (name -> width, 0 for a scalar): smooth waves in [0, 1]."""
    log = Log(metadata)
    for t in np.linspace(0.0, 1.0, ROWS):
        row = {}
        for k, (name, width) in enumerate(signals.items()):
            wave = 0.5 + 0.5 * np.sin(2.0 * math.pi * t + k + np.arange(max(width, 1)))
            row[name] = float(wave[0]) if width == 0 else wave
        log.append(float(t), row)
    return log


def _module(name: str):
    return importlib.import_module(f"interact.experiments.{name}")


# ----------------------------------------------------------- one showcase per experiment

ARM = {
    "true.tip_pose": 3,
    "true.contact_force": 2,
    "true.in_contact": 0,
    "obs.wrench": 3,
    "cmd.effort": 3,
    "ctrl.position_error": 3,
    "ctrl.force_magnitude": 0,
    "ctrl.force_direction": 0,
    "ctrl.hybrid": 0,
}


def capisani2012_run() -> SeedRun:
    experiment = _module("capisani2012")
    keys = [
        f"{trajectory}_{obstacle}_{law}"
        for trajectory in experiment.TRAJECTORIES
        for obstacle in experiment.OBSTACLES
        for law in experiment.LAWS
    ]
    metrics = dict.fromkeys(("rms_x_mm", "rms_y_mm", "rms_phi_mrad", "rms_force_n"), 1.0)
    return SeedRun(
        {key: metrics for key in keys},
        {key: synthetic_log(ARM) for key in keys},
        {"events": {key: [(0.3, "contact_detected"), (0.7, "path_crossed")] for key in keys}},
    )


def hold_and_press_run() -> SeedRun:
    return SeedRun({}, {"run": synthetic_log(ARM)})


def otoole2010_run() -> SeedRun:
    signals = {"true.finger_angle": 0, "true.slip": 0, "ctrl.rest_position": 0}
    return SeedRun({}, {case: synthetic_log(signals) for case in _module("otoole2010").CASES})


def dubey1999_run() -> SeedRun:
    signals = {
        "cmd.effort": 1,
        "ctrl.mode": 0,
        "ctrl.pes_force": 0,
        "true.support_force": 0,
        "obs.fsr_force": 0,
        "true.finger_force": 0,
        "ctrl.slip": 0,
        "true.slip": 0,
    }
    return SeedRun({}, {case: synthetic_log(signals) for case in _module("dubey1999").CASES})


def birglen2005_run() -> SeedRun:
    square_wave = {"ctrl.measured_force": 0, "cmd.effort": 1}
    slip = {"obs.fsr_voltage": 9, "true.sensed_force": 0, "true.slip": 0, "ctrl.slip_event": 0}
    return SeedRun(
        {},
        {
            "pid": synthetic_log(square_wave),
            "fuzzy": synthetic_log(square_wave),
            "slip_no_reflex": synthetic_log(slip),
            "slip_reflex": synthetic_log(slip),
        },
    )


def borghesan_run() -> SeedRun:
    signals = {"ctrl.velocity": 0, "obs.load_cell": 1, "obs.position": 1}
    logs = {
        f"{case}_{scheme}": synthetic_log(signals)
        for case in ("free", "wall")
        for scheme in _module("borghesan").SCHEMES
    }
    return SeedRun({}, logs)


def transport_run() -> SeedRun:
    experiment = _module("transport")
    logs = {
        f"{controller}_{orientation}": synthetic_log(
            {"true.mount.acceleration": 3, "true.grip": 0, "true.gripper.slip": 0},
            {"path_start_s": 0.2, "grip_signal": "true.grip"},
        )
        for controller in experiment.CONTROLLERS
        for orientation in experiment.ORIENTATIONS
    }
    return SeedRun({}, logs)


def faults_run() -> SeedRun:
    experiment = _module("faults")
    cases = {experiment.case_name(*pair): {"degradation_rel": 0.5} for pair in experiment.pairs()}
    worst = experiment.case_name(experiment.SHOWN, "wrench", "spike", "severe")
    signals = {"true.contact_force": 2, "cmd.effort": 3, "ctrl.safety.interventions": 0}
    logs = {
        f"{experiment.SHOWN}.{experiment.FAULT_FREE}": synthetic_log(signals),
        worst: synthetic_log(signals),
    }
    return SeedRun(cases, logs, {"worst": worst})


SPATIAL = {
    "ctrl.reference": 3,
    "true.tip_position": 3,
    "true.contact_force": 3,
    "ctrl.normal_force": 0,
    "ctrl.force_magnitude": 0,
    "ctrl.hybrid": 0,
    "ctrl.mode": 0,
    "true.contact_normal": 3,
    "ctrl.s": 0,
    "obs.q": 7,
    "obs.dq": 7,
    "cmd.effort": 7,
}


def spatial_wiping_run() -> SeedRun:
    experiment = _module("spatial_wiping")
    keys = experiment.RUNS
    return SeedRun({}, {key: synthetic_log(SPATIAL, {"seed": 0}) for key in keys})


RUNS: dict[str, Callable[[], SeedRun]] = {
    "capisani2012": capisani2012_run,
    "hold_and_press": hold_and_press_run,
    "otoole2010": otoole2010_run,
    "dubey1999": dubey1999_run,
    "birglen2005": birglen2005_run,
    "borghesan": borghesan_run,
    "transport": transport_run,
    "faults": faults_run,
    "spatial_wiping": spatial_wiping_run,
}

TITLES = {
    "capisani2012": {
        "fig6_paths": "Capisani & Ferrara 2012, Fig. 6",
        "fig8_force": "Capisani & Ferrara 2012, Fig. 8",
        "fig8_direction": "Capisani & Ferrara 2012, Fig. 8",
        "table2": "Capisani & Ferrara 2012, Table II",
    },
    "hold_and_press": {"hold_and_press": "Hold, then press on a table"},
    "otoole2010": {
        "fig4_inertia_mismatch": "O'Toole et al. 2010, Fig. 4",
        "fig5_backlash_delay": "O'Toole et al. 2010, Fig. 5",
        "fig6_boundary_layer": "O'Toole et al. 2010, Fig. 6",
        "fig7_objects": "O'Toole et al. 2010, Fig. 7",
        "fig8_observer": "O'Toole et al. 2010, Fig. 8",
        "fig10_rig": "O'Toole et al. 2010, Fig. 10 analogue",
    },
    "dubey1999": {
        "dubey1999_no_object": "Dubey et al. 1999, Fig. 8",
        "dubey1999_steel": "Dubey et al. 1999, Fig. 9",
        "dubey1999_brass": "Dubey et al. 1999, Fig. 10",
        "dubey1999_brass_relaxation": "Dubey et al. 1999, Fig. 12",
        "dubey1999_steel_relaxation": "(not in the paper)",
        "dubey1999_steel_16hz": "Dubey et al. 1999, Fig. 9's",
    },
    "birglen2005": {
        "fig6_square_wave": "Birglen & Gosselin 2005, Fig. 6",
        "fig7_slip": "Birglen & Gosselin 2005, Fig. 7",
    },
    "borghesan": {
        "fig5_free_space": "Borghesan & Melchiorri, Fig. 5",
        "fig6a_wall_force_position": "Borghesan & Melchiorri, Fig. 6(a)",
        "fig6b_wall_position_time": "Borghesan & Melchiorri, Fig. 6(b)",
    },
    "transport": {
        "transport_hanging": "Transport, object hanging",
        "transport_sideways": "Transport, object sideways",
    },
    "spatial_wiping": {
        "spatial_wiping_paths": "Wiping a round table top at 10 N and leaving it over the edge",
        "spatial_wiping_force": "Normal force against time while wiping, the three laws",
        "spatial_wiping_saturation": "Normal force against time while wiping, torque limits",
        "spatial_wiping_observer": "Tip force without the sensor",
        "spatial_wiping_ridge": "Crossing a 90 deg ridge at 10 N",
        "spatial_wiping_sphere": "Wiping a sphere",
    },
    "faults": {
        "heat_map": "Faults (no paper figure): each controller's task-metric degradation",
        "worst_run": "Faults (no paper figure)",
    },
}
"""Each experiment's figure stems, and what each title names (a paper figure, or its subject)."""


@pytest.fixture(scope="module", params=sorted(RUNS))
def showcase(request):
    """(experiment, its figures by stem) drawn from the synthetic logs."""
    name = request.param
    return name, _module(name)._showcase(RUNS[name](), True).figures


def test_experiments_draw_the_figures_they_are_known_for(showcase):
    name, figures = showcase
    assert sorted(figures) == sorted(TITLES[name])


def test_each_title_names_the_paper_figure_it_reproduces_or_what_it_shows(showcase):
    name, figures = showcase
    for stem, figure in figures.items():
        title = figure.get_suptitle()
        assert TITLES[name][stem] in title, f"{stem}: {title!r}"


def test_every_panel_has_a_title(showcase):
    _, figures = showcase
    for stem, figure in figures.items():
        for axis in _panels(figure):
            assert axis.get_title(), f"{stem}: a panel without a title"


def test_every_axis_is_labelled(showcase):
    _, figures = showcase
    for stem, figure in figures.items():
        for axis in _data_axes(figure):
            assert _labelled(axis, "x"), f"{stem}: no x label on {axis.get_title()!r}"
            assert _labelled(axis, "y"), f"{stem}: no y label on {axis.get_title()!r}"


def test_legends_sit_outside_the_data(showcase):
    _, figures = showcase
    for stem, figure in figures.items():
        for axis in _data_axes(figure):
            legend = axis.get_legend()
            if legend is not None:
                anchor = legend.get_bbox_to_anchor().transformed(axis.transAxes.inverted())
                assert anchor.x0 >= 1.0, f"{stem}: a legend inside {axis.get_title()!r}"


def test_a_figure_without_titles_or_labels_fails_the_checks():
    from matplotlib.figure import Figure

    figure = Figure()
    axes = figure.subplots(2, 1)
    axes[0].plot([0, 1], [0, 1])
    axes[0].set_ylabel("force [N]")
    assert not figure.get_suptitle()
    assert not all(axis.get_title() for axis in _panels(figure))
    assert not all(_labelled(axis, "x") for axis in _data_axes(figure))


# ----------------------------------------------------------------- helpers


def _data_axes(figure) -> list:
    """The axes that show data: not a colour bar, not a table's (hidden) axes."""
    return [a for a in figure.axes if a.axison and a.get_label() != "<colorbar>"]


def _panels(figure) -> list:
    """The data axes of a figure of several, less the twins (a second y axis on a panel)."""
    axes = _data_axes(figure)
    if len(axes) < 2:
        return []
    first: dict[tuple[float, ...], object] = {}
    for axis in axes:
        first.setdefault(tuple(axis.get_position().bounds), axis)
    return list(first.values())


def _labelled(axis, which: str) -> bool:
    """True if ``axis`` or an axis sharing its ``which`` coordinate has a ``which`` label."""
    shared = axis.get_shared_x_axes() if which == "x" else axis.get_shared_y_axes()
    label = "get_xlabel" if which == "x" else "get_ylabel"
    return any(getattr(sibling, label)() for sibling in shared.get_siblings(axis))
