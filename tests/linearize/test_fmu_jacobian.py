"""The plant FMU's Model Exchange directional derivatives give the symbolic A, B, C, D."""

import numpy as np
import pytest

from cosim.linear import FmuJacobianError, Linearizer, fmu_matrices, operating_point

from cosim.components import fivebar
from cosim.build import builder as build


@pytest.fixture(scope="module")
def plant_fmu(tmp_path_factory):
    plant = fivebar.component()
    return plant, build.build_fmu(plant, tmp_path_factory.mktemp("fmu"))


@pytest.mark.needs_cc
@pytest.mark.parametrize(
    "x, u, params",
    [
        (None, None, None),
        ({"q1": 1.6, "q2": 0.9, "dq1": 1.5, "dq2": -2.0}, [0.05, -0.02, 0.01, 0.03], None),
        ({"q1": 1.9, "q2": 1.2}, None, {"Lm1": 0.3, "m3": 0.1, "delta1": 1.0}),
    ],
)
def test_fmu_directional_derivatives_equal_the_symbolic_jacobians(plant_fmu, x, u, params):
    plant, path = plant_fmu
    point = operating_point(plant, x=x, u=u, params=params)
    exact = Linearizer(plant).matrices(point)
    fmu = fmu_matrices(path, plant, point)
    for name in "ABCD":
        e, f = getattr(exact, name), getattr(fmu, name)
        assert e.shape == f.shape
        # the same CasADi graph compiled to C: agreement to rounding
        np.testing.assert_allclose(f, e, rtol=1e-10, atol=1e-10 * np.abs(e).max(), err_msg=name)
    np.testing.assert_allclose(fmu.y0, exact.y0, rtol=1e-12, atol=1e-14)


def test_missing_fmu_is_a_one_line_error(tmp_path, pendulum):
    with pytest.raises(FmuJacobianError, match="no such FMU"):
        fmu_matrices(tmp_path / "nothing.fmu", pendulum, operating_point(pendulum))
