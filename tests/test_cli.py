"""The interact command, experiment discovery, and an installed (non-editable) package."""

import json
import os
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

from interact.cli import discover_experiments, main

ROOT = Path(__file__).resolve().parents[1]


def test_list_shows_every_experiment_module(capsys):
    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for name in discover_experiments():
        assert name in out
    assert "hold_and_press" in out


def test_unknown_experiment_is_reported_with_the_choices(capsys):
    assert main(["run", "nope"]) == 2
    err = capsys.readouterr().err
    assert "unknown experiment 'nope'" in err and "hold_and_press" in err


def run_hold_and_press(out, *flags):
    code = main(["run", "hold_and_press", "--quick", "--no-replay", "--out", str(out), *flags])
    return code, json.loads((out / "metrics.json").read_text())


@pytest.fixture(scope="module")
def pooled(tmp_path_factory):
    """hold_and_press --quick on seeds 3 and 4, two worker processes."""
    out = tmp_path_factory.mktemp("pooled")
    return out, *run_hold_and_press(out, "--seed", "3", "--seeds", "2", "--workers", "2")


def test_run_writes_metrics_json_with_the_contract_shape(pooled):
    out, code, metrics = pooled
    assert metrics["experiment"] == "hold_and_press"
    assert set(metrics["cases"]) == {"hold", "press"}
    for claim in metrics["claims"]:
        assert set(claim) >= {"claim", "holds", "value", "bound"}
        assert len(claim["seed_values"]) == 2 and "of 2 seeds" in claim["claim"]
    assert set(metrics["case_spread"]["press"]["normal_force_n"]) == {
        "median",
        "p05",
        "p95",
        "min",
        "max",
    }
    assert code == (0 if all(c["holds"] for c in metrics["claims"]) else 3)
    assert (out / "hold_and_press.png").stat().st_size > 10_000
    assert (out / "logs" / "run.npz").exists()


def test_run_passes_the_seed_through_as_the_first_seed(pooled):
    _, _, metrics = pooled
    assert metrics["parameters"]["seed"] == 3 and metrics["showcase_seed"] == 3
    assert metrics["seeds"] == [3, 4]


def test_results_do_not_depend_on_the_worker_count(pooled, tmp_path):
    _, _, metrics = pooled
    _, in_process = run_hold_and_press(tmp_path, "--seeds", "3:5", "--workers", "1")
    assert in_process["claims"] == metrics["claims"]
    assert in_process["case_seeds"] == metrics["case_seeds"]


@pytest.mark.parametrize(
    "flags, words",
    [
        (["--seeds", "-3"], "--seeds"),
        (["--workers", "0"], "--workers"),
        (["--seed", "x"], "--seed"),
    ],
)
def test_bad_seed_flags_are_refused_with_exit_code_2(flags, words, tmp_path, capsys):
    assert main(["run", "hold_and_press", "--out", str(tmp_path), *flags]) == 2
    assert words in capsys.readouterr().err
    assert not (tmp_path / "metrics.json").exists()


@pytest.mark.parametrize(
    "out, words",
    [
        ("", "is empty"),
        ("{file}", "is a file"),
        ("{file}/below", "lies under the file"),
        ("{locked}/results", "is not writable"),
    ],
)
def test_a_bad_out_folder_is_refused_before_anything_runs(out, words, tmp_path, capsys):
    (tmp_path / "a_file").write_text("x")
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    if words == "is not writable" and os.access(locked, os.W_OK):
        pytest.skip("running as a user who may write anywhere (root)")
    path = out.format(file=tmp_path / "a_file", locked=locked)
    assert main(["run", "hold_and_press", "--quick", "--out", path]) == 2
    err = capsys.readouterr().err
    assert "--out" in err and words in err and "Traceback" not in err
    assert not list(tmp_path.rglob("metrics.json"))


def test_run_without_a_name_says_how_and_lists_the_experiments(capsys):
    assert main(["run"]) == 2
    err = capsys.readouterr().err
    assert "interact run NAME" in err and "capisani2012" in err
    assert main(["run", "--help"]) == 0
    assert "hold_and_press" in capsys.readouterr().out


