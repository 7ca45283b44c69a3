"""Unit strings: their grammar, SI dimensions, conversions and engineering prefixes.

A unit string is ``NUM[/DEN]``, each side factors joined by ``.``, a factor a symbol
with an optional integer exponent (``kg.m2``, ``N.m.s/rad``, ``rad/s2``, ``1/s``;
``rad^2`` is read as ``rad2``, the form the metric reducers write). The symbols known
here are the SI base units (plus ``rad``, which FMI lists as a base unit), the derived
units the components use, ``rev`` (2 pi rad), ``deg`` and ``min``/``h``; each but ``kg``,
``deg``, ``rev``, ``min`` and ``h`` takes an SI prefix (``mrad``, ``mm``, ``uV``, ``kN``).

* :func:`base_unit`: the FMI ``<BaseUnit>`` of a string (FMI 2.0 and 3.0); a string with
  an unknown symbol gets none (the ``<Unit>`` is still declared by name);
* :func:`conversion_factor`: the number a value in one unit is multiplied by to be
  shown in another of the same dimension (``rad2`` -> ``mrad2``: 1e6);
* :func:`engineering_unit`: the prefixed unit that shows a magnitude between 1 and 1000;
* :func:`pretty`: the string for a reader (``mrad^2``, ``N.m/s``).
"""

from __future__ import annotations

import math
import re

from cosim.errors import CosimError

__all__ = ["BASE_UNITS", "PREFIXES", "UnitError", "base_unit", "unit_factors", "unit_string", "dimension",
           "conversion_factor", "engineering_unit", "pretty"]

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
    "g": ((1, 0, 0, 0, 0, 0, 0, 0), 1e-3),
    "deg": ((0, 0, 0, 0, 0, 0, 0, 1), math.pi / 180.0),
    "min": ((0, 0, 1, 0, 0, 0, 0, 0), 60.0),
    "h": ((0, 0, 1, 0, 0, 0, 0, 0), 3600.0),
}

#: SI prefixes a symbol may carry (``u`` for micro, as FMI's ASCII names do)
PREFIXES: dict[str, float] = {"G": 1e9, "M": 1e6, "k": 1e3, "c": 1e-2, "m": 1e-3, "u": 1e-6,
                              "n": 1e-9, "p": 1e-12}
_UNPREFIXED = frozenset({"kg", "deg", "rev", "min", "h"})
_ENGINEERING = ("G", "M", "k", "", "m", "u", "n", "p")  # steps of 1000, no centi


def _symbol(symbol: str) -> tuple[tuple[int, ...], float] | None:
    """The exponents and factor of one symbol, an SI prefix allowed (``mrad``)."""
    if symbol in _SYMBOLS:
        return _SYMBOLS[symbol]
    prefix, rest = symbol[:1], symbol[1:]
    if prefix in PREFIXES and rest in _SYMBOLS and rest not in _UNPREFIXED:
        exps, factor = _SYMBOLS[rest]
        return exps, PREFIXES[prefix] * factor
    return None


def _factor(token: str) -> tuple[tuple[int, ...], float] | None:
    token = token.replace("^", "")
    symbol = token.rstrip("0123456789")
    power = int(token[len(symbol):] or 1)
    known = _symbol(symbol)
    if known is None:
        return None
    exps, factor = known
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


class UnitError(CosimError, ValueError):
    """A unit string that does not follow the grammar of this module."""


# a symbol (letters, or %) with an optional integer exponent: "kg", "m2", "Ohm", "%"
_TOKEN = re.compile(r"(?:[^\W\d_]+|%)\^?(\d*)")


def unit_factors(unit: str) -> dict[str, int]:
    """``unit``'s symbols and their (nonzero) exponents, denominators negative, in order
    of appearance: ``"N.m/rad.s2"`` -> ``{"N": 1, "m": 1, "rad": -1, "s": -2}``; ``""``
    and ``"1"`` -> ``{}``. Raises :class:`UnitError` (one line, quoting the string) when
    it is not ``NUM[/DEN]`` of ``.``-joined factors."""
    if not isinstance(unit, str):
        raise UnitError(f"a unit must be a string, got {unit!r}")
    if unit in ("", "1"):
        return {}
    parts = unit.split("/")
    out: dict[str, int] = {}
    for sign, side in zip((1, -1), parts):
        for token in side.split("."):
            m = _TOKEN.fullmatch(token)
            if len(parts) > 2 or not (token == "1" or (m and m.group(1) != "0")):
                raise UnitError(f"unit {unit!r} is not NUM[/DEN] of factors joined by '.', each a "
                                f"symbol with an optional integer exponent (e.g. 'N.m/rad', 'm/s2')")
            if token != "1":
                symbol = token[:m.start(1)].rstrip("^")
                out[symbol] = out.get(symbol, 0) + sign * int(m.group(1) or 1)
    return {k: e for k, e in out.items() if e}


