"""Two SRV02 servo motors driven in volts (equations in :mod:`.motor` and readme.md)."""

from .motor import (
    PARAMETERS,
    ROTOR_INERTIA,
    Srv02Options,
    Srv02OptionsError,
    component,
    reflected_inertia,
    static_torque_constant,
    symbols_by_name,
)

__all__ = [
    "PARAMETERS",
    "ROTOR_INERTIA",
    "Srv02Options",
    "Srv02OptionsError",
    "component",
    "reflected_inertia",
    "static_torque_constant",
    "symbols_by_name",
]
