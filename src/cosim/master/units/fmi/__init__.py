"""FMUs given by path, FMI 2.0 and 3.0 Co-Simulation.

* :mod:`.archive`: the FMU file apart from its instances (:class:`~.archive.FmuArchive`:
  checked, parsed and extracted once per content; every static question);
* :mod:`.versions`: what differs between the versions as data (status names, type table);
* :mod:`.instance`: one running instance, what both versions share (:class:`~.instance.FmiUnit`);
* :mod:`.fmi2`, :mod:`.fmi3`: the per-version layers (:class:`~.fmi2.FmuUnit`,
  :class:`~.fmi3.Fmu3Unit`: instantiate, initialise, doStep);
* :mod:`.log`: the FMUs' log messages, filed under their unit.

:func:`open_fmu` is the one door: the archive's FMI version picks the unit class.
"""

from __future__ import annotations

from pathlib import Path

from cosim.master.unit import Unit

__all__ = ["open_fmu"]


def open_fmu(path: str | Path, name: str) -> Unit:
    """The FMU at ``path`` as a unit called ``name`` (FMI 2.0 or 3.0 by its
    modelDescription.xml); raises :class:`~cosim.master.units.fmi.archive.FmuLoadError`
    (``NAME: PATH: what is wrong``)."""
    from cosim.master.units.fmi.archive import FmuArchive, FmuLoadError
    from cosim.master.units.fmi.fmi2 import FmuUnit
    from cosim.master.units.fmi.fmi3 import Fmu3Unit

    try:
        version = FmuArchive.open(path).fmi_version
    except FmuLoadError as exc:
        raise FmuLoadError(f"{name}: {exc}") from None
    return Fmu3Unit(path, name) if version == "3.0" else FmuUnit(path, name)
