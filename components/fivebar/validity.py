"""When a five-bar state is valid, as a status code (CasADi) and as a diagnosis (numbers).

Checks, in this order (status code = position + 1; 0 = valid):

1. invalid mode: the assembly-mode parameter is not +1 or -1;
2. non-finite state: q or dq is NaN or infinite. Reached only when ``status`` is called
   directly on such a state (the step loop of ``cosim plant simulate``, a state given to
   the model's Functions): both co-simulation backends refuse a non-finite state
   themselves, at initialisation and after every substep, before calling ``status``;
3. loop cannot close: |P2 - P1| > L3 + L4 or |P2 - P1| < |L3 - L4|;
4. near singularity of the closure Jacobian: sigma_min/sigma_max of d(loop)/d(q3, q4)
   below ``closure_tolerance`` (links 3 and 4 nearly collinear, or P1 = P2 when L3 = L4);
5. reduced mass matrix losing rank: lambda_min/lambda_max of M(q) below ``mass_tolerance``;
6. parameter out of range: a link length <= 0, or a mass, centre distance, inertia or
   motor viscosity < 0 (checked first: nothing else means anything then).

Each check is written so that a NaN measure FAILS it (comparisons with NaN are false),
so an invalid state can never pass as valid.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import casadi as ca

from cosim.component import all_finite
from cosim.errors import CosimError

from . import dynamics as dyn
from . import kinematics as kin
from .parameters import (
    NONNEGATIVE_PARAMETERS,
    NP,
    PARAMETER_NAMES,
    POSITIVE_PARAMETERS,
    FiveBarParameters,
    ParameterError,
    unpack,
)

__all__ = [
    "Tolerances",
    "STATUS_OK",
    "STATUS_INVALID_MODE",
    "STATUS_NOT_FINITE",
    "STATUS_CANNOT_CLOSE",
    "STATUS_CLOSURE_SINGULAR",
    "STATUS_MASS_RANK",
    "STATUS_BAD_PARAMETER",
    "status_messages",
    "status_code",
    "mass_conditioning",
    "diagnose",
    "margins",
    "check_configuration",
    "ConfigurationError",
]

STATUS_OK = 0
STATUS_INVALID_MODE = 1
STATUS_NOT_FINITE = 2
STATUS_CANNOT_CLOSE = 3
STATUS_CLOSURE_SINGULAR = 4
STATUS_MASS_RANK = 5
STATUS_BAD_PARAMETER = 6

_MODE = PARAMETER_NAMES.index("mode")


class ConfigurationError(CosimError, ValueError):
    """A five-bar configuration that cannot be assembled or simulated (message says why)."""


@dataclass(frozen=True)
class Tolerances:
    """Refusal thresholds (dimensionless ratios)."""

    closure: float = 1e-2  # sigma_min/sigma_max of phi_p; 1e-2 ~ 1.1 deg from collinear (L3 = L4)
    mass: float = 1e-9  # lambda_min/lambda_max of M(q)

    def __post_init__(self) -> None:
        for name in ("closure", "mass"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and 0 < value < 1):
                raise ConfigurationError(f"tolerance {name!r} must be in (0, 1), got {value!r}")


def status_messages(tol: Tolerances) -> tuple[str, ...]:
    """The messages for status codes 1..6 (a code k maps to message k - 1)."""
    return (
        "invalid assembly mode: parameter 'mode' must be +1 or -1",
        "five-bar state is not finite: q1, q2, dq1 or dq2 is NaN or infinite (a state given to "
        "status directly; the co-simulation backends refuse a non-finite state themselves)",
        "five-bar loop cannot close: |P2 - P1| > L3 + L4 or |P2 - P1| < |L3 - L4| "
        "(P1, P2 the tips of links 1 and 2)",
        "near singularity of the closure Jacobian: links 3 and 4 nearly collinear "
        f"(sigma_min/sigma_max of d loop/d(q3, q4) < {tol.closure:g})",
        "reduced mass matrix M(q) losing rank: "
        f"lambda_min/lambda_max < {tol.mass:g} (check masses and inertias)",
        "five-bar parameter out of range: link lengths L1..L5 must be > 0; masses, centre "
        "distances, inertias and Lm1, Lm2 >= 0",
    )


def mass_conditioning(mass):
    """lambda_min / lambda_max of a symmetric 2x2 matrix (NaN/negative if not SPD)."""
    half_trace = (mass[0, 0] + mass[1, 1]) / 2
    radius = ca.sqrt(((mass[0, 0] - mass[1, 1]) / 2) ** 2 + mass[0, 1] * mass[1, 0])
    lam_max = half_trace + radius
    det = mass[0, 0] * mass[1, 1] - mass[0, 1] * mass[1, 0]
    return det / lam_max**2


def status_code(x, p, tol: Tolerances):
    """Status code (see the module docstring) of state x under parameters p, an expression."""
    s = unpack(p)
    q = x[0:2]
    in_range = 1
    for name in POSITIVE_PARAMETERS:
        in_range = ca.logic_and(in_range, p[PARAMETER_NAMES.index(name)] > 0)
    for name in NONNEGATIVE_PARAMETERS:
        in_range = ca.logic_and(in_range, p[PARAMETER_NAMES.index(name)] >= 0)
    mode_ok = ca.logic_or(s.mode == 1, s.mode == -1)
    finite = all_finite(x)
    # k = ((L3 + L4)^2 - |d|^2)(|d|^2 - (L3 - L4)^2) < 0 iff one factor is (both cannot be
    # negative with positive lengths, checked first)
    closes = kin.loop_geometry(q, p).discriminant >= 0
    cond = kin.closure_conditioning(q, p)[0]
    regular = cond >= tol.closure
    mass_ok = mass_conditioning(dyn.mass_matrix(q, p)) >= tol.mass
    return ca.if_else(
        in_range == 0, STATUS_BAD_PARAMETER,
        ca.if_else(
            mode_ok == 0, STATUS_INVALID_MODE,
            ca.if_else(finite == 0, STATUS_NOT_FINITE,
                       ca.if_else(closes == 0, STATUS_CANNOT_CLOSE,
                                  ca.if_else(regular == 0, STATUS_CLOSURE_SINGULAR,
                                             ca.if_else(mass_ok == 0, STATUS_MASS_RANK,
                                                        STATUS_OK))))),
    )


@functools.lru_cache(maxsize=1)
def _measures() -> ca.Function:
    q = ca.SX.sym("q", 2)
    p = ca.SX.sym("p", NP)
    geo = kin.loop_geometry(q, p)
    dist = ca.norm_2(geo.tip2 - geo.tip1)
    cond = kin.closure_conditioning(q, p)
    mass_ratio = mass_conditioning(dyn.mass_matrix(q, p))
    return ca.Function("fivebar_validity_measures", [q, p], [dist, cond[0], cond[1], mass_ratio])


def margins(x, params) -> dict[str, float]:
    """Distances to refusal at state x: |P2 - P1| (m), the closure measures, M's ratio."""
    p = params.vector() if isinstance(params, FiveBarParameters) else [float(v) for v in params]
    dist, cond, sin34, mass_ratio = (float(v) for v in _measures()([float(v) for v in x][0:2], p))
    return {"tip_distance": dist, "closure_inverse_condition": cond,
            "transmission_sine": sin34, "mass_ratio": mass_ratio}


