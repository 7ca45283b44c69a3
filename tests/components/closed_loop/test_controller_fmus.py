"""Each controller's FMU, stepped by fmpy, reproduces the in-process controller.

The input sequence is recorded from the in-process closed loop on the five-bar (so s and
d_s hover around zero and the sign term of cmac_smc switches), then fed to both: the
Component's functions stepped in Python with the substep rule, and the FMU through fmpy.
"""

import numpy as np
import pytest
from fmpy.validation import validate_fmu
from fmu_stepping import in_process, through_fmu

from cosim.components import cmac_sd, cmac_smc, pd, rbf

N_RECORD = 1500  # 1.5 s at 1 ms
CONTROLLERS = {"cmac_sd": cmac_sd, "cmac_smc": cmac_smc, "rbf": rbf, "pd": pd}


@pytest.mark.needs_cc
@pytest.mark.parametrize("name", list(CONTROLLERS))
def test_fmu_reproduces_in_process_controller(name, catalog_fmu, five_bar_loop):
    comp = CONTROLLERS[name].component()
    u_1ms = five_bar_loop(comp, N_RECORD).run(uncertainty=False).u.T
    path = catalog_fmu(name)  # the catalog's FMU, built once per session (conftest.py)
    assert validate_fmu(str(path)) == []
    # h = 1 ms: one substep; h = 2.5 ms: three substeps of max_step-bounded length.
    for h, u_seq in ((1e-3, u_1ms), (2.5e-3, u_1ms[::5][:300])):
        y_ref, x_ref = in_process(comp, u_seq, h)
        y_fmu, x_fmu = through_fmu(path, comp, u_seq, h)
        scale = np.maximum(1.0, np.abs(y_ref))
        assert np.max(np.abs(y_fmu - y_ref) / scale) <= 1e-12, h
        if comp.nx:
            assert np.max(np.abs(x_fmu - x_ref) / np.maximum(1.0, np.abs(x_ref))) <= 1e-12, h
            assert np.max(np.abs(x_ref - np.array(comp.initial_state(comp.default_parameters())).ravel())) > 0
    if name == "cmac_smc":  # the sequence exercises the switching term
        assert np.count_nonzero(np.diff(np.sign(y_ref[:, 2])) != 0) > 10
