"""Coefficients of a linear time-invariant block: checked matrices and a realisation.

Shared by the continuous (``lti``) and discrete (``discrete``) block families:

- :func:`matrix`, :func:`vector` read an option (a list of rows / of numbers, as YAML
  writes them, or a numpy array) into a float array, naming the component and option;
- :func:`tf_realisation` turns ``num``/``den`` (python-control's convention: descending
  powers of s, or of z for a discrete system, as ``ct.tf(num, den[, dt])``) into the
  controllable canonical form (scipy's ``tf2ss``), refusing an improper one;
- :func:`from_system` takes the matrices (and ``dt``) of a python-control object;
- :func:`siso_transfer_function` and :func:`state_space_matrices` read a block's options
  (``system`` or ``num``/``den``; ``system`` or ``A``..``D``), the one rule for the
  continuous and the discrete block;
- :func:`affine` writes ``M v`` for a constant ``M``, skipping its zeros, so that a zero
  of D is no structural feedthrough (the variable table reads the Jacobian's sparsity).
"""

from __future__ import annotations

import math

import casadi as ca
import numpy as np

from cosim.options import OptionsError

__all__ = ["LtiOptionsError", "matrix", "vector", "tf_realisation", "from_system", "siso_transfer_function",
           "abcd", "state_space_matrices", "affine", "finite_number"]


class LtiOptionsError(OptionsError):
    """An invalid coefficient option of a linear block (the message names block and option)."""


def fail(block: str, message: str):
    raise LtiOptionsError(f"component {block!r}: {message}")


def _is_number(v) -> bool:
    return isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)


def vector(block: str, name: str, value) -> np.ndarray:
    """A non-empty list of finite numbers as a float array."""
    if isinstance(value, np.ndarray):
        value = value.ravel().tolist()
    if _is_number(value):
        value = [value]
    if not (isinstance(value, (list, tuple)) and value and all(_is_number(v) for v in value)):
        fail(block, f"option {name} must be a non-empty list of numbers, got {value!r}")
    out = np.array(value, dtype=float)
    if not np.all(np.isfinite(out)):
        fail(block, f"option {name} must be finite, got {value!r}")
    return out


def matrix(block: str, name: str, value, shape: tuple[int | None, int | None]) -> np.ndarray:
    """A matrix given as a list of rows (or a number for 1 x 1), of ``shape`` (None: any)."""
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if _is_number(value):
        value = [[value]]
    ok = isinstance(value, (list, tuple)) and all(isinstance(r, (list, tuple)) for r in value)
    if ok and value:
        ok = all(len(r) == len(value[0]) and all(_is_number(v) for v in r) for r in value)
    if not ok:
        fail(block, f"option {name} must be a matrix (a list of rows of numbers), got {value!r}")
    out = np.array(value, dtype=float).reshape(len(value), len(value[0]) if value else 0)
    if not np.all(np.isfinite(out)):
        fail(block, f"option {name} must be finite, got {value!r}")
    for axis, want in enumerate(shape):
        if want is not None and out.shape[axis] != want:
            fail(block, f"option {name} must be {shape[0] if shape[0] is not None else 'n'} x "
                        f"{shape[1] if shape[1] is not None else 'n'}, got {out.shape[0]} x {out.shape[1]}")
    return out


def _strip(block: str, name: str, c: np.ndarray) -> np.ndarray:
    nz = np.flatnonzero(c)
    if nz.size == 0:
        return np.zeros(1)
    return c[nz[0]:]


