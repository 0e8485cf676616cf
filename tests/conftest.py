import numpy as np
import pytest
from hypothesis import settings

from interact.robot import Robot, load_robot

# Property tests explore the same examples on every run and machine, so that CI does
# not turn on a lucky draw; run with --hypothesis-seed=N (and a profile without
# derandomize) to explore further.
settings.register_profile("interact", derandomize=True)
settings.load_profile("interact")


@pytest.fixture(scope="session")
def smart() -> Robot:
    return load_robot("smart3s2")


@pytest.fixture()
def rng() -> np.random.Generator:
    return np.random.default_rng(12345)


@pytest.fixture(scope="module")
def cases(result):
    """The case metrics of the module's ``result`` fixture (an experiment's quick run)."""
    return result.cases


# The test files that take longest (an experiment's quick run in a module fixture, a Dask
# cluster), longest first. `make test` hands whole files to the workers in collection
# order (pytest-xdist --dist loadfile --no-loadscope-reorder); a long file handed out
# last would leave the other worker idle at the end, so these go first.
LONGEST_FIRST = (
    "test_capisani2012.py",
    "test_faults_experiment.py",
    "test_sweep.py",
    "test_transport.py",
    "test_spatial_wiping.py",
    "test_birglen2005.py",
    "test_dubey1999.py",
    "test_spatial_hybrid.py",
    "test_borghesan.py",
    "test_cli.py",
    "test_fuzzy.py",
    "test_otoole2010.py",
    "test_viz.py",
)


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    rank = {name: k for k, name in enumerate(LONGEST_FIRST)}
    items.sort(key=lambda item: rank.get(item.path.name, len(rank)))  # stable within a file