def diagnose(x, params: FiveBarParameters | list | tuple, tol: Tolerances = Tolerances()) -> str | None:
    """None when the state is valid, else a one-line message with the numbers that failed."""
    p = params.vector() if isinstance(params, FiveBarParameters) else [float(v) for v in params]
    mode = p[_MODE]
    if mode not in (1.0, -1.0):
        return f"invalid assembly mode: parameter 'mode' must be +1 or -1, got {mode!r}"
    try:
        pp = FiveBarParameters.from_vector(p)
    except ParameterError as exc:  # a length <= 0, a negative mass...
        return str(exc)
    x = [float(v) for v in x]
    if not all(math.isfinite(v) for v in x):
        return (f"five-bar state is not finite: (q1, q2, dq1, dq2) = {tuple(x)} (the step left "
                "the valid workspace: the loop could not close or crossed a closure singularity)")
    dist, cond, sin34, mass_ratio = (float(v) for v in _measures()(x[0:2], p))
    reach, inner = pp.L3 + pp.L4, abs(pp.L3 - pp.L4)
    where = f"at q = ({x[0]:.6g}, {x[1]:.6g}) rad"
    if not dist <= reach:
        return (f"five-bar loop cannot close {where}: |P2 - P1| = {dist:.6g} m "
                f"> L3 + L4 = {reach:.6g} m")
    if not dist >= inner:
        return (f"five-bar loop cannot close {where}: |P2 - P1| = {dist:.6g} m "
                f"< |L3 - L4| = {inner:.6g} m")
    if not cond >= tol.closure:
        return (f"near singularity of the closure Jacobian {where}: links 3 and 4 nearly "
                f"collinear, |sin(theta4 - theta3)| = {sin34:.3g}, sigma_min/sigma_max = "
                f"{cond:.3g} < {tol.closure:g} (|P2 - P1| = {dist:.6g} m)")
    if not mass_ratio >= tol.mass:
        return (f"reduced mass matrix M(q) losing rank {where}: lambda_min/lambda_max = "
                f"{mass_ratio:.3g} < {tol.mass:g} (check masses and inertias)")
    return None


def check_configuration(x, params, tol: Tolerances = Tolerances(), what: str = "configuration") -> None:
    """Raise :class:`ConfigurationError` (message from :func:`diagnose`) if x is invalid."""
    problem = diagnose(x, params, tol)
    if problem is not None:
        raise ConfigurationError(f"five-bar {what} refused: {problem}")