def test_an_experiments_help_lists_its_flags_parameters_cases_and_claims(capsys, pooled):
    assert main(["run", "hold_and_press", "--help"]) == 0
    out = capsys.readouterr().out
    for flag in ("--out", "--quick", "--seeds", "--workers", "--quiet"):
        assert flag in out
    from interact.experiments import hold_and_press

    assert "table_height_m = -0.46" in out
    assert "cases (2 per seed; metrics.json has each one's metrics):\n  hold, press\n" in out
    assert set(hold_and_press.case_names(True)) == set(pooled[2]["cases"])  # as a run reports
    assert f"claims ({len(hold_and_press.CLAIMS)}, each judged over the seeds)" in out
    assert all(claim.text in out for claim in hold_and_press.CLAIMS)


def test_help_has_no_markup_and_list_reads_the_docstrings_without_importing(capsys):
    assert main(["--help"]) == 0
    out = capsys.readouterr().out
    assert "interact run NAME" in out and "``" not in out
    code = (
        "import sys; from interact.cli import main; main(['list']); "
        "print(sorted(m for m in sys.modules if m.startswith('interact.experiments.')))"
    )
    listed = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    ).stdout
    assert "capisani2012    Capisani & Ferrara 2012" in listed
    assert listed.strip().endswith("[]")  # no experiment module was imported


def test_list_into_a_closed_pipe_is_quiet():
    read_end, write_end = os.pipe()
    os.close(read_end)  # the reader has gone, as after `interact list | head -0`
    try:
        lister = subprocess.run(
            [
                sys.executable,
                "-c",
                "from interact.cli import main; raise SystemExit(main(['list']))",
            ],
            stdout=write_end,
            stderr=subprocess.PIPE,
            text=True,
        )
    finally:
        os.close(write_end)
    assert lister.returncode == 0, lister.stderr
    assert lister.stderr == ""


def test_a_failing_run_explains_its_exit_code(capsys, tmp_path, monkeypatch):
    from interact.experiment import SOME_CLAIMS_FAIL, Claim, experiment_main, summary

    class Failing:
        experiment, all_claims_hold = "demo", False
        claims = (Claim.at_most("x is small", 2.0, 1.0), Claim.at_least("y is big", 3.0, 1.0))

    monkeypatch.setattr("interact.experiment.write_result", lambda *a, **k: None)
    code = experiment_main("demo", lambda **kw: Failing(), ["--out", str(tmp_path)])
    out = capsys.readouterr().out
    assert code == SOME_CLAIMS_FAIL and f"exit code {SOME_CLAIMS_FAIL}" in out
    assert "x is small: 2 <= 1" in summary(Failing()) and "y is big: 3 >= 1" in out


@pytest.fixture(scope="module")
def wheel(tmp_path_factory):
    out = tmp_path_factory.mktemp("wheel")
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(out), str(ROOT)],
        check=True,
        capture_output=True,
    )
    return next(out.glob("interact-*.whl"))


def test_the_wheel_ships_the_urdfs_and_the_experiments(wheel):
    names = zipfile.ZipFile(wheel).namelist()
    assert "interact/urdf/smart3s2.urdf" in names
    assert "interact/experiments/hold_and_press.py" in names
    assert "interact/py.typed" in names


def test_an_installed_copy_finds_its_models_outside_the_checkout(wheel, tmp_path):
    # pip installs the wheel (not editable) into its own prefix, console script included;
    # the dependencies come from this environment (no download).
    prefix = tmp_path / "prefix"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--ignore-installed"]
        + ["--prefix", str(prefix), str(wheel)],
        check=True,
        capture_output=True,
    )
    where_to = {"base": str(prefix), "platbase": str(prefix)}
    site = Path(sysconfig.get_path("purelib", vars=where_to))
    scripts = Path(sysconfig.get_path("scripts", vars=where_to))
    env = {**os.environ, "PYTHONPATH": str(site)}
    code = "import interact as i; print(i.__file__); print(i.load_robot('smart3s2').urdf_path)"
    where = subprocess.run(
        [sys.executable, "-c", code],
        cwd=tmp_path,
        env=env,
        check=True,
        capture_output=True,
        text=True,
    ).stdout.splitlines()
    assert where[0].startswith(str(site)) and where[1].startswith(str(site))
    listed = subprocess.run(
        [str(scripts / "interact"), "list"],
        cwd=tmp_path,
        env=env,
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    assert "hold_and_press" in listed and "capisani2012" in listed
