"""What differs between FMI 2.0 and FMI 3.0 as data: status names, the type table, the
function names and where the library lives in the archive.

One :class:`FmiVersion` per version (:data:`FMI2`, :data:`FMI3`, by fmiVersion in
:data:`VERSIONS`). The archive (:mod:`.archive`) reads variables through the type table;
the instance (:mod:`.instance`) builds its exchanges from it. The calls whose signatures
differ (instantiate, initialise, doStep) are code, in :mod:`.fmi2` and :mod:`.fmi3`.

The type table maps each FMI type the master exchanges through its float64 slots to the
:class:`~cosim.master.unit.UnitVariable` type the connection and value rules use
(``Real``, ``Integer``, ``Enumeration``, ``Boolean``), the suffix of its Get/Set functions,
and the C and numpy types of its values. A variable of a type outside the table keeps
its FMI type name and is not exchanged (FMI 2.0 String travels as text, see
:class:`~cosim.master.unit.TextPort`).
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass
from typing import Mapping

import numpy as np

from cosim.build.binaries import binary_path
from cosim.master.unit import FMI_STATUS

__all__ = ["FmiType", "FmiVersion", "FMI2", "FMI3", "VERSIONS", "FMI3_STATUS"]

FMI3_STATUS: tuple[str, ...] = ("fmi3OK", "fmi3Warning", "fmi3Discard", "fmi3Error", "fmi3Fatal")


@dataclass(frozen=True)
class FmiType:
    """How values of one FMI type are exchanged: as ``unit_type`` variables, through
    ``fmiXGet<function>``/``fmiXSet<function>`` with C values of ``ctype`` (numpy ``dtype``)."""

    unit_type: str
    function: str
    ctype: type
    dtype: type


@dataclass(frozen=True)
class FmiVersion:
    """The data of one FMI version. ``counted``: Get/Set take the number of values after
    the buffer (FMI 3.0, whose variables may be arrays)."""

    version: str
    prefix: str
    statuses: tuple[str, ...]
    types: Mapping[str, FmiType]
    counted: bool

    def status(self, code: int) -> str:
        """The status name of ``code`` (``"status 7"`` outside the version's codes)."""
        return self.statuses[code] if 0 <= code < len(self.statuses) else f"status {code}"

    def function(self, direction: str, fmi_type: str) -> str:
        """The Get or Set (``direction``) function of ``fmi_type``: ``fmi3SetFloat64``."""
        return f"{self.prefix}{direction}{self.types[fmi_type].function}"

    def library(self, model_identifier: str) -> str:
        """The archive path of this platform's library of ``model_identifier``."""
        return binary_path(model_identifier, fmi_version=self.version)

    def unit_type(self, fmi_type: str) -> str:
        """The :class:`~cosim.master.unit.UnitVariable` type of an ``fmi_type`` variable."""
        t = self.types.get(fmi_type)
        return t.unit_type if t is not None else fmi_type


FMI2 = FmiVersion("2.0", "fmi2", FMI_STATUS, {
    "Real": FmiType("Real", "Real", ctypes.c_double, np.float64),
    "Integer": FmiType("Integer", "Integer", ctypes.c_int, np.int32),
    "Enumeration": FmiType("Enumeration", "Integer", ctypes.c_int, np.int32),
    "Boolean": FmiType("Boolean", "Boolean", ctypes.c_int, np.int32),  # fmi2Boolean is an int
}, counted=False)

FMI3 = FmiVersion("3.0", "fmi3", FMI3_STATUS, {
    "Float64": FmiType("Real", "Float64", ctypes.c_double, np.float64),
    "Int32": FmiType("Integer", "Int32", ctypes.c_int32, np.int32),
    "Boolean": FmiType("Boolean", "Boolean", ctypes.c_bool, np.bool_),
    "Enumeration": FmiType("Enumeration", "Int64", ctypes.c_int64, np.int64),
}, counted=True)

#: fmiVersion attribute -> the version's data
VERSIONS: dict[str, FmiVersion] = {"2.0": FMI2, "3.0": FMI3}
