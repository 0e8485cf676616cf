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
