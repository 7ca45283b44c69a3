"""Keyword options of a component, parsed into its frozen options dataclass.

Every ``component(**options)`` of the project calls :func:`parse_options`: unknown keys
raise naming the component and the known keys; a field annotated ``int`` must be an
integer >= 1 and one annotated ``float`` a finite number > 0 (the structural options are
counts and step bounds). Checks specific to one class live in its ``__post_init__``,
which runs first.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from typing import Any, TypeVar

from cosim.errors import CosimError

__all__ = ["OptionsError", "parse_options"]

T = TypeVar("T")


class OptionsError(CosimError, ValueError):
    """An unknown or invalid option of a component (the message names the component)."""


def parse_options(
    cls: type[T], component_name: str, options: Mapping[str, Any], *, error: type[OptionsError] = OptionsError
) -> T:
    """``cls(**options)`` for the frozen dataclass ``cls`` of component ``component_name``.

    Raises ``error`` (a subclass of :class:`OptionsError`, so a component can keep its own
    error class) for unknown keys and for int/float fields that are not positive."""
    if not (isinstance(error, type) and issubclass(error, OptionsError)):
        raise TypeError(f"error must be a subclass of OptionsError, got {error!r}")
    fields = dataclasses.fields(cls)
    known = sorted(f.name for f in fields)
    unknown = sorted(set(options) - set(known))
    if unknown:
        listing = f"known: {', '.join(known)}" if known else "it has none"
        raise error(f"component {component_name!r}: unknown option(s) {', '.join(unknown)}; {listing}")
    opts = cls(**options)
    for f in fields:
        v = getattr(opts, f.name)
        if f.type in ("int", int) and (not isinstance(v, int) or isinstance(v, bool) or v < 1):
            raise error(f"component {component_name!r}: option {f.name} must be a positive integer, got {v!r}")
        if f.type in ("float", float) and not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise error(f"component {component_name!r}: option {f.name} must be a positive number, got {v!r}")
    return opts
