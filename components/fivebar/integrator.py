"""The plant's discrete step: classical RK4 over a fixed number of equal internal substeps.

Why substeps: the motor viscosity makes the plant stiff-ish. The fastest mode is about
-Lm / lambda_min(M) (up to about -1.6e3 1/s with the defaults over the workspace; see
the readme), so one RK4 step of 1 ms sits at lambda h ~ -1.6, inaccurate for the fast
mode and near RK4's stability limit (-2.79). With ``substeps`` = 4 (default) each RK4 step
is 0.25 ms, lambda h ~ -0.4. The substep count is fixed at build time, so the step is
one straight-line CasADi graph (cheap to compile and to run in C).
"""

from __future__ import annotations

from typing import Callable

import casadi as ca

__all__ = ["DEFAULT_SUBSTEPS", "rk4_step", "rk4_function"]

DEFAULT_SUBSTEPS = 4


def rk4_step(f: Callable, x, u, p, h, substeps: int = DEFAULT_SUBSTEPS):
    """x after time h (s) of xdot = f(x, u, p) with u held, by ``substeps`` RK4 steps."""
    if not isinstance(substeps, int) or isinstance(substeps, bool) or substeps < 1:
        raise ValueError(f"substeps must be a positive integer, got {substeps!r}")
    hs = h / substeps
    for _ in range(substeps):
        k1 = f(x, u, p)
        k2 = f(x + 0.5 * hs * k1, u, p)
        k3 = f(x + 0.5 * hs * k2, u, p)
        k4 = f(x + hs * k3, u, p)
        x = x + (hs / 6) * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


def rk4_function(f: Callable, nx: int, nu: int, np_: int, substeps: int, name: str) -> ca.Function:
    """``name``(x, u, p, h) -> x_next as an SX Function (common subexpressions merged)."""
    x = ca.SX.sym("x", nx)
    u = ca.SX.sym("u", nu)
    p = ca.SX.sym("p", np_)
    h = ca.SX.sym("h")
    return ca.Function(
        name, [x, u, p, h], [rk4_step(f, x, u, p, h, substeps)],
        ["x", "u", "p", "h"], ["x_next"], {"cse": True},
    )

