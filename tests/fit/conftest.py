"""The toy experiment folder and its fit problem, built once for the fit tests."""

import pytest

from cosim.fit.problem import fit_problem
from cosim.scenario import load_scenario
from toy_fit_system import toy_fit_folder


@pytest.fixture(scope="session")
def toy_path(tmp_path_factory):
    return toy_fit_folder(tmp_path_factory.mktemp("fit_toy"))


@pytest.fixture(scope="session")
def toy_problem(toy_path):
    return fit_problem(load_scenario(toy_path))