def unit_string(factors: dict[str, int]) -> str:
    """The unit string of ``factors`` (as :func:`unit_factors` returns): positive
    exponents over negative ones, ``"1/s"`` for a pure denominator, ``""`` for none."""
    def side(sign: int) -> str:
        return ".".join(s + (str(abs(e)) if abs(e) != 1 else "") for s, e in factors.items() if e * sign > 0)

    num, den = side(1), side(-1)
    if not den:
        return num
    return f"{num or '1'}/{den}"


def dimension(unit: str) -> tuple[tuple[int, ...], float]:
    """``unit``'s exponents of :data:`BASE_UNITS` and its factor to them (``mrad2``:
    rad^2 and 1e-6). Raises :class:`UnitError` for a string outside the grammar or with
    a symbol not known here."""
    unit_factors(unit)  # the grammar, with its message
    if unit in ("", "1"):
        return (0,) * len(BASE_UNITS), 1.0
    total, factor = [0] * len(BASE_UNITS), 1.0
    for sign, side in zip((1, -1), unit.split("/")):
        for token in side.split("."):
            if token == "1":
                continue
            parsed = _factor(token)
            if parsed is None:
                raise UnitError(f"unit {unit!r}: unknown symbol in {token!r} (known: "
                                f"{', '.join(_SYMBOLS)}, with an SI prefix {''.join(PREFIXES)})")
            exps, f = parsed
            total = [t + sign * e for t, e in zip(total, exps)]
            factor *= f ** sign
    return tuple(total), factor


def conversion_factor(unit: str, to: str) -> float:
    """The factor a value in ``unit`` is multiplied by to be given in ``to``; raises
    :class:`UnitError` naming both when their dimensions differ."""
    (a, fa), (b, fb) = dimension(unit), dimension(to)
    if a != b:
        raise UnitError(f"cannot show a value in {unit or '1'!r} in {to!r}: not the same dimension")
    return fa / fb


def engineering_unit(unit: str, magnitude: float) -> str:
    """``unit`` with the SI prefix (steps of 1000) on its first symbol that shows
    ``magnitude`` (a value in ``unit``) between 0.1 and 100: ``("rad2", 3.4e-6)`` ->
    ``"mrad2"`` (3.4), ``("m", 4e-4)`` -> ``"mm"`` (0.4), ``("N.m", 0.2)`` -> ``"N.m"``.
    ``unit`` itself where it has no prefixable first symbol or the magnitude is 0 or not
    finite."""
    factors = unit_factors(unit)
    if not factors or not math.isfinite(magnitude) or magnitude == 0:
        return unit
    first, power = next(iter(factors.items()))
    base, scale = first, 1.0
    if first not in _SYMBOLS and first[:1] in PREFIXES and first[1:] in _SYMBOLS:
        base, scale = first[1:], PREFIXES[first[:1]]
    if base in _UNPREFIXED or base not in _SYMBOLS or power < 0:
        return unit
    value = abs(magnitude) * scale ** power  # in the unprefixed unit
    best = ""
    for p in _ENGINEERING:
        best = p
        if value / (PREFIXES.get(p, 1.0) ** power) >= 0.1:
            break
    return unit_string({(best + base if k == first else k): e for k, e in factors.items()})


def pretty(unit: str) -> str:
    """``unit`` for a reader: exponents after ``^`` (``mrad^2``, ``m/s^2``); ``""`` and
    ``"1"`` stay as they are."""
    factors = unit_factors(unit)
    if not factors:
        return unit

    def side(sign: int) -> str:
        return ".".join(s + (f"^{abs(e)}" if abs(e) != 1 else "") for s, e in factors.items() if e * sign > 0)

    num, den = side(1), side(-1)
    return f"{num or '1'}/{den}" if den else num
