"""The project's models, importable as ``cosim.components.<name>``.

Each model package defines ``component(**options) -> cosim.component.Component``.
``CATALOG`` names them for ``cosim build`` and scenario files; :func:`load` imports one.
"""

from __future__ import annotations

import functools
import importlib
import json

from cosim.errors import CosimError

__all__ = ["CATALOG", "load", "UnknownComponentError"]

# name -> module under cosim.components (kept in build order: plant first).
CATALOG: tuple[str, ...] = (
    "fivebar",
    "cmac_sd",
    "cmac_smc",
    "rbf",
    "pd",
    "reference",
    "disturbance",
    "srv02",
    "voltage",
    "encoder",
)


class UnknownComponentError(CosimError, KeyError):
    """A component name that is not in the catalog."""

    def __str__(self) -> str:  # KeyError would quote the whole message
        return str(self.args[0])


def load(name: str, **options):
    """The :class:`~cosim.component.Component` called ``name``, built with ``options``.

    Built once per process for each name and set of options: a Component is immutable,
    and deriving one (the plant: about 0.45 s) would otherwise be paid for every variant
    of every scenario."""
    if name not in CATALOG:
        raise UnknownComponentError(
            f"unknown component {name!r}; project components are: {', '.join(CATALOG)}"
        )
    try:
        key = json.dumps(options, sort_keys=True)
    except (TypeError, ValueError):  # options that are not plain data: build afresh
        return _build(name, options)
    return _cached(name, key)


def _build(name: str, options: dict):
    module = importlib.import_module(f"cosim.components.{name}")
    return module.component(**options)


@functools.lru_cache(maxsize=64)
def _cached(name: str, options_json: str):
    return _build(name, json.loads(options_json))
