"""The host platform name without importing fmpy: the same as fmpy's."""

import subprocess
import sys


def test_host_platform_is_fmpys():
    import fmpy

    from cosim.toolchain import HOST_PLATFORM

    assert HOST_PLATFORM == fmpy.platform


def test_the_toolchain_does_not_import_fmpy():
    code = "import sys, cosim.toolchain; print('fmpy' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
