"""Shared CMAC core of the cmac_sd and cmac_smc controllers (not a component itself).

:mod:`.network` has the receptive fields, output and adaptation laws as CasADi
expressions, :mod:`.layout` the state layout and the projected Euler step,
and :mod:`.controller` assembles a controller Component from them. The joint-space
controller interface shared by all four controllers is :mod:`cosim.components.tracking`
(its names are imported from there, not re-exported here).
"""

from cosim.components.cmac.controller import CMAC_PARAMETERS, CmacDesign, build_cmac_component
from cosim.components.cmac.layout import CmacLayout, ProjectionBounds, euler_projected, evenly_spaced
from cosim.components.cmac.network import (
    AdaptationRates,
    adaptation_rates,
    network_output,
    receptive_fields,
)

__all__ = [
    "CMAC_PARAMETERS",
    "CmacDesign",
    "build_cmac_component",
    "CmacLayout",
    "ProjectionBounds",
    "euler_projected",
    "evenly_spaced",
    "AdaptationRates",
    "adaptation_rates",
    "network_output",
    "receptive_fields",
]
