"""Sweeps on Dask: one record per task, resumed after any crash, on any cluster."""

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from interact.experiments import otoole2010

from interact import ConfigurationError
from interact.cli import main
from interact.sweep import (
    RECORDS_NAME,
    SweepStore,
    parse_parameter,
    sweep,
    sweep_batches,
    sweep_tasks,
)

GRID = {"mass_scale": [0.05, 0.15]}
BIN = Path(sys.executable).parent


def _keys(folder: Path) -> list[str]:
    return [json.loads(line)["task"] for line in (folder / RECORDS_NAME).read_text().splitlines()]


def test_a_sweep_writes_one_record_per_task_and_resumes(tmp_path):
    first = sweep("hold_and_press", [0, 1], GRID, quick=True, out=tmp_path, workers=2)
    assert first.computed == 4 and len(first.records) == 4
    assert sorted(r["parameters"]["mass_scale"] for r in first.records) == [0.05, 0.05, 0.15, 0.15]
    again = sweep("hold_and_press", [0, 1, 2], GRID, quick=True, out=tmp_path, workers=2)
    assert again.computed == 2  # only seed 2's two tasks are new
    keys = _keys(tmp_path)
    assert len(keys) == len(set(keys)) == 6
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["tasks"] == 6
    for claim in summary["claims"]:
        assert 0.0 <= claim["fraction_holding"] <= 1.0
        assert set(claim["per_parameter"]["mass_scale"]) == {"0.05", "0.15"}
    band = summary["metrics"]["press.normal_force_n"]["mass_scale"]["0.05"]
    assert band["n"] == 3 and band["p05"] <= band["median"] <= band["p95"]
    assert (tmp_path / "sweep_mass_scale.png").stat().st_size > 10_000


def test_a_torn_last_line_is_dropped_and_its_task_runs_again(tmp_path):
    store = SweepStore(tmp_path)
    store.append({"task": "a", "cases": {}})
    with open(store.path, "a") as handle:
        handle.write('{"task": "b", "cas')  # the write a crash interrupted
    assert list(store.records()) == ["a"]
    assert store.path.read_text().endswith("}\n")  # truncated back to the last whole line


def test_bad_sweeps_are_refused_before_anything_runs(tmp_path, capsys):
    with pytest.raises(ConfigurationError, match="not a parameter"):
        sweep("hold_and_press", [0], {"gain": [1.0]}, out=tmp_path)
    with pytest.raises(ConfigurationError, match="seeds"):
        sweep("hold_and_press", [-1], out=tmp_path)
    with pytest.raises(ConfigurationError, match="NAME=V1"):
        parse_parameter("mass_scale")
    assert main(["sweep", "hold_and_press", "--param", "mass_scale=x", "--out", str(tmp_path)]) == 2
    assert main(["sweep", "nope", "--out", str(tmp_path)]) == 2
    assert "interact sweep:" in capsys.readouterr().err
    assert not (tmp_path / RECORDS_NAME).exists()


def test_batches_group_the_seeds_of_one_parameter_point_in_order():
    tasks = sweep_tasks("otoole2010", [0, 1, 2, 3, 4], {"object_spread": [0.1, 0.2]}, True)
    batches = sweep_batches(tasks, 2)
    assert [[t.seed for t in b.tasks] for b in batches] == [[0, 1], [2, 3], [4]] * 2
    assert [b.tasks[0].parameters for b in batches] == [(("object_spread", 0.1),)] * 3 + [
        (("object_spread", 0.2),)
    ] * 3
    assert len({b.key for b in batches}) == 6
    # A resumed sweep batches what is left: seeds 1 and 3 of the first point are done.
    left = [
        t
        for t in tasks
        if (t.seed, t.parameters) not in {(1, tasks[0].parameters), (3, tasks[0].parameters)}
    ]
    assert [[t.seed for t in b.tasks] for b in sweep_batches(left, 2)][:2] == [[0, 2], [4]]


def test_a_batched_sweep_writes_one_record_per_seed_from_one_task_and_resumes(tmp_path, capsys):
    out = tmp_path / "sweep"
    argv = ["sweep", "otoole2010", "--quick", "--seeds", "0:2", "--batch", "2"]
    assert main([*argv, "--workers", "1", "--quiet", "--out", str(out)]) == 0
    records = [json.loads(line) for line in (out / RECORDS_NAME).read_text().splitlines()]
    assert [r["task"] for r in records] == [
        t.key for t in sweep_tasks("otoole2010", [0, 1], {}, True)
    ]
    assert all(r["batch"] == 2 for r in records)
    assert records[0]["cases"] != records[1]["cases"]  # each seed's own objects
    assert "2 tasks (2 run now)" in capsys.readouterr().out
    again = sweep("otoole2010", [0, 1], quick=True, out=out, batch=2)
    assert again.computed == 0 and again.records == records
    summary = json.loads((out / "summary.json").read_text())
    assert len(summary["claims"]) == len(otoole2010.CLAIMS)
    assert all(c["fraction_holding"] in (0.0, 0.5, 1.0) for c in summary["claims"])


