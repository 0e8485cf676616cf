"""Hostile inputs to the URDF loader and the estimators: they work or raise our errors.

Property-based (hypothesis): any input either gives a result or raises the project's
named error (an :class:`~interact.errors.InteractError`), never another exception,
within a bounded time per example.
"""

import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from interact import load_robot
from interact.errors import InteractError, ModelError
from interact.estimation.differentiation import savgol_derivatives
from interact.estimation.tip_dynamics import TipMotion, identify_tip_dynamics

SMART_URDF = (Path(__file__).resolve().parents[1] / "urdf" / "smart3s2.urdf").read_text()
NUMBERS = list(re.finditer(r"-?\d+\.?\d*(?:e-?\d+)?", SMART_URDF))
WEIRD = ["nan", "inf", "-inf", "-5", "0", "1e308", "abc", "", "<", ">", "&", '"', "\x00"]


@settings(
    max_examples=150, deadline=3000, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    edits=st.lists(
        st.tuples(
            st.sampled_from(["number", "insert", "cut"]),
            st.integers(min_value=0, max_value=10**6),
            st.sampled_from(WEIRD),
        ),
        min_size=1,
        max_size=3,
    )
)
def test_a_mangled_urdf_loads_or_raises_model_error(edits, tmp_path):
    text = SMART_URDF
    for kind, where, junk in edits:
        if kind == "number":
            match = NUMBERS[where % len(NUMBERS)]
            text = SMART_URDF[: match.start()] + junk + SMART_URDF[match.end() :]
        elif kind == "insert":
            k = where % max(len(text), 1)
            text = text[:k] + junk + text[k:]
        else:
            text = text[: where % max(len(text), 1)]
    path = tmp_path / "mangled.urdf"
    path.write_text(text)
    try:
        robot = load_robot(path)
    except InteractError:
        return
    for inertia in list(robot.model.inertias)[1:]:
        assert np.isfinite(inertia.mass) and inertia.mass >= 0.0
        assert np.linalg.eigvalsh(inertia.inertia).min() >= -1e-9


@pytest.mark.parametrize("mass", ["-5", "nan"])
def test_a_body_of_negative_or_nan_mass_is_refused_by_name(mass, tmp_path):
    text = re.sub(r'<mass value="[^"]+"', f'<mass value="{mass}"', SMART_URDF, count=2)
    path = tmp_path / "bad_mass.urdf"
    path.write_text(text)
    with pytest.raises(ModelError, match="must be finite and >= 0|not a finite number"):
        load_robot(path)


finite_or_not = st.floats(allow_nan=True, allow_infinity=True, width=64)


@settings(max_examples=150, deadline=2000)
@given(
    period=finite_or_not,
    window=finite_or_not,
    order=st.integers(min_value=-2, max_value=8),
    length=st.integers(min_value=0, max_value=60),
    poison=st.booleans(),
)
def test_savgol_derivatives_work_or_raise_configuration_error(
    period, window, order, length, poison
):
    signal = np.sin(np.linspace(0.0, 3.0, length))[:, None] * np.ones((1, 2))
    if poison and length:
        signal[length // 2, 0] = np.nan
    try:
        smooth, first, second = savgol_derivatives(signal, period, window, order)
    except InteractError:
        return
    assert smooth.shape == first.shape == second.shape == signal.shape
    assert np.all(np.isfinite(second))


@settings(max_examples=150, deadline=2000)
@given(
    rows=st.integers(min_value=0, max_value=40),
    motion_rows=st.integers(min_value=0, max_value=40),
    columns=st.integers(min_value=1, max_value=4),
    poison=st.floats(min_value=0.0, max_value=1.0),
    seed=st.integers(min_value=0, max_value=2**16),
)
def test_tip_identification_works_or_raises_configuration_error(
    rows, motion_rows, columns, poison, seed
):
    rng = np.random.default_rng(seed)
    wrenches = rng.normal(size=(rows, columns))
    wrenches[rng.random(wrenches.shape) < poison] = np.nan
    motion = TipMotion(
        acceleration=rng.normal(size=(motion_rows, 2)),
        phi=rng.normal(size=motion_rows),
        phid=rng.normal(size=motion_rows),
        phidd=rng.normal(size=motion_rows),
    )
    try:
        tip = identify_tip_dynamics(wrenches, motion)
    except InteractError:
        return
    assert np.all(np.isfinite(tip.theta))
