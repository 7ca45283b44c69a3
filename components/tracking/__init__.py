"""The joint-space tracking interface of the controllers (not a component itself).

:mod:`.interface` has the inputs, the torque and sliding-variable outputs, the tracking
errors, the torque limit and the options parser; :mod:`.assembly`
the symbols and the Component every controller (cmac_sd, cmac_smc, rbf, pd) is built from.
"""

from cosim.components.tracking.assembly import (
    NONFINITE_INPUT,
    ControllerSymbols,
    controller_symbols,
    tracking_component,
)
from cosim.components.tracking.interface import (
    SLIDING_OUTPUTS,
    TORQUE_OUTPUTS,
    TRACKING_INPUTS,
    ControllerOptionsError,
    TrackingErrors,
    clip,
    parse_options,
    saturate,
    sliding_variable,
    tracking_errors,
)

__all__ = [
    "NONFINITE_INPUT",
    "ControllerSymbols",
    "controller_symbols",
    "tracking_component",
    "SLIDING_OUTPUTS",
    "TORQUE_OUTPUTS",
    "TRACKING_INPUTS",
    "ControllerOptionsError",
    "TrackingErrors",
    "clip",
    "parse_options",
    "saturate",
    "sliding_variable",
    "tracking_errors",
]
