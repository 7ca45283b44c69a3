"""``NAME=VALUE`` on a command line: the one parser for ``--set``, ``--param``, ``--x``.

Two steps, so each front door keeps its own wording for *where* the text came from:

* :func:`split_assignment` cuts ``NAME=VALUE`` at the first ``=`` into the name and the
  value text, both without surrounding blanks (``" Lm1 = 0.5"`` -> ``("Lm1", "0.5")``);
  no ``=`` or an empty name is an :class:`AssignmentError`.
* :func:`parse_value` types a value text by the rules of ``--set``: a quoted text
  (``'1.5'`` or ``"true"``) is the text inside the quotes; ``true``/``false`` (any case)
  are 1.0/0.0; a number is a float and must be finite; anything else is the text itself
  (a String, an Enumeration item by name), checked later against the variable's type.
* :func:`parse_number` is the numeric-only form (``--param`` of a CasADi component, a
  state, a time): a finite float or an :class:`AssignmentError`.
* :func:`parse_assignments` reads many ``NAME=VALUE`` items into a dict (a later one for
  the same name wins).
* :func:`option_value` and :func:`option_assignments` read ``--option KEY=VALUE`` (of
  ``cosim build`` and ``cosim linearize``) as YAML, as a scenario's ``options:`` are.

Every error is one line naming the option (``what``) and the text it got. The module
imports nothing of the project but :mod:`cosim.errors`, so every layer may use it.
"""

from __future__ import annotations

import math
from typing import Callable, Iterable, TypeVar

from cosim.errors import CosimError

__all__ = ["AssignmentError", "split_assignment", "parse_value", "parse_number", "option_value",
           "option_assignments", "parse_assignments"]

T = TypeVar("T")


class AssignmentError(CosimError, ValueError):
    """A ``NAME=VALUE`` text that cannot be used (one line: the option and the text)."""


def split_assignment(text: str, what: str = "an assignment", form: str = "NAME=VALUE") -> tuple[str, str]:
    """``NAME=VALUE`` -> ``(NAME, VALUE)``, cut at the first ``=``, blanks stripped.

    Raises :class:`AssignmentError` ``"{what} must be {form}, got {text!r}"`` when there is
    no ``=`` or the name is empty. The value text may be empty.
    """
    name, eq, value = text.partition("=")
    name = name.strip()
    if not eq or not name:
        raise AssignmentError(f"{what} must be {form}, got {text!r}")
    return name, value.strip()


def _quoted(v: str) -> bool:
    return len(v) >= 2 and v[0] == v[-1] and v[0] in "'\""


def parse_value(text: str, what: str = "the value") -> float | str:
    """A value text typed: quoted -> the text inside; ``true``/``false`` -> 1.0/0.0; a
    finite number -> float; else the (stripped) text. A non-finite number (``nan``,
    ``inf``) raises :class:`AssignmentError` ``"{what} {text!r} is not finite"``."""
    v = text.strip()
    if _quoted(v):
        return v[1:-1]
    if v.lower() in ("true", "false"):
        return 1.0 if v.lower() == "true" else 0.0
    try:
        number = float(v)
    except ValueError:
        return v
    if not math.isfinite(number):
        raise AssignmentError(f"{what} {v!r} is not finite")
    return number


def option_value(text: str, what: str = "--option"):
    """A component option given on the command line (``--option KEY=VALUE``), read as YAML
    as a scenario's ``options:`` are (``7`` an integer, ``[1, 2]`` a list, ``[[0, 1], [-2,
    -3]]`` a matrix). Text YAML cannot read is kept as text (``*/`` is an alias to YAML),
    so the component's own option check names what is wrong with it; but a broken list,
    mapping or quoted text (``[1,``) is meant as YAML: :class:`AssignmentError`
    ``"{what}: {text!r} is no YAML value (...)"``."""
    import yaml

    try:
        return yaml.safe_load(text)
    except yaml.YAMLError as exc:
        if text.lstrip()[:1] in ("[", "{", "'", '"'):
            problem = str(exc).splitlines()[0]
            raise AssignmentError(f"{what}: {text!r} is no YAML value ({problem})") from None
        return text


def option_assignments(items: Iterable[str] | None) -> dict:
    """``--option KEY=VALUE`` items as ``{KEY: option_value(VALUE)}`` (a later key wins)."""
    out = {}
    for item in items or ():
        key, text = split_assignment(item, "--option", "KEY=VALUE")
        out[key] = option_value(text, f"--option {key}")
    return out


def parse_number(text: str, what: str = "the value") -> float:
    """A finite float, or :class:`AssignmentError` ``"{what} must be a number, got
    {text!r}"`` (``"{what} must be finite, got ..."`` for nan and inf)."""
    try:
        number = float(text)
    except ValueError:
        raise AssignmentError(f"{what} must be a number, got {text!r}") from None
    if not math.isfinite(number):
        raise AssignmentError(f"{what} must be finite, got {text!r}")
    return number


def parse_assignments(items: Iterable[str] | None, what: str,
                      value: Callable[[str, str], T] = parse_number) -> dict[str, T]:
    """``{NAME: value(VALUE, f"{what} {NAME}")}`` of ``NAME=VALUE`` items (a later one for
    the same name wins); ``value`` defaults to :func:`parse_number`."""
    out: dict[str, T] = {}
    for item in items or ():
        name, text = split_assignment(item, what)
        out[name] = value(text, f"{what} {name}")
    return out
