"""The co-simulation master: one unit interface, two backends, a schedule, a loop.

* :mod:`cosim.master.unit`: :class:`Unit` / :class:`Port`, the interface both backends
  implement, and the errors a run reports.
* :mod:`cosim.master.inprocess`: a project Component evaluated in this process.
* :mod:`cosim.master.fmu`: any FMI 2.0 co-simulation FMU given by path (fmpy), ours or
  anyone's: Real, Integer and Boolean variables, each through its own fmi2Get/Set.
* :mod:`cosim.master.fmu_log`: FMU log messages filed under the unit that logged them.
* :mod:`cosim.master.schedule`: connection graph, Gauss-Seidel order, algebraic loops,
  as plain arrays.
* :mod:`cosim.master.stepping`: initialisation and the fixed-step loop.
"""

from cosim.master.fmu import FmuLoadError, FmuUnit
from cosim.master.inprocess import InProcessUnit
from cosim.master.schedule import (
    ALGORITHMS,
    AlgebraicLoopError,
    Endpoint,
    Link,
    Schedule,
    ScheduleError,
    UnitInterface,
    build_schedule,
)
from cosim.master.stepping import Experiment, ExperimentError, Recording, simulate
from cosim.master.unit import (
    FMI_STATUS,
    Port,
    StepError,
    Unit,
    UnitError,
    UnitVariable,
    connection_problem,
    status_name,
    value_family,
    value_problem,
)

__all__ = [
    "ALGORITHMS",
    "AlgebraicLoopError",
    "Endpoint",
    "Experiment",
    "ExperimentError",
    "FMI_STATUS",
    "FmuLoadError",
    "FmuUnit",
    "InProcessUnit",
    "Link",
    "Port",
    "Recording",
    "Schedule",
    "ScheduleError",
    "StepError",
    "Unit",
    "UnitError",
    "UnitInterface",
    "UnitVariable",
    "build_schedule",
    "connection_problem",
    "simulate",
    "status_name",
    "value_family",
    "value_problem",
]
