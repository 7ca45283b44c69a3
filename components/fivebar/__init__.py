"""The five-bar parallel robot plant (see readme.md for equations and paper deviations).

Public API:

- :func:`component` (``cosim.components.load("fivebar", **options)``): the Component;
- :func:`model`: CasADi Functions (closure, kinematics, rho, M, C, g, ode, step, energy,
  status), all taking the full parameter vector p; names in :mod:`.model`;
- :class:`FiveBarParameters`, :data:`PARAMETER_NAMES`: the parameter vector;
- symbolic builders for SX/MX graphs: the modules :mod:`.kinematics` (closure_angles,
  forward_kinematics, inverse_kinematics, rho, closure_conditioning, ...) and
  :mod:`.dynamics` (mass_matrix, coriolis_matrix, gravity, ode, energy, ...).
"""

from . import dynamics, kinematics, lagrangian, validity
from .integrator import DEFAULT_SUBSTEPS, rk4_step
from .kinematics import (
    ELBOWS_OUT,
    closure_angles,
    closure_conditioning,
    forward_kinematics,
    inverse_kinematics,
    rho,
)
from .model import FiveBarModel, model
from .parameters import NP, PARAMETER_NAMES, PARAMETER_UNITS, FiveBarParameters, ParameterError, unpack
from .plant import INPUT_NAMES, MAX_STEP, OUTPUT_NAMES, STATE_NAMES, PlantOptions, PlantOptionsError, component
from .validity import ConfigurationError, Tolerances, check_configuration, diagnose

__all__ = [
    "component",
    "PlantOptions",
    "PlantOptionsError",
    "model",
    "FiveBarModel",
    "FiveBarParameters",
    "ParameterError",
    "ConfigurationError",
    "Tolerances",
    "check_configuration",
    "diagnose",
    "PARAMETER_NAMES",
    "PARAMETER_UNITS",
    "NP",
    "INPUT_NAMES",
    "OUTPUT_NAMES",
    "STATE_NAMES",
    "MAX_STEP",
    "DEFAULT_SUBSTEPS",
    "ELBOWS_OUT",
    "unpack",
    "rk4_step",
    "closure_angles",
    "closure_conditioning",
    "forward_kinematics",
    "inverse_kinematics",
    "rho",
    "kinematics",
    "dynamics",
    "lagrangian",
    "validity",
]
