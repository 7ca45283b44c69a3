"""win64 binaries: the same C cross-compiled with MinGW-w64 into the same FMU.

* the DLL exports the FMI 2.0 functions and nothing else, and imports only the C
  runtime (msvcrt.dll) and KERNEL32.dll (the MinGW start-up code; every Windows DLL
  does), read with the MinGW objdump;
* modelDescription.xml (and so the token) is the same with or without the win64 binary;
* a host written once in C (fmi2_plan_host.c) built natively and with MinGW, the latter
  run under wine, steps the plant and the cmac_sd controller with the same inputs; the
  outputs agree to rounding (the two C libraries' sin/cos/atan2 may differ in the last
  bit; measured: see the assertion).

Skips without x86_64-w64-mingw32-gcc (Debian: gcc-mingw-w64-x86-64) or without wine
(Debian: wine64), saying which (allowed in CI: tests/ci_skips.py). Wine that is installed
but cannot run a trivial win64 program here (no usable prefix, no display server it
insists on...) skips with wine's last line, and fails in CI; once that probe has run, any
failure of our host or DLL under wine, with or without output, is a failure.
"""

from __future__ import annotations

import os
import re
import shutil
import struct
import subprocess
import zipfile
from pathlib import Path

import fmpy
import pytest

from cosim.build.binaries import CROSS_COMPILERS
from cosim.toolchain import find_c_compiler, find_compiler

pytestmark = pytest.mark.needs_cc

HERE = Path(__file__).resolve().parent
FMI_HEADERS = Path(fmpy.__file__).parent / "c-code"
STEPS, H = 400, 1e-3


def mingw() -> str:
    cc = find_compiler("win64")
    if cc is None:
        pytest.skip(f"no MinGW-w64 compiler ({CROSS_COMPILERS['win64'][1]}; Debian package "
                    "gcc-mingw-w64-x86-64)")
    return cc


def wine() -> str:
    for candidate in (shutil.which("wine64"), shutil.which("wine"), "/usr/lib/wine/wine64"):
        if candidate and Path(candidate).is_file():
            return candidate
    pytest.skip("no wine (Debian package wine64)")


@pytest.fixture(scope="module")
def wine_env(tmp_path_factory) -> tuple[str, dict]:
    """(wine, environment with a fresh prefix) once wine has run a trivial win64 program:
    this separates "wine cannot start here" (a skip) from "our DLL failed" (a failure)."""
    cc_win, wine_exe = mingw(), wine()
    tmp = tmp_path_factory.mktemp("wine")
    env = dict(os.environ, WINEPREFIX=str(tmp / "wineprefix"), WINEDEBUG="-all",
               WINEDLLOVERRIDES="mscoree,mshtml=")  # no Mono/Gecko prompts in a fresh prefix
    (tmp / "probe.c").write_text('#include <stdio.h>\nint main(void) { puts("wine runs"); return 0; }\n')
    subprocess.run([cc_win, str(tmp / "probe.c"), "-o", str(tmp / "probe.exe")], check=True)
    try:
        proc = subprocess.run([wine_exe, str(tmp / "probe.exe")], capture_output=True, text=True,
                              env=env, timeout=300)
    except subprocess.TimeoutExpired:
        pytest.skip("wine cannot start here: a trivial win64 program did not finish in 300 s")
    if proc.returncode != 0 or proc.stdout.strip() != "wine runs":
        last = (proc.stderr.strip().splitlines() or ["no output"])[-1]
        pytest.skip(f"wine cannot start here: a trivial win64 program exited {proc.returncode}: {last}")
    return wine_exe, env


def run_on_wine(wine_env: tuple[str, dict], args: list[str]) -> str:
    """stdout of ``args`` run under wine; wine is known to run here (``wine_env``), so a
    non-zero exit, even without output (a crash, a DLL that does not load), fails."""
    wine_exe, env = wine_env
    proc = subprocess.run([wine_exe, *args], capture_output=True, text=True, env=env, timeout=300)
    if proc.returncode != 0:
        last = (proc.stderr.strip().splitlines() or ["no output"])[-1]
        pytest.fail(f"{Path(args[0]).name} failed under wine (exit {proc.returncode}; wine itself runs "
                    f"here): {last}")
    return proc.stdout


