"""The voltage stage between a torque controller and the SRV02 motors.

    v_j = sat(tau_j / k_tau, v_max),   k_tau = eta_g Kg eta_m kt / Rm   (N.m/V)

Each controller keeps its torque law (output tau1 tau2, N.m); this stage turns the
command into the armature voltage through the motor's static torque constant (the
stall torque per volt), as a Simulink model feeding the DAQ board would. It does not
compensate back-EMF or friction: those act on the rig as the plant's extra damping.
The motor parameters are the srv02 component's (same names and defaults, one table).
Inputs tau1 tau2 (N.m), outputs v1 v2 (V); stateless.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from cosim.component import Component, Variable, all_finite
from cosim.components.srv02 import PARAMETERS as SRV02_PARAMETERS
from cosim.components.srv02 import static_torque_constant, symbols_by_name
from cosim.options import OptionsError, parse_options

__all__ = ["PARAMETERS", "VoltageOptions", "VoltageOptionsError", "component"]

_USED = ("Rm", "kt", "Kg", "eta_m", "eta_g", "v_max")
PARAMETERS: tuple[Variable, ...] = tuple(v for v in SRV02_PARAMETERS if v.name in _USED)


class VoltageOptionsError(OptionsError):
    """Unknown option of the voltage component."""


@dataclass(frozen=True)
class VoltageOptions:
    """No options; the motor constants are parameters."""


def component(**options) -> Component:
    """The voltage-stage Component (no options)."""
    parse_options(VoltageOptions, "voltage", options, error=VoltageOptionsError)
    t, h = ca.SX.sym("t"), ca.SX.sym("h")
    x = ca.SX.sym("x", 0)
    u = ca.SX.sym("u", 2)
    p = ca.SX.sym("p", len(PARAMETERS))
    P = symbols_by_name(p, PARAMETERS)
    k_tau = static_torque_constant(P)
    v = ca.fmin(ca.fmax(u / k_tau, -P["v_max"]), P["v_max"])
    code = ca.if_else(all_finite(u), ca.if_else(k_tau > 0, 0, 2), 1)
    args = ["t", "x", "u", "p"]
    return Component(
        name="voltage",
        description="torque command -> armature voltage through the static torque constant",
        inputs=(
            Variable("tau1", 0.0, "N.m", "torque command for motor A"),
            Variable("tau2", 0.0, "N.m", "torque command for motor B"),
        ),
        outputs=(
            Variable("v1", 0.0, "V", "armature voltage command for motor A"),
            Variable("v2", 0.0, "V", "armature voltage command for motor B"),
        ),
        parameters=PARAMETERS,
        states=(),
        initial_state=ca.Function("voltage_initial_state", [p], [ca.SX(0, 1)], ["p"], ["x0"]),
        step=ca.Function("voltage_step", [t, x, u, p, h], [x], args + ["h"], ["x_next"]),
        output=ca.Function("voltage_output", [t, x, u, p], [v], args, ["y"]),
        status=ca.Function("voltage_status", [t, x, u, p], [code], args, ["code"]),
        status_messages=("non-finite input tau1 or tau2",
                         "the static torque constant eta_g Kg eta_m kt / Rm must be > 0"),
        max_step=1.0,
    )