def tf_realisation(block: str, num, den) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(A, B, C, D) of ``num(s) / den(s)`` (descending powers) in controllable canonical form.

    With den = a0 s^n + a1 s^(n-1) + ... + an and num padded to n + 1 coefficients b:
    A's first row is -a[1:] / a0 with ones below the diagonal, B = e1, D = b0 / a0 and
    C = b[1:] / a0 - D a[1:] / a0: the state x1 is the highest derivative of the
    canonical variable (scipy's ``tf2ss``)."""
    num = _strip(block, "num", vector(block, "num", num))
    den = vector(block, "den", den)
    if not np.any(den):
        fail(block, "option den is all zeros")
    den = _strip(block, "den", den)
    if len(num) > len(den):
        fail(block, f"improper transfer function: num has degree {len(num) - 1} above den's "
                    f"{len(den) - 1}; only proper ones (deg num <= deg den) can be realised")
    n = len(den) - 1
    a = den / den[0]
    b = np.concatenate([np.zeros(n + 1 - len(num)), num]) / den[0]
    D = np.array([[b[0]]])
    A = np.zeros((n, n))
    if n:
        A[0, :] = -a[1:]
        A[1:, :-1] = np.eye(n - 1)
    B = np.zeros((n, 1))
    if n:
        B[0, 0] = 1.0
    C = (b[1:] - b[0] * a[1:]).reshape(1, n)
    return A, B, C, D


def from_system(block: str, system, *, discrete: bool):
    """(A, B, C, D, dt) of a python-control ``TransferFunction`` or ``StateSpace``.

    A transfer function is realised by :func:`tf_realisation` (SISO only); a state space
    keeps its matrices (its state is the object's). ``dt`` is None for a continuous system."""
    import control

    if isinstance(system, control.TransferFunction):
        if system.ninputs != 1 or system.noutputs != 1:
            fail(block, f"option system: a MIMO transfer function ({system.noutputs} x {system.ninputs}) "
                        "has no canonical realisation here; pass ct.ss(system) to a state_space block")
        num, den = (np.asarray(c[0][0], dtype=float) for c in (system.num, system.den))
        A, B, C, D = tf_realisation(block, num, den)
    elif isinstance(system, control.StateSpace):
        A, B, C, D = (np.asarray(getattr(system, k), dtype=float) for k in "ABCD")
    else:
        fail(block, f"option system must be a python-control TransferFunction or StateSpace, "
                    f"got {type(system).__name__}")
    dt = system.dt
    if discrete:
        if dt is None or dt is False or dt == 0:
            fail(block, "option system is continuous (dt = 0); a discrete block needs ct.tf(..., dt) "
                        "or ct.c2d(system, dt)")
        dt = None if dt is True else float(dt)  # True: unspecified, the dt option decides
    elif dt not in (None, 0) and dt is not False:
        fail(block, f"option system is discrete (dt = {dt}); use the discrete block, or ct.d2c")
    else:
        dt = None
    return A, B, C, D, dt


def siso_transfer_function(block: str, opts, default: tuple, *, discrete: bool):
    """(A, B, C, D, dt) of a transfer-function block's options: ``system`` (a SISO
    python-control object) or ``num``/``den`` (together; ``default`` = (num, den) when
    neither is given). ``dt`` is the system's (None: continuous, or not given)."""
    family = "discrete_state_space" if discrete else "state_space"
    if opts.system is not None:
        if opts.num is not None or opts.den is not None:
            fail(block, "give either option system or num/den, not both")
        A, B, C, D, dt = from_system(block, opts.system, discrete=discrete)
        if B.shape[1] != 1 or C.shape[0] != 1:
            fail(block, f"option system must be SISO; use a {family} block for MIMO")
        return A, B, C, D, dt
    if (opts.num is None) != (opts.den is None):
        fail(block, "options num and den go together")
    num, den = (opts.num, opts.den) if opts.num is not None else default
    return (*tf_realisation(block, num, den), None)


def abcd(block: str, opts, default) -> tuple[np.ndarray, ...]:
    """A, B, C, D from the options (all four, or none for ``default``), shapes checked."""
    given = [k for k in "ABCD" if getattr(opts, k) is not None]
    if given and len(given) < 4:
        missing = [k for k in "ABCD" if k not in given]
        fail(block, f"options A, B, C, D go together; missing {', '.join(missing)}")
    values = [getattr(opts, k) for k in "ABCD"] if given else default
    A = matrix(block, "A", values[0], (None, None))
    n = A.shape[0]
    if A.shape[1] != n:
        fail(block, f"option A must be square, got {A.shape[0]} x {A.shape[1]}")
    B = matrix(block, "B", values[1], (n, None))
    C = matrix(block, "C", values[2], (None, n))
    D = matrix(block, "D", values[3], (C.shape[0], B.shape[1]))
    if B.shape[1] == 0 or C.shape[0] == 0:
        fail(block, "a state space needs at least one input and one output")
    return A, B, C, D


def state_space_matrices(block: str, opts, default: tuple, *, discrete: bool):
    """(A, B, C, D, x0, dt) of a state-space block's options: ``system`` or ``A``..``D``
    (all four; ``default`` when none), and ``x0`` (zeros when not given)."""
    if opts.system is not None:
        given = [k for k in "ABCD" if getattr(opts, k) is not None]
        if given:
            fail(block, f"give either option system or A, B, C, D, not both (got {', '.join(given)})")
        A, B, C, D, dt = from_system(block, opts.system, discrete=discrete)
    else:
        (A, B, C, D), dt = abcd(block, opts, default), None
    n = A.shape[0]
    x0 = np.zeros(n) if opts.x0 is None else vector(block, "x0", opts.x0)
    if len(x0) != n:
        fail(block, f"option x0 has {len(x0)} values for {n} states")
    return A, B, C, D, x0, dt


def affine(M: np.ndarray, v) -> ca.SX:
    """``M v`` for a constant matrix ``M`` and a CasADi column ``v``, term by term over
    ``M``'s non-zeros: a zero coefficient is no dependency (and no operation)."""
    rows = []
    for i in range(M.shape[0]):
        terms = [float(M[i, j]) * v[j] for j in range(M.shape[1]) if M[i, j] != 0.0]
        rows.append(ca.SX(0.0) if not terms else sum(terms[1:], terms[0]))
    return ca.vertcat(*rows) if rows else ca.SX(0, 1)


def finite_number(block: str, name: str, value, *, positive: bool = False) -> float:
    """``value`` as a finite float (> 0 when ``positive``), or a one-line error."""
    if not (_is_number(value) and math.isfinite(value) and (value > 0 or not positive)):
        rule = "a positive number" if positive else "a finite number"
        fail(block, f"option {name} must be {rule}, got {value!r}")
    return float(value)