@pytest.fixture(scope="module")
def hosts(tmp_path_factory) -> tuple[Path, Path]:
    """fmi2_plan_host.c built natively and with MinGW-w64: (host, host.exe)."""
    cc_win, cc = mingw(), find_c_compiler()
    tmp = tmp_path_factory.mktemp("hosts")
    src = HERE / "fmi2_plan_host.c"
    native, windows = tmp / "host", tmp / "host.exe"
    flags = ["-std=c99", "-O2", "-ffp-contract=off", "-Wall", "-Wextra", "-Werror",
             f"-I{FMI_HEADERS}"]
    subprocess.run([cc, *flags, str(src), "-o", str(native), "-ldl"], check=True)
    subprocess.run([cc_win, *flags, str(src), "-o", str(windows)], check=True)
    return native, windows


def _wine_path(path: Path) -> str:
    return "Z:" + str(path).replace("/", "\\")


def fmi_functions() -> set[str]:
    """The 44 functions fmi2Functions.h declares with FMI2_Export."""
    text = (FMI_HEADERS / "fmi2Functions.h").read_text()
    return set(re.findall(r"FMI2_Export\s+\w+TYPE\s+(\w+);", text))


def pe_exports_and_imports(objdump: str, dll: Path) -> tuple[set[str], set[str]]:
    text = subprocess.run([objdump, "-p", str(dll)], capture_output=True, text=True,
                          check=True).stdout
    table = text.split("[Ordinal/Name Pointer] Table", 1)[1].split("\n\n", 1)[0]
    exports = set(re.findall(r"\]\s+(\S+)", table))
    imports = set(re.findall(r"DLL Name:\s+(\S+)", text))
    return exports, imports


@pytest.fixture(scope="module")
def both(tmp_path_factory):
    """plant and cmac_sd FMUs with linux64 and win64 binaries, extracted."""
    mingw()
    from cosim.components import load
    from cosim.build import build_fmu

    out = tmp_path_factory.mktemp("win64")
    fmus = {}
    for name in ("fivebar", "cmac_sd"):
        path = build_fmu(load(name), out, platforms=("linux64", "win64"))
        folder = out / f"{name}_x"
        with zipfile.ZipFile(path) as zf:
            zf.extractall(folder)
        fmus[name] = (path, folder)
    return fmus


def test_dll_exports_only_the_fmi_functions_and_imports_only_the_c_runtime(both):
    objdump = str(Path(mingw()).with_name("x86_64-w64-mingw32-objdump"))
    if not Path(objdump).is_file():
        pytest.skip("x86_64-w64-mingw32-objdump missing (Debian: binutils-mingw-w64-x86-64)")
    expected = fmi_functions()
    assert len(expected) == 44
    for name, (_, folder) in both.items():
        exports, imports = pe_exports_and_imports(objdump, folder / "binaries/win64" / f"{name}.dll")
        assert exports == expected, (name, exports ^ expected)
        assert imports == {"KERNEL32.dll", "msvcrt.dll"}, (name, imports)


def test_model_description_is_the_same_with_or_without_win64(both, tmp_path):
    from cosim.components import load
    from cosim.build import build_fmu

    linux_only = build_fmu(load("cmac_sd"), tmp_path)
    with zipfile.ZipFile(linux_only) as a, zipfile.ZipFile(both["cmac_sd"][0]) as b:
        assert a.read("modelDescription.xml") == b.read("modelDescription.xml")
        assert "binaries/win64/cmac_sd.dll" not in a.namelist()
        assert a.read("binaries/linux64/cmac_sd.so") == b.read("binaries/linux64/cmac_sd.so")
    # asking for win64 again reuses the FMU (same token, both binaries present)
    stamp = both["cmac_sd"][0].stat().st_mtime_ns
    build_fmu(load("cmac_sd"), both["cmac_sd"][0].parent, platforms=("linux64", "win64"))
    assert both["cmac_sd"][0].stat().st_mtime_ns == stamp


def _bits(x: float) -> str:
    return struct.pack(">d", x).hex()


