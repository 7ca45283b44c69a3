"""FMU toolchain: a :class:`~cosim.component.Component` to a standalone FMI 2.0 or 3.0 FMU.

``build_fmu(component, out_dir) -> Path`` is the entry point; ``variable_table`` gives
the names and value references an FMU of that component will have.
"""

from cosim.build.binaries import LIBRARY_SUFFIX, binary_path
from cosim.build.builder import FmuBuildError, FmuSources, build_fmu, default_fmu_dir, generate_sources, project_root, user_cache_fmu_dir
from cosim.build.variables import FmuVariable, VariableTable, VariableTableError, variable_table

__all__ = [
    "LIBRARY_SUFFIX",
    "binary_path",
    "FmuBuildError",
    "FmuSources",
    "build_fmu",
    "default_fmu_dir",
    "generate_sources",
    "project_root",
    "user_cache_fmu_dir",
    "FmuVariable",
    "VariableTable",
    "VariableTableError",
    "variable_table",
]
