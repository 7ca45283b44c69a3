"""FMUs given by path: FMI 2.0 (:mod:`.fmi2`) and FMI 3.0 (:mod:`.fmi3`) Co-Simulation
units, and the FMUs' log messages (:mod:`.log`). :func:`open_fmu` is the one door: the
archive's FMI version picks the unit class."""

from __future__ import annotations

from pathlib import Path

from cosim.master.unit import Unit

__all__ = ["open_fmu"]


def open_fmu(path: str | Path, name: str) -> Unit:
    """The FMU at ``path`` as a unit called ``name`` (FMI 2.0 or 3.0 by its
    modelDescription.xml); raises :class:`~cosim.master.units.fmi.fmi2.FmuLoadError`."""
    from cosim.master.units.fmi.fmi3 import Fmu3Unit, fmi_version_of
    from cosim.master.units.fmi.fmi2 import FmuUnit

    if fmi_version_of(path) == "3.0":
        return Fmu3Unit(path, name)
    return FmuUnit(path, name)
