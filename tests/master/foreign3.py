"""Hand-written FMI 3.0 Co-Simulation test FMUs, built for the tests that need them
(importable as ``foreign3`` from tests in this folder): ``stack`` (foreign_fmu3/: Float64
arrays, Int32, Boolean) and ``mix`` (foreign_fmu3_mix/: a Float64 input array, a step
that fails above a limit, a Get that refuses an infinity)."""

from __future__ import annotations

import subprocess
import zipfile
from pathlib import Path

__all__ = ["FOLDERS", "build_fmu3"]

HERE = Path(__file__).resolve().parent
#: name -> the folder holding NAME.c and modelDescription.xml
FOLDERS = {"stack": HERE / "foreign_fmu3", "mix": HERE / "foreign_fmu3_mix"}


def build_fmu3(name: str, out_dir) -> Path:
    """FOLDERS[name]/NAME.c compiled and zipped with its modelDescription.xml into
    out_dir/NAME.fmu."""
    import fmpy

    from cosim.build.binaries import binary_path
    from cosim.toolchain import find_c_compiler

    folder, out_dir = FOLDERS[name], Path(out_dir)
    so = out_dir / f"{name}.so"
    subprocess.run([find_c_compiler(), "-std=c99", "-O2", "-fPIC", "-ffp-contract=off", "-shared",
                    f"-I{Path(fmpy.__file__).parent / 'c-code'}", str(folder / f"{name}.c"),
                    "-o", str(so), "-lm"], check=True)
    path = out_dir / f"{name}.fmu"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("modelDescription.xml", (folder / "modelDescription.xml").read_text())
        z.writestr(binary_path(name, fmi_version="3.0"), so.read_bytes())
    so.unlink()
    return path