def test_a_batch_is_refused_for_an_experiment_without_batched_trials(tmp_path):
    with pytest.raises(ConfigurationError, match="batch"):
        sweep("hold_and_press", [0], batch=4, out=tmp_path)
    with pytest.raises(ConfigurationError, match="batch"):
        sweep("otoole2010", [0], batch=0, out=tmp_path)
    with pytest.raises(ConfigurationError, match=r"object_spread.*\[0, 1\)"):
        sweep("otoole2010", [0], {"object_spread": [0.1, 1.5]}, out=tmp_path)
    assert main(["sweep", "hold_and_press", "--batch", "3", "--out", str(tmp_path)]) == 2
    assert not (tmp_path / RECORDS_NAME).exists()


class _Cluster:
    """A Dask scheduler and two workers, each its own process on localhost (no nanny)."""

    def __init__(self, folder: Path):
        self.file = folder / "scheduler.json"
        common = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
        self.scheduler = subprocess.Popen(
            [
                str(BIN / "dask"),
                "scheduler",
                "--scheduler-file",
                str(self.file),
                "--no-dashboard",
                "--host",
                "127.0.0.1",
                "--port",
                "0",
            ],
            **common,
        )
        deadline = time.monotonic() + 60
        while not self.file.exists() and time.monotonic() < deadline:
            time.sleep(0.1)
        self.address = json.loads(self.file.read_text())["address"]
        self.workers = [
            subprocess.Popen(
                [
                    str(BIN / "dask"),
                    "worker",
                    "--scheduler-file",
                    str(self.file),
                    "--no-nanny",
                    "--nthreads",
                    "1",
                    "--no-dashboard",
                    "--host",
                    "127.0.0.1",
                ],
                **common,
            )
            for _ in range(2)
        ]
        from distributed import Client

        with Client(self.address) as client:
            client.wait_for_workers(2, timeout=60)

    def close(self):
        for process in [*self.workers, self.scheduler]:
            if process.poll() is None:
                process.kill()
            process.wait(timeout=30)


@pytest.fixture
def cluster(tmp_path):
    running = _Cluster(tmp_path)
    yield running
    running.close()


def _wait_for_records(folder: Path, count: int, timeout: float = 120.0) -> None:
    path = folder / RECORDS_NAME
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if path.exists() and path.read_text().count("\n") >= count:
            return
        time.sleep(0.1)
    raise AssertionError(f"no {count} records within {timeout} s")


def test_a_sweep_runs_unchanged_on_a_scheduler_and_survives_a_dead_worker(cluster, tmp_path):
    out = tmp_path / "sweep"
    results = {}

    def run():
        results["sweep"] = sweep(
            "hold_and_press", [0, 1, 2], GRID, quick=True, out=out, scheduler=cluster.address
        )

    thread = threading.Thread(target=run)
    thread.start()
    _wait_for_records(out, 1)
    cluster.workers[0].kill()  # mid-sweep: its running task goes to the other worker
    thread.join(timeout=300)
    assert not thread.is_alive()
    keys = _keys(out)
    assert len(keys) == len(set(keys)) == 6  # nothing lost, nothing written twice
    assert results["sweep"].computed == 6


def test_a_killed_client_resumes_with_one_record_per_task(tmp_path):
    out = tmp_path / "sweep"
    command = [
        str(BIN / "interact"),
        "sweep",
        "hold_and_press",
        "--seeds",
        "0:3",
        "--quick",
        "--param",
        "mass_scale=0.05,0.15",
        "--out",
        str(out),
        "--workers",
        "2",
        "--quiet",
    ]
    client = subprocess.Popen(
        command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    try:
        _wait_for_records(out, 1)
    finally:
        os.killpg(client.pid, signal.SIGKILL)  # the client and its local cluster
        client.wait(timeout=30)
    written = len(_keys(out))
    assert 1 <= written < 6
    resumed = sweep("hold_and_press", [0, 1, 2], GRID, quick=True, out=out, workers=2)
    keys = _keys(out)
    assert len(keys) == len(set(keys)) == 6
    assert resumed.computed == 6 - written


@pytest.mark.parametrize("name", ["capisani2012", "hold_and_press", "otoole2010"])
def test_every_swept_parameter_is_a_keyword_of_the_experiments_seed_and_batch_runs(name):
    import inspect

    from interact.sweep import check_grid, experiment_module

    module = experiment_module(name)
    assert module.SWEEP_PARAMETERS
    for runner in (module.run_seed, getattr(module, "run_batch", None)):
        if runner is not None:
            keywords = inspect.signature(runner).parameters
            assert set(module.SWEEP_PARAMETERS) <= set(keywords), runner.__name__
    grid = {key: [0.1] for key in module.SWEEP_PARAMETERS}
    assert check_grid(module, grid) == grid


def test_capisani2012_refuses_a_model_error_it_cannot_draw_before_any_task(tmp_path):
    with pytest.raises(ConfigurationError, match=r"mass_scale.*\[0, 1\)"):
        sweep("capisani2012", [0], {"mass_scale": [0.1, 1.2]}, out=tmp_path)
    with pytest.raises(ConfigurationError, match="friction_scale"):
        sweep("capisani2012", [0], {"friction_scale": [-0.5]}, out=tmp_path)
    assert not (tmp_path / RECORDS_NAME).exists()
