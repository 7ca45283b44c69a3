"""The co-simulation master: three layers, each talking to the one below through a contract.

The contract (this package's modules):

* :mod:`cosim.master.unit`: :class:`Unit` / :class:`Port`, what every kind of unit
  implements, the value rules (types, connections, start values) and the errors a run
  reports;
* :mod:`cosim.master.schedule`: connection graph, Gauss-Seidel order, algebraic loops,
  as plain arrays;
* :mod:`cosim.master.experiment`: start time, step, whole number of steps, the
  communication points;
* :mod:`cosim.master.recording`: what a run returns.

The units (:mod:`cosim.master.units`): a CasADi component in this process, an FMI 2.0 or
3.0 FMU (archive checked and parsed once, then instances), an FMU in a child process.

The engines (:mod:`cosim.master.engines`): the python loop, the C loop over FMUs, the
fused CasADi rollout, and their compile cache, chosen through one registry.
"""

from cosim.master.engines.python import simulate
from cosim.master.experiment import Experiment, ExperimentError
from cosim.master.recording import Recording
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
from cosim.master.units.fmi.fmi2 import FmuLoadError, FmuUnit
from cosim.master.units.inprocess import InProcessUnit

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
