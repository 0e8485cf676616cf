"""The fast gripper path against trials recorded with the code before it.

``tests/data/gripper_trials.npz`` (``tests/data/record_gripper_trials.py``, commit
31e7786) holds every series ``interact.run`` logged for one FSMC and one PD catch of
the otoole2010 experiment. Today's trial must log the same series, the same names, and
the same values to 1e-12 absolute (truth, torque, observations, diagnostics).
"""

import sys
from pathlib import Path

import numpy as np
import pytest

DATA = Path(__file__).resolve().parent / "data"
sys.path.insert(0, str(DATA))
import record_gripper_trials as recorded  # noqa: E402

TOL = 1e-12


@pytest.fixture(scope="module")
def trials():
    with np.load(DATA / "gripper_trials.npz") as archive:
        arrays = {name: archive[name] for name in archive.files}
    grouped: dict[str, dict[str, np.ndarray]] = {}
    for name, value in arrays.items():
        case, key = name.split("/")
        grouped.setdefault(case, {})[key] = value
    return grouped


@pytest.mark.parametrize("case", recorded.CASE_NAMES)
def test_the_trial_logs_the_recorded_series(trials, case):
    reference = trials[case]
    log = recorded.trial(case)
    assert sorted(log.names) == sorted(name for name in reference if name != "time")
    np.testing.assert_array_equal(log.time, reference["time"])
    for name in log.names:
        np.testing.assert_allclose(log[name], reference[name], rtol=0, atol=TOL, err_msg=name)
    assert np.abs(log["true.slip"] - reference["true.slip"]).max() <= TOL
    assert np.abs(log["cmd.effort"] - reference["cmd.effort"]).max() <= TOL
