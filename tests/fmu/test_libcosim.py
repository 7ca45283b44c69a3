"""An independent master, libcosimpy (libcosim 0.11), steps the plant FMU like fmpy does.

libcosim's fixed-step algorithm is Jacobi; with one FMU and constant inputs (set as
initial values) there is nothing to delay, so the trajectories must be equal.
"""

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

pytestmark = pytest.mark.needs_cc

START = {"g": 0.0, "q1_0": 1.75, "dq1_0": 0.2, "dq2_0": -0.1, "tau1": 0.03, "tau2": 0.01,
         "tau_d1": -0.004}
OUTPUTS = ["q1", "q2", "q3", "q4", "dq1", "dq2", "x", "y"]


def test_libcosim_steps_the_plant_like_fmpy(fivebar_fmu):
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    log_output_level(CosimLogLevel.WARNING)
    md = read_model_description(str(fivebar_fmu))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    h_ns, n = 1_000_000, 1000  # 1 ms, 1 s
    execution = CosimExecution.from_step_size(h_ns)
    index = execution.add_local_slave(CosimLocalSlave(fmu_path=str(fivebar_fmu),
                                                      instance_name="plant"))
    for name, value in START.items():
        execution.real_initial_value(index, vr[name], value)
    observer = CosimObserver.create_time_series()
    execution.add_observer(observer)
    for name in OUTPUTS:
        observer.start_time_series(index, vr[name], CosimVariableType.REAL)
    assert execution.simulate_until(n * h_ns)
    got = {}
    for name in OUTPUTS:
        _, _, values = observer.time_series_real_samples(index, vr[name], 1, n + 1)
        got[name] = np.array(values)
    ref = simulate_fmu(str(fivebar_fmu), fmi_type="CoSimulation", step_size=1e-3,
                       output_interval=1e-3, stop_time=n * 1e-3, start_values=START,
                       output=OUTPUTS)
    assert len(ref) == n + 1  # t = 0, 1 ms, ..., 1 s; libcosim samples from step 1
    for name in OUTPUTS:
        assert len(got[name]) == n
        assert np.array_equal(got[name], ref[name][1:]), name
    assert np.ptp(ref["q1"]) > 0.01
