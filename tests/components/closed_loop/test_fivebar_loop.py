"""Each controller on the five-bar: tracking a task-space circle, chattering, uncertainty."""

import numpy as np
import pytest

from cosim.components import cmac_sd, cmac_smc, pd, rbf

T_END = 10.0
N = int(round(T_END / 1e-3))
CONTROLLERS = {"cmac_sd": cmac_sd, "cmac_smc": cmac_smc, "rbf": rbf, "pd": pd}
RADIUS = 0.02


@pytest.fixture(scope="module")
def runs(five_bar_loop):
    out = {}
    for name, mod in CONTROLLERS.items():
        loop = five_bar_loop(mod.component(), N)
        out[name] = {"nominal": loop.run(False), "uncertain": loop.run(True)}
    return out


@pytest.mark.parametrize("name", list(CONTROLLERS))
@pytest.mark.parametrize("case", ["nominal", "uncertain"])
def test_keeps_the_tip_on_the_circle(runs, name, case):
    r = runs[name][case]
    assert np.all(r.plant_status == 0) and np.all(r.controller_status == 0)
    after = r.window(1.0)
    tip = np.hypot(*r.task_error[:, after])
    # Within 5 % of the radius (1 mm) after 1 s: the tip traces the circle. The linear
    # (robust/PD) part alone gives ~0.45 mm here; a controller twice as bad fails.
    assert tip.max() < RADIUS / 20, tip.max()
    tau_max = 1.0
    assert np.abs(r.tau).max() <= tau_max + 1e-12


def test_cmac_smc_chatters_and_cmac_sd_does_not(runs):
    tv = {n: runs[n]["nominal"].total_variation_per_second(1.0) for n in CONTROLLERS}
    # A smooth torque along this reference varies by about its range per period (~0.3 N.m/s);
    # the switching term adds ~2 K per sign change.
    assert np.all(tv["cmac_smc"] > 100 * tv["cmac_sd"]), tv
    assert np.all(tv["cmac_sd"] < 2 * tv["pd"]), tv


@pytest.mark.parametrize("name", list(CONTROLLERS))
def test_uncertainty_from_4s_changes_tracking_little(runs, name):
    """The uncertainty's torques (<= 0.06 N.m) against the controllers' stiffness ~100 N.m/rad
    should cost well under a mrad; each controller stays within 1.5x its nominal RMS error."""
    nom, unc = runs[name]["nominal"], runs[name]["uncertain"]
    w = nom.window(4.0)
    assert np.array_equal(nom.e[:, ~w], unc.e[:, ~w])  # identical before 4 s
    rms = lambda r: np.sqrt((r.e[:, w] ** 2).mean(axis=1))
    assert not np.array_equal(nom.e[:, w], unc.e[:, w])
    assert np.all(rms(unc) < 1.5 * rms(nom)), (rms(unc), rms(nom))


def test_cmac_sd_learning_at_table_ii_rates_changes_almost_nothing(five_bar_loop):
    """A finding, not a goal: W_dot = beta_w Y Delta d_s with Y ~ 1/200 and d_s ~ e ~ 2 mrad
    moves weights by ~1e-5 N.m/s; the CMAC output stays ~0 and cmac_sd acts as its robust
    (PD-like) term. A 10^4 times larger beta_w does learn: the error drops by more than noise (3 %)."""
    loop = five_bar_loop(cmac_sd.component(), N)
    off = loop.run(beta_w=0.0, beta_m=0.0, beta_sigma=0.0)
    on = loop.run()
    fast = loop.run(beta_w=2500.0, beta_m=0.0, beta_sigma=0.0)
    rms = lambda r: np.sqrt((r.e[:, r.window(2.0)] ** 2).mean(axis=1))
    assert np.all(np.abs(rms(on) - rms(off)) < 0.01 * rms(off)), (rms(on), rms(off))
    assert np.all(rms(fast) < 0.97 * rms(off)), (rms(fast), rms(off))