def _plan(name: str, folder: Path) -> list[str]:
    """Host arguments after H: parameters, ramped inputs, outputs (by name -> vr)."""
    md = fmpy.read_model_description(str(folder))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    if name == "fivebar":
        params = {"q1_0": 1.75, "dq1_0": 0.1}
        inputs = {"tau1": (0.02, 1e-5), "tau2": (-0.01, -2e-6), "tau_d1": (0.0, 0.0),
                  "tau_d2": (0.003, 0.0)}
        outputs = ["q1", "q2", "dq1", "dq2", "x", "y"]
    else:
        params = {"lambda": 150.0}
        inputs = {"q1": (1.80, 1e-4), "q2": (1.35, -1e-4), "dq1": (0.0, 2e-4),
                  "dq2": (0.0, -1e-4), "q1_ref": (1.81, 0.0), "q2_ref": (1.34, 1e-5),
                  "dq1_ref": (0.1, 0.0), "dq2_ref": (-0.1, 0.0), "ddq1_ref": (0.5, -1e-3),
                  "ddq2_ref": (0.2, 0.0)}
        outputs = ["tau1", "tau2", "ds1", "ds2"]
    args = [f"p:{vr[n]}:{_bits(v)}" for n, v in params.items()]
    args += [f"i:{vr[n]}:{_bits(b)}:{_bits(s)}" for n, (b, s) in inputs.items()]
    args += [f"o:{vr[n]}" for n in outputs]
    return [md.guid, str(STEPS), _bits(H), *args]


def _values(stdout: str) -> list[list[float]]:
    return [[struct.unpack(">d", bytes.fromhex(w))[0] for w in line.split()]
            for line in stdout.splitlines()]


def test_wine_runs_the_win64_binaries_like_linux64(both, hosts, wine_env):
    native, windows = hosts
    worst = {}
    for name, (_, folder) in both.items():
        plan = _plan(name, folder)
        so = folder / "binaries/linux64" / f"{name}.so"
        dll = folder / "binaries/win64" / f"{name}.dll"
        linux = subprocess.run([str(native), str(so), *plan], capture_output=True, text=True)
        assert linux.returncode == 0, linux.stderr
        win = run_on_wine(wine_env, [str(windows), _wine_path(dll), *plan])
        a, b = _values(linux.stdout), _values(win)
        assert len(a) == len(b) == STEPS
        worst[name] = max(abs(x - y) for ra, rb in zip(a, b) for x, y in zip(ra, rb))
        moved = max(abs(x - y) for x, y in zip(a[0], a[-1]))
        assert moved > 1e-3, (name, moved)  # not a trivial run
    print(f"wine win64 vs linux64, max |difference| over {STEPS} steps: {worst}")
    # Equal to rounding: the same C and flags; only the C libraries' math functions differ.
    assert worst["fivebar"] <= 1e-12 and worst["cmac_sd"] <= 1e-12, worst


BAD_DLLS = {  # what used to read as "wine could not run the host": exit code, no output
    "crashes": "#include <windows.h>\nBOOL WINAPI DllMain(HINSTANCE h, DWORD why, LPVOID r) {\n"
               "    (void)h; (void)r;\n    if (why == DLL_PROCESS_ATTACH) *(volatile int *)0 = 1;\n"
               "    return TRUE;\n}\n",
    "exports_nothing": "int cosim_not_fmi(void) { return 0; }\n",
}


@pytest.mark.parametrize("kind", sorted(BAD_DLLS))
def test_a_win64_dll_that_fails_under_wine_is_a_failure_not_a_skip(hosts, wine_env, tmp_path, kind):
    (tmp_path / "bad.c").write_text(BAD_DLLS[kind])
    dll = tmp_path / "bad.dll"
    subprocess.run([mingw(), "-shared", str(tmp_path / "bad.c"), "-o", str(dll)], check=True)
    # the host exits 2 without output when the DLL does not load or lacks a function:
    # what the test used to report as "wine could not run the host" and skip
    with pytest.raises(pytest.fail.Exception, match=r"^host\.exe failed under wine \(exit 2; wine itself "
                                                    r"runs here\): no output$"):
        run_on_wine(wine_env, [str(hosts[1]), _wine_path(dll), "guid", str(STEPS), _bits(H)])
