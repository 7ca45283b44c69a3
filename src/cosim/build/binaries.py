"""Where an FMU keeps the shared library of each platform (FMI 2.0, section 2.4.2; FMI
3.0, section 2.5.1).

``binaries/<platform>/<modelIdentifier><suffix>``: the platform names of FMI 2.0 (as
fmpy spells them: ``linux64``, ``darwin64``, ``win64``...; FMI 3.0 spells them
architecture-os: ``x86_64-linux``, ``x86_64-windows``, see :data:`FMI3_PLATFORM`) and
the suffix of that
operating system's shared libraries. One rule for building FMUs
(:mod:`cosim.build.builder`) and loading them (:mod:`cosim.master.units.fmi.fmi2`).

:data:`HOST_PLATFORM` is the platform of this process; :data:`CROSS_COMPILERS` the C
compilers that build for another one from here (win64: MinGW-w64, Debian package
``gcc-mingw-w64-x86-64``).
"""

from __future__ import annotations

from cosim.toolchain import CROSS_COMPILERS, HOST_PLATFORM

__all__ = ["LIBRARY_SUFFIX", "PLATFORM_SUFFIX", "HOST_PLATFORM", "CROSS_COMPILERS",
           "FMI3_PLATFORM", "binary_path"]

# FMI 2.0 platform folder -> shared library suffix
PLATFORM_SUFFIX: dict[str, str] = {
    "linux64": ".so", "linux32": ".so", "darwin64": ".dylib", "win64": ".dll", "win32": ".dll",
}
LIBRARY_SUFFIX: str = PLATFORM_SUFFIX.get(HOST_PLATFORM, ".so")



# FMI 2.0 platform folder -> the FMI 3.0 name of the same platform
FMI3_PLATFORM: dict[str, str] = {
    "linux64": "x86_64-linux", "linux32": "x86-linux", "darwin64": "x86_64-darwin",
    "win64": "x86_64-windows", "win32": "x86-windows",
}


def binary_path(model_identifier: str, platform: str | None = None,
                fmi_version: str = "2.0") -> str:
    """The archive path of ``model_identifier``'s library for ``platform`` (an FMI 2.0
    name; default: this one) in an FMU of ``fmi_version``."""
    platform = platform or HOST_PLATFORM
    folder = FMI3_PLATFORM[platform] if fmi_version == "3.0" else platform
    return f"binaries/{folder}/{model_identifier}{PLATFORM_SUFFIX[platform]}"
