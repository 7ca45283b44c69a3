"""Package list for the source roots mapped in pyproject.toml (src, components, analysis),
plus the data-only package cosim.build.wrapper_sources = fmus/ (the generic FMI wrapper's C
sources, compiled into every FMU; fmus/ stays their single source of truth)."""

from setuptools import find_namespace_packages, setup


def _under(root: str, prefix: str) -> list[str]:
    found = find_namespace_packages(root, exclude=["*__pycache__*"])
    return [prefix] + [f"{prefix}.{name}" for name in found]


setup(
    packages=find_namespace_packages("src", include=["cosim*"])
    + _under("components", "cosim.components")
    + _under("analysis", "cosim.analysis")
    + ["cosim.build.wrapper_sources"],
    package_data={"cosim.components": ["*/*.md"], "cosim.build.wrapper_sources": ["*.c", "*.h"],
                  "cosim.master.engines": ["c_loop.c"]},
)
