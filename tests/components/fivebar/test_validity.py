"""Refusals: unclosable, near-singular, rank-deficient and invalid-mode configurations, at
assembly (exceptions naming the numbers) and during a simulation (status codes, no NaN)."""

import math

import numpy as np
import pytest

from cosim.components import fivebar as fb
from cosim.components.fivebar import validity
from cosim.errors import CosimError

MODEL = fb.model()
ZERO_U = [0.0] * 4


def test_unclosable_initial_pose_is_refused_at_assembly_with_the_numbers():
    with pytest.raises(fb.ConfigurationError) as exc:
        fb.component(parameters={"q1_0": 2.6, "q2_0": 0.4})
    msg = str(exc.value)
    assert isinstance(exc.value, CosimError) and isinstance(exc.value, ValueError)
    assert "five-bar loop cannot close" in msg and "> L3 + L4 = 0.254 m" in msg
    dist = float(msg.split("|P2 - P1| = ")[1].split(" m")[0])
    assert dist > 0.254
    assert "\n" not in msg


def test_near_singular_initial_pose_is_refused_at_assembly():
    q1 = math.acos(-0.5 + 1e-6)  # symmetric, links 3 and 4 almost stretched collinear
    with pytest.raises(fb.ConfigurationError, match="near singularity of the closure Jacobian"):
        fb.component(parameters={"q1_0": q1, "q2_0": math.pi - q1})


def test_massless_plant_is_refused_as_rank_deficient_mass_matrix():
    zero = {n: 0.0 for n in ("m1", "m2", "m3", "m4", "J1", "J2", "J3", "J4")}
    with pytest.raises(fb.ConfigurationError, match="reduced mass matrix M\\(q\\) losing rank"):
        fb.component(parameters=zero)
    pv = fb.FiveBarParameters(**zero).vector()
    assert int(MODEL.status([1.8, 1.35, 0, 0], pv)) == validity.STATUS_MASS_RANK


def test_invalid_mode_is_refused_by_parameters_and_by_status():
    with pytest.raises(fb.ParameterError, match="'mode'"):
        fb.FiveBarParameters(mode=0)
    pv = fb.FiveBarParameters().vector()
    pv[fb.PARAMETER_NAMES.index("mode")] = 0.5  # as an FMU user could set it
    assert int(MODEL.status([1.8, 1.35, 0, 0], pv)) == validity.STATUS_INVALID_MODE
    assert "must be +1 or -1" in validity.diagnose([1.8, 1.35, 0, 0], pv)


@pytest.mark.parametrize("name, value", [("L1", -0.1), ("L5", 0.0), ("m3", -0.01), ("Lm2", -1.0)])
def test_parameter_out_of_range_is_flagged_by_status_and_diagnosis(name, value):
    pv = fb.FiveBarParameters().vector()
    pv[fb.PARAMETER_NAMES.index(name)] = value  # as an FMU or linearisation user could set it
    assert int(MODEL.status([1.8, 1.35, 0, 0], pv)) == validity.STATUS_BAD_PARAMETER
    assert f"'{name}'" in validity.diagnose([1.8, 1.35, 0, 0], pv)
    assert int(MODEL.status([1.8, 1.35, 0, 0], fb.FiveBarParameters().vector())) == validity.STATUS_OK


def test_status_codes_and_messages_of_the_component():
    comp = fb.component()
    pv = comp.default_parameters()
    assert len(comp.status_messages) == 6
    cases = {
        validity.STATUS_OK: [1.8, 1.35, 0, 0],
        validity.STATUS_NOT_FINITE: [1.8, float("nan"), 0, 0],
        validity.STATUS_CANNOT_CLOSE: [2.6, 0.4, 0, 0],
        validity.STATUS_CLOSURE_SINGULAR: [math.acos(-0.5 + 1e-6), math.pi - math.acos(-0.5 + 1e-6), 0, 0],
    }
    for code, x in cases.items():
        assert int(comp.status(0.0, x, ZERO_U, pv)) == code, (code, x)
    assert int(comp.status(0.0, [1.8, 1.35, float("inf"), 0], ZERO_U, pv)) == validity.STATUS_NOT_FINITE
    assert "cannot close" in comp.status_messages[validity.STATUS_CANNOT_CLOSE - 1]
    assert "closure Jacobian" in comp.status_messages[validity.STATUS_CLOSURE_SINGULAR - 1]


def test_simulation_driven_into_the_singularity_is_flagged_before_any_nan():
    params = fb.FiveBarParameters(Lm1=0.01, Lm2=0.01)
    pv = params.vector()
    x = np.array([params.q1_0, params.q2_0, 0.0, 0.0])
    u = [0.2, -0.2, 0.0, 0.0]  # opens the arms: drives the tips apart, towards the stretched pose
    code = 0
    for k in range(5000):
        x_next = np.array(MODEL.step(x, u, pv, 1e-3)).ravel()
        code = int(MODEL.status(x_next, pv))
        if code:
            break
        x = x_next
    # the stretched pose is a kinematic stop: the arms decelerate into it and the step that
    # would cross it either lands near it (code 4), beyond it (code 3) or fails (code 2)
    assert code in (validity.STATUS_NOT_FINITE, validity.STATUS_CANNOT_CLOSE,
                    validity.STATUS_CLOSURE_SINGULAR), code
    assert np.all(np.isfinite(x))  # every accepted state was finite and valid
    assert int(MODEL.status(x, pv)) == 0
    assert validity.margins(x, pv)["closure_inverse_condition"] < 0.05  # it was approaching it
    msg = validity.diagnose(x_next, pv)
    assert msg is not None and any(
        s in msg for s in ("cannot close", "closure Jacobian", "crossed a closure singularity"))
    with pytest.raises(fb.ConfigurationError):
        validity.check_configuration(x_next, pv, what=f"state at t = {(k + 1) * 1e-3:g} s")


def test_a_nan_measure_never_passes_as_valid():
    pv = fb.FiveBarParameters().vector()
    # tips of links 1 and 2 coincide (|P2 - P1| = 0 with L3 = L4): the pose is undefined
    q1 = math.acos(0.5)  # P1 = (L/2, L sin q1); P2 = (L + L cos q2, ...) with q2 = pi - q1
    code = int(MODEL.status([q1, math.pi - q1, 0, 0], pv))
    assert code != validity.STATUS_OK


def test_not_finite_is_element_wise_and_large_finite_rates_are_finite():
    pv = fb.FiveBarParameters().vector()
    assert int(MODEL.status([1.8, 1.35, 1e301, -1e308], pv)) == validity.STATUS_OK
    for i in range(4):
        x = [1.8, 1.35, 0.0, 0.0]
        x[i] = math.nan if i % 2 else math.inf
        assert int(MODEL.status(x, pv)) == validity.STATUS_NOT_FINITE
