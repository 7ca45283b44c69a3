"""Where an FMU keeps the shared library for this platform (FMI 2.0, section 2.4.2).

``binaries/<platform>/<modelIdentifier><suffix>``: fmpy's platform name (``linux64``,
``darwin64``, ``win64``...) and the suffix of this operating system's shared libraries.
One rule for building FMUs (:mod:`cosim.fmu.build`) and loading them
(:mod:`cosim.master.fmu`).
"""

from __future__ import annotations

import sys

import fmpy

__all__ = ["LIBRARY_SUFFIX", "binary_path"]

LIBRARY_SUFFIX: str = {"darwin": ".dylib", "win32": ".dll"}.get(sys.platform, ".so")


def binary_path(model_identifier: str) -> str:
    """The archive path of ``model_identifier``'s library for this platform."""
    return f"binaries/{fmpy.platform}/{model_identifier}{LIBRARY_SUFFIX}"
