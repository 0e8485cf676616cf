"""The README's library example runs as written."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_readme_library_example_runs(tmp_path, monkeypatch):
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "README.md has no python example"
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    exec(compile(blocks[0], "README.md", "exec"), namespace)
    assert (tmp_path / "run.npz").exists() and (tmp_path / "run.html").exists()
    assert namespace["log"]["ctrl.force_magnitude"].max() > 10.0  # it touched the disk


def test_readme_mounted_gripper_example_runs():
    text = (ROOT / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    (mounted,) = [block for block in blocks if "MountedPlant" in block]
    namespace: dict = {}
    exec(compile(mounted, "README.md", "exec"), namespace)
    log = namespace["log"]
    slip = log["true.gripper.slip"]
    assert 0.001 < slip[-1] < 0.01  # the FSMC caught the released object within 10 mm
    assert abs(log["true.arm.q"][-1] - namespace["q0"]).max() < 1e-3  # the arm held still


def test_the_claims_table_lists_every_experiment_with_its_claim_count():
    """Each row's ``held/total``: total is the experiment's claim count, held within it."""
    from interact.cli import discover_experiments

    text = (ROOT / "README.md").read_text()
    section = text.split("## What the reproductions show", 1)[1].split("\n## ", 1)[0]
    rows = dict(re.findall(r"^\| `(\w+)` \| (\d+/\d+) \|", section, flags=re.M))
    experiments = discover_experiments()
    assert sorted(rows) == sorted(experiments)
    for name, module in experiments.items():
        held, total = map(int, rows[name].split("/"))
        assert total == len(module.CLAIMS), name
        assert 0 <= held <= total, name
