"""Package list for the three source roots mapped in pyproject.toml (src, components, analysis)."""

from setuptools import find_namespace_packages, setup


def _under(root: str, prefix: str) -> list[str]:
    found = find_namespace_packages(root, exclude=["*__pycache__*"])
    return [prefix] + [f"{prefix}.{name}" for name in found]


setup(
    packages=find_namespace_packages("src", include=["cosim*"])
    + _under("components", "cosim.components")
    + _under("analysis", "cosim.analysis"),
    package_data={"cosim.components": ["*/*.md"]},
)
