"""Quadrature encoders on the two motor shafts: quantised angles and a filtered rate.

Per joint j, sampled every T_s (the communication step must equal T_s)::

    res   = 2 pi / counts                                  rad per count (4096 a turn)
    n_k   = floor((q_k - q_0) / res + phase)               integer count since the start
    qm_k  = q_0 + n_k res          (quantised = 1)         measured angle, rad
          = q_k                    (quantised = 0)
    w_k   = a w_(k-1) + b (qm_k - qm_(k-1))                filtered rate, rad/s
    a = (2 - wc T_s) / (2 + wc T_s),  b = 2 wc / (2 + wc T_s),  wc = 2 pi f_c

w is the Tustin (bilinear) discretisation of the high-pass-filtered derivative
H(s) = wc s / (s + wc), as in Quanser's own models (f_c = 50 Hz by default). ``phase``
in [0, 1) is where the initial pose q_0 sits inside its count (0.5: mid-count, so the
quantisation error is in [-res/2, res/2)). The filter starts at rest on q_0
(qm_(-1) = q_0, w_(-1) = 0); q_0 is the input at the start (the scenario's initial links).

Sampling follows the master's contract (outputs are read *after* a step, with the inputs
the unit was stepped with): a step over [t_k, t_k + T_s] samples the input it is given
(under Gauss-Seidel, the angle at t_k + T_s, since the encoder's outputs declare a
dependency on its inputs and it runs after its source; under Jacobi, the angle at t_k: a
one-step delay) and stores (qm, w); the outputs are that stored sample. Before the first
step the outputs are the sample of the current input (which also keeps the declared
dependency). Inputs q1 q2 (rad); outputs q1_m q2_m (rad), dq1_m dq2_m (rad/s); state: the
last sample's angles and rates, a flag once sampled, and a flag set when a step differs
from T_s (status 2).

Not :mod:`..sampling`: its rule also takes a sample at t0 whose state update the first
step uses, so the filter would advance twice over the first step (w = a b dq instead of
b dq) and the rig's recordings would change; the encoder samples once per step only.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import casadi as ca

from cosim.component import POSITIVE, Component, Variable, all_finite
from cosim.options import OptionsError, parse_options

__all__ = ["PARAMETERS", "EncoderOptions", "EncoderOptionsError", "component", "filter_coefficients"]

PARAMETERS: tuple[Variable, ...] = (
    Variable("counts", 4096.0, "1/rev", "encoder counts per revolution (quadrature)", min=1.0),
    Variable("quantised", 1.0, "", "1: quantise the angle; 0: pass it through exactly", min=0.0, max=1.0),
    Variable("phase", 0.5, "", "position of the initial pose inside its count, in [0, 1)", min=0.0, max=1.0),
    Variable("f_c", 50.0, "Hz", "cut-off of the high-pass-filtered derivative", min=POSITIVE),
    Variable("T_s", 1e-3, "s", "sample period (must equal the communication step)", min=POSITIVE),
    Variable("q1_0", 0.0, "rad", "initial angle at A (the count's origin)"),
    Variable("q2_0", 0.0, "rad", "initial angle at B (the count's origin)"),
)

STATES: tuple[Variable, ...] = (
    Variable("q1_m_last", 0.0, "rad", "measured angle at A, last sample"),
    Variable("q2_m_last", 0.0, "rad", "measured angle at B, last sample"),
    Variable("dq1_m_last", 0.0, "rad/s", "filtered rate at A, last sample"),
    Variable("dq2_m_last", 0.0, "rad/s", "filtered rate at B, last sample"),
    Variable("step_mismatch", 0.0, "", "1 once a step differed from T_s"),
    Variable("sampled", 0.0, "", "1 once a step has taken a sample (the outputs are the state)"),
)


class EncoderOptionsError(OptionsError):
    """Unknown option of the encoder component."""


@dataclass(frozen=True)
class EncoderOptions:
    """No options; resolution, filter and sample period are parameters."""


def filter_coefficients(f_c, T_s):
    """(a, b) of w_k = a w_(k-1) + b (qm_k - qm_(k-1)); numbers or CasADi symbols."""
    wc = 2 * math.pi * f_c
    return (2 - wc * T_s) / (2 + wc * T_s), 2 * wc / (2 + wc * T_s)


def component(**options) -> Component:
    """The encoder Component (no options)."""
    parse_options(EncoderOptions, "encoder", options, error=EncoderOptionsError)
    t, h = ca.SX.sym("t"), ca.SX.sym("h")
    x = ca.SX.sym("x", len(STATES))
    u = ca.SX.sym("u", 2)
    p = ca.SX.sym("p", len(PARAMETERS))
    P = {v.name: p[i] for i, v in enumerate(PARAMETERS)}
    q0 = ca.vertcat(P["q1_0"], P["q2_0"])
    res = 2 * ca.pi / P["counts"]
    n = ca.floor((u - q0) / res + P["phase"])
    qm = ca.if_else(P["quantised"] > 0.5, q0 + n * res, u)
    a, b = filter_coefficients(P["f_c"], P["T_s"])
    # the sample of u: the filter advanced from the last stored sample
    sample = ca.vertcat(qm, a * x[2:4] + b * (qm - x[0:2]))
    mismatch = ca.fabs(h - P["T_s"]) > 1e-9 * P["T_s"]
    x_next = ca.vertcat(sample, ca.fmax(x[4], mismatch), 1)
    # after a step the outputs are its stored sample (evaluating the filter again here
    # would apply it twice: y = a w); at the start, the sample of the input given
    y = ca.if_else(x[5] > 0.5, x[0:4], sample)
    x0 = ca.vertcat(q0, 0, 0, 0, 0)
    valid = ca.logic_and(ca.logic_and(P["counts"] >= 1, P["f_c"] > 0),
                         ca.logic_and(P["T_s"] > 0, ca.logic_and(P["phase"] >= 0, P["phase"] < 1)))
    code = ca.if_else(all_finite(u), ca.if_else(x[4] > 0, 2, ca.if_else(valid, 0, 3)), 1)
    args = ["t", "x", "u", "p"]
    return Component(
        name="encoder",
        description="quadrature encoders: quantised angles and high-pass-filtered rates",
        inputs=(Variable("q1", 0.0, "rad", "true angle at A"), Variable("q2", 0.0, "rad", "true angle at B")),
        outputs=(
            Variable("q1_m", 0.0, "rad", "measured angle at A"),
            Variable("q2_m", 0.0, "rad", "measured angle at B"),
            Variable("dq1_m", 0.0, "rad/s", "filtered rate at A"),
            Variable("dq2_m", 0.0, "rad/s", "filtered rate at B"),
        ),
        parameters=PARAMETERS,
        states=STATES,
        initial_state=ca.Function("encoder_initial_state", [p], [x0], ["p"], ["x0"]),
        step=ca.Function("encoder_step", [t, x, u, p, h], [x_next], args + ["h"], ["x_next"]),
        output=ca.Function("encoder_output", [t, x, u, p], [y], args, ["y"]),
        status=ca.Function("encoder_status", [t, x, u, p], [code], args, ["code"]),
        status_messages=(
            "non-finite input q1 or q2",
            "a communication step differs from the encoder's sample period T_s "
            "(set T_s to the scenario's step_size)",
            "encoder parameters need counts >= 1, f_c > 0, T_s > 0 and 0 <= phase < 1",
        ),
        max_step=1.0,
    )
