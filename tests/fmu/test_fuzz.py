"""Fuzz-like C host (fmi2_fuzz.c): seeded random sequences of fmi2 calls with valid and
invalid arguments against the plant FMU and the edge-case toys. The FMU is rebuilt from
its own sources/ with AddressSanitizer + UndefinedBehaviorSanitizer (where available,
else the harness runs under valgrind); the shipped binary itself runs under valgrind.
No crash, no sanitizer report, every fmi2Error with a logged message, no leaked block."""

import re
import shutil
import subprocess
from pathlib import Path

import fmpy
import pytest
from fmpy import extract, read_model_description

from cosim.build import build_fmu

from fmu_toys import EDGE_CASES, edge_case

pytestmark = pytest.mark.needs_cc

HERE = Path(__file__).resolve().parent
HEADERS = Path(fmpy.__file__).parent / "c-code"
SANITIZE = ["-fsanitize=address,undefined,float-cast-overflow", "-fno-sanitize-recover=all",
            "-fno-omit-frame-pointer", "-g", "-O1"]
SANITIZER_ENV = {"ASAN_OPTIONS": "detect_leaks=1:abort_on_error=0:exitcode=86",
                 "UBSAN_OPTIONS": "print_stacktrace=1:halt_on_error=1:exitcode=87"}
VALGRIND = ["valgrind", "-q", "--error-exitcode=99", "--leak-check=full",
            "--errors-for-leak-kinds=definite,indirect"]


def _cc(args, cwd):
    proc = subprocess.run(["cc", "-std=c99", *args], cwd=cwd, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    return proc


def _sanitizers_work(tmp: Path) -> bool:
    (tmp / "probe.c").write_text("int main(void) { return 0; }\n")
    proc = subprocess.run(["cc", *SANITIZE, "probe.c", "-o", "probe"], cwd=tmp,
                          capture_output=True)
    return proc.returncode == 0 and subprocess.run([str(tmp / "probe")]).returncode == 0


@pytest.fixture(scope="module")
def tools(tmp_path_factory):
    """(sanitizer flags or None, harness runner prefix) and the two harness builds."""
    tmp = tmp_path_factory.mktemp("fuzz")
    have_san = _sanitizers_work(tmp)
    if not have_san and shutil.which("valgrind") is None:
        pytest.skip("neither sanitizers nor valgrind available")
    src = str(HERE / "fmi2_fuzz.c")
    common = ["-Wall", "-Wextra", "-Werror", f"-I{HEADERS}", src, "-ldl", "-lm"]
    _cc(["-O1", "-g", *common, "-o", "fuzz_plain"], tmp)
    if have_san:
        _cc([*SANITIZE, *common, "-o", "fuzz_san"], tmp)
    return {"dir": tmp, "sanitize": have_san,
            "plain": tmp / "fuzz_plain", "san": tmp / "fuzz_san"}


def _unpack(fmu: Path, tmp: Path):
    folder = Path(extract(str(fmu), str(tmp / fmu.stem)))
    md = read_model_description(str(folder))
    nx = len(md.derivatives)
    return folder, md.guid, len(md.modelVariables), nx


def _instrumented(tools, fmu: Path) -> tuple[Path, list[str], dict, str, int, int]:
    """(library, runner prefix, env, guid, number of variables, nx): the FMU rebuilt from
    its sources with sanitizers, or its shipped binary under valgrind."""
    folder, guid, nvars, nx = _unpack(fmu, tools["dir"])
    if not tools["sanitize"]:
        lib = folder / "binaries" / fmpy.platform / f"{fmu.stem}.so"
        return lib, [*VALGRIND, str(tools["plain"])], {}, guid, nvars, nx
    sources = sorted(str(p) for p in (folder / "sources").glob("*.c"))
    lib = folder / f"{fmu.stem}_sanitized.so"
    _cc(["-shared", "-fPIC", *SANITIZE, f"-I{folder / 'sources'}", *sources, "-o", str(lib),
         "-lm"], folder)
    return lib, [str(tools["san"])], SANITIZER_ENV, guid, nvars, nx


def _fuzz(runner, env, lib, guid, nvars, nx, seed, calls, seconds=20):
    import os

    proc = subprocess.run([*runner, str(lib), guid, str(seed), str(calls), str(nvars),
                           str(nx), str(seconds)], capture_output=True, text=True,
                          env={**os.environ, **env}, timeout=120)
    assert proc.returncode == 0, (proc.returncode, proc.stderr[-4000:])
    assert "runtime error" not in proc.stderr and "Sanitizer" not in proc.stderr, proc.stderr
    head = re.match(r"calls (\d+) ok (\d+) error (\d+) leaked (\d+) messages (\d+) "
                    r"failures (\d+)", proc.stdout)
    assert head, proc.stdout[:500]
    done, ok, error, leaked, _, failures = map(int, head.groups())
    per_fn = {m[0]: (int(m[1]), int(m[2]))
              for m in re.findall(r"^fn (\w+) ok (\d+) error (\d+)$", proc.stdout, re.M)}
    assert failures == 0 and leaked == 0
    assert done == calls, f"only {done} of {calls} calls within {seconds} s"
    return ok, error, per_fn


def test_fuzz_plant(tools, fivebar_fmu):
    lib, runner, env, guid, nvars, nx = _instrumented(tools, fivebar_fmu)
    calls = 100_000 if tools["sanitize"] else 10_000
    totals = {}
    for seed in (1, 2, 3):
        ok, error, per_fn = _fuzz(runner, env, lib, guid, nvars, nx, seed, calls)
        for fn, (k, e) in per_fn.items():
            a, b = totals.get(fn, (0, 0))
            totals[fn] = (a + k, b + e)
    assert len(totals) == 42  # every function with an instance argument, and Instantiate
    never = [fn for fn, (k, e) in totals.items() if k + e == 0 and fn != "fmi2FreeInstance"]
    assert not never, never
    # the sequences got far: stepping, Model Exchange and states work as well as fail
    for fn in ("fmi2DoStep", "fmi2ExitInitializationMode", "fmi2DeSerializeFMUstate",
               "fmi2SetFMUstate", "fmi2GetDirectionalDerivative", "fmi2CompletedIntegratorStep",
               "fmi2GetDerivatives", "fmi2Instantiate", "fmi2GetReal", "fmi2SetReal"):
        assert totals[fn][0] > 0 and totals[fn][1] > 0, (fn, totals[fn])


def test_fuzz_shipped_plant_binary_under_valgrind(tools, fivebar_fmu):
    if shutil.which("valgrind") is None:
        pytest.skip("valgrind not available")
    folder, guid, nvars, nx = _unpack(fivebar_fmu, tools["dir"] / "shipped")
    lib = folder / "binaries" / fmpy.platform / "fivebar.so"
    ok, error, _ = _fuzz([*VALGRIND, str(tools["plain"])], {}, lib, guid, nvars, nx, 7,
                         20_000)
    assert ok > 1000 and error > 1000


@pytest.mark.parametrize("name", sorted(EDGE_CASES))
def test_fuzz_edge_case_components(tools, tmp_path, name):
    fmu = build_fmu(edge_case(name, *EDGE_CASES[name]), tmp_path)
    lib, runner, env, guid, nvars, nx = _instrumented(tools, fmu)
    ok, _, per_fn = _fuzz(runner, env, lib, guid, nvars, nx, 11,
                          30_000 if tools["sanitize"] else 5_000)
    assert per_fn["fmi2DoStep"][0] > 0 and per_fn["fmi2DeSerializeFMUstate"][0] > 0
