"""The kinds of unit, each a :class:`~cosim.master.unit.Unit`:

* :mod:`cosim.master.units.inprocess`: a project CasADi component evaluated in this process;
* :mod:`cosim.master.units.fmi`: FMI 2.0 and 3.0 Co-Simulation FMUs, ours or anyone's;
* :mod:`cosim.master.units.isolated`: an FMU run in a child process of its own.
"""
