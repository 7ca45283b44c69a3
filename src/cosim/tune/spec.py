"""What a scenario file says about tuning, as :mod:`cosim.tune` reads it.

The ``tune:`` section is part of the scenario format and is parsed with it
(:mod:`cosim.scenario.tune_section`, data model :class:`~cosim.scenario.schema.TuneSpec`);
parameter files, which ``cosim tune`` writes and scenarios include, are read and written
by :mod:`cosim.scenario.parameter_files`. Both are re-exported here for tuning code.
"""

from cosim.scenario.parameter_files import read_parameter_file, write_parameter_file
from cosim.scenario.tune_section import COMBINE, parse_tune

__all__ = ["COMBINE", "parse_tune", "read_parameter_file", "write_parameter_file"]
