"""Forward sensitivities chunk by chunk: the nominal run equals the fused rollout, the
derivatives equal the whole-rollout MX graph differentiated by CasADi and central
differences."""

import casadi as ca
import numpy as np
import pytest

from cosim.master.engines.sensitivity import Sensitivity
from cosim.scenario import load_scenario
from cosim.scenario.batch import fused_variant
from toy_fit_system import TOY_SCENARIO

NAMES = ["plant.c", "plant.k", "plant.x0", "forcing.a"]  # 4 directions: groups of 3, the last padded


@pytest.fixture(scope="module")
def fv(tmp_path_factory):
    path = tmp_path_factory.mktemp("sens") / "toy.yaml"
    path.write_text(TOY_SCENARIO.format(stop=0.25, step=0.001))  # 250 steps: two chunks and 50 single steps
    return fused_variant(load_scenario(path), "toy")


def _dP(fv, P):
    dP = np.zeros((P.size, len(NAMES)))
    for j, n in enumerate(NAMES):
        dP[fv.system.index(n), j] = 1.0
    return dP


def test_values_equal_the_fused_rollout_and_derivatives_the_rollout_graph(fv):
    s = fv.system
    P = fv.parameters({"plant.c": 1.3, "plant.k": 30.0, "plant.x0": 0.07})
    run = Sensitivity(s, len(NAMES)).rollout(P, fv.UC, _dP(fv, P))
    assert run.failed is None and run.V.shape[0] == s.experiment.n_steps + 1
    rec = s.run_batch(P[:, None], fv.UC[:, None])[0]
    slots = [int(k) for k in s.schedule.record_slots]
    np.testing.assert_array_equal(run.V[:, slots], rec.values)
    # the reference: the whole rollout as one MX graph, differentiated in forward mode
    z = ca.MX.sym("z", len(NAMES))
    Pz = ca.MX(ca.DM(P))
    entries = [Pz[i] for i in range(P.size)]
    for j, n in enumerate(NAMES):
        entries[s.index(n)] = z[j]
    V, _ = s.rollout_function()(ca.vertcat(*entries), ca.DM(fv.UC))
    ref = ca.Function("ref", [z], [ca.jacobian(ca.vec(V[slots, :].T), z)])
    J = np.asarray(ref([P[s.index(n)] for n in NAMES]))
    mine = run.dV[:, slots, :].transpose(1, 0, 2).reshape(-1, len(NAMES))
    np.testing.assert_allclose(mine, J, rtol=1e-12, atol=1e-12 * np.abs(J).max())
    for j, n in enumerate(NAMES):  # and central differences
        d = 1e-6 * max(1.0, abs(P[s.index(n)]))
        up, dn = P.copy(), P.copy()
        up[s.index(n)] += d
        dn[s.index(n)] -= d
        fd = (s.run_batch(up[:, None], fv.UC[:, None])[0].values
              - s.run_batch(dn[:, None], fv.UC[:, None])[0].values) / (2 * d)
        col = run.dV[:, slots, j]
        assert np.max(np.abs(col - fd)) < 1e-6 * np.max(np.abs(col)), n


def test_a_failing_step_is_reported(fv):
    s = fv.system
    P = fv.parameters({"plant.k": -1.0e8})  # diverges past the largest double: status 1
    run = Sensitivity(s, 1).rollout(P, fv.UC, _dP(fv, P)[:, :1])
    assert run.failed is not None and run.failed < s.experiment.n_steps
    assert s.run_batch(P[:, None], fv.UC[:, None])[0].failure is not None
