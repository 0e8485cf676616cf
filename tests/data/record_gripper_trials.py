"""Record two O'Toole gripper trials of seed 000 for the fast-gripper regression test.

Written once with the code of commit 31e7786 (before the compiled gripper step and the
lean gripper loop), it stores every series ``interact.run`` logs for one catch of the
otoole2010 experiment (0.5 s simulated, the object released at 10 ms, the controller at
10 kHz, physics at 50 us) under the FSMC (``fsmc_nominal``) and under the PD
(``pd_nominal``): the observations (``obs.*``), the torque (``cmd.effort``), the
controller's diagnostics (``ctrl.*``) and the plant's truth (``true.*``).
``tests/test_recorded_gripper_trials.py`` runs the same trials with today's code and
compares every series to 1e-12. Run ``python tests/data/record_gripper_trials.py`` to
regenerate (it then records the current code, not the historical one).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from interact.experiments.otoole2010 import CASES, build

from interact.loop import run

HERE = Path(__file__).resolve().parent
CASE_NAMES = ("fsmc_nominal", "pd_nominal")
DURATION_S = 0.5


def trial(case: str):
    """The case's trial through ``interact.run`` (its log)."""
    plant, controller, period = build(CASES[case])
    return run(plant, controller, DURATION_S, period)


def main() -> None:
    arrays: dict[str, np.ndarray] = {}
    for case in CASE_NAMES:
        log = trial(case)
        arrays[f"{case}/time"] = log.time
        for name in log.names:
            arrays[f"{case}/{name}"] = log[name]
    np.savez_compressed(HERE / "gripper_trials.npz", **arrays)


if __name__ == "__main__":
    main()
