"""SI unit strings of the components as FMI ``<BaseUnit>`` exponents (FMI 2.0 and 3.0).

A unit string is ``NUM[/DEN]``, each side factors joined by ``.``, a factor a symbol
with an optional integer exponent (``kg.m2``, ``N.m.s/rad``, ``rad/s2``, ``1/s``). The
symbols known here are the SI base units (plus ``rad``, which FMI lists as a base unit),
the derived units the components use and ``rev`` (2 pi rad). A string with another
symbol gets no BaseUnit (the ``<Unit>`` is still declared by name).
"""

from __future__ import annotations

import math

__all__ = ["BASE_UNITS", "base_unit"]

#: FMI BaseUnit attributes, in the order the standard lists them
BASE_UNITS = ("kg", "m", "s", "A", "K", "mol", "cd", "rad")

# symbol -> (exponents by BASE_UNITS position, factor to base)
_SYMBOLS: dict[str, tuple[tuple[int, ...], float]] = {
    "kg": ((1, 0, 0, 0, 0, 0, 0, 0), 1.0),
    "m": ((0, 1, 0, 0, 0, 0, 0, 0), 1.0),
    "s": ((0, 0, 1, 0, 0, 0, 0, 0), 1.0),
    "A": ((0, 0, 0, 1, 0, 0, 0, 0), 1.0),
    "K": ((0, 0, 0, 0, 1, 0, 0, 0), 1.0),
    "mol": ((0, 0, 0, 0, 0, 1, 0, 0), 1.0),
    "cd": ((0, 0, 0, 0, 0, 0, 1, 0), 1.0),
    "rad": ((0, 0, 0, 0, 0, 0, 0, 1), 1.0),
    "rev": ((0, 0, 0, 0, 0, 0, 0, 1), 2.0 * math.pi),
    "N": ((1, 1, -2, 0, 0, 0, 0, 0), 1.0),
    "J": ((1, 2, -2, 0, 0, 0, 0, 0), 1.0),
    "W": ((1, 2, -3, 0, 0, 0, 0, 0), 1.0),
    "V": ((1, 2, -3, -1, 0, 0, 0, 0), 1.0),
    "Ohm": ((1, 2, -3, -2, 0, 0, 0, 0), 1.0),
    "Hz": ((0, 0, -1, 0, 0, 0, 0, 0), 1.0),
}


def _factor(token: str) -> tuple[tuple[int, ...], float] | None:
    symbol = token.rstrip("0123456789")
    power = int(token[len(symbol):] or 1)
    if symbol not in _SYMBOLS:
        return None
    exps, factor = _SYMBOLS[symbol]
    return tuple(e * power for e in exps), factor ** power


def base_unit(unit: str) -> dict[str, str] | None:
    """The ``<BaseUnit>`` attributes of ``unit`` (nonzero exponents, and ``factor`` when
    it is not 1), or None when the string is not understood (or is empty)."""
    if not unit:
        return None
    parts = unit.split("/")
    if len(parts) > 2:
        return None
    total, factor = [0] * len(BASE_UNITS), 1.0
    for sign, side in zip((1, -1), parts):
        for token in side.split("."):
            if token == "1":
                continue
            parsed = _factor(token)
            if parsed is None:
                return None
            exps, f = parsed
            total = [t + sign * e for t, e in zip(total, exps)]
            factor *= f ** sign
    attrs = {b: str(e) for b, e in zip(BASE_UNITS, total) if e}
    if factor != 1.0:
        attrs["factor"] = repr(factor)
    return attrs
