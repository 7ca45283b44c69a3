"""The call fuzzer mirrored for the FMI 3.0 entry points (fmi3_fuzz.c): seeded random
sequences of every fmi3 function with valid and invalid arguments against the FMI 3.0
plant and a CMAC controller (arrays). Each FMU is rebuilt from its own sources/ with
AddressSanitizer (incl. LeakSanitizer) + UndefinedBehaviorSanitizer where available,
else the shipped binary runs under valgrind. No crash, no sanitizer report, every
fmi3Error with a logged message, nothing but fmi3OK/fmi3Error."""

import os
import re
import shutil
import subprocess
from pathlib import Path

import fmpy
import pytest
from fmpy import extract, read_model_description

from cosim.components import load
from cosim.build import build_fmu
from cosim.build.variables import fmi3_table, variable_table
from test_fuzz import SANITIZE, SANITIZER_ENV, VALGRIND, _cc, _sanitizers_work

pytestmark = pytest.mark.needs_cc

HERE = Path(__file__).resolve().parent
HEADERS = Path(fmpy.__file__).parent / "c-code"


@pytest.fixture(scope="module")
def harness(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("fuzz3")
    have_san = _sanitizers_work(tmp)
    if not have_san and shutil.which("valgrind") is None:
        pytest.skip("neither sanitizers nor valgrind available")
    common = ["-Wall", "-Wextra", "-Werror", f"-I{HEADERS}", str(HERE / "fmi3_fuzz.c"), "-ldl", "-lm"]
    if have_san:
        _cc([*SANITIZE, *common, "-o", "fuzz3"], tmp)
    else:
        _cc(["-O1", "-g", *common, "-o", "fuzz3"], tmp)
    return {"dir": tmp, "sanitize": have_san, "exe": tmp / "fuzz3"}


def _run(harness, name, seeds, calls):
    c = load(name)
    fmu = build_fmu(c, harness["dir"] / "fmus", fmi_version="3.0")
    folder = Path(extract(str(fmu), str(harness["dir"] / name)))
    token = read_model_description(str(folder)).instantiationToken
    counts = ",".join(str(v.count) for v in fmi3_table(variable_table(c)).variables)
    if harness["sanitize"]:
        lib = folder / f"{name}_sanitized.so"
        sources = sorted(str(p) for p in (folder / "sources").glob("*.c"))
        _cc(["-shared", "-fPIC", *SANITIZE, f"-I{folder / 'sources'}", *sources, "-o", str(lib),
             "-lm"], folder)
        runner, env = [str(harness["exe"])], SANITIZER_ENV
    else:
        lib = folder / "binaries" / "x86_64-linux" / f"{name}.so"
        runner, env = [*VALGRIND, str(harness["exe"])], {}
    totals: dict[str, tuple[int, int]] = {}
    done_all = 0
    for seed in seeds:
        proc = subprocess.run([*runner, str(lib), token, str(seed), str(calls), counts,
                               str(c.nx if c.is_continuous else 0), "20"],
                              capture_output=True, text=True, env={**os.environ, **env}, timeout=120)
        assert proc.returncode == 0, (proc.returncode, proc.stderr[-4000:])
        assert "runtime error" not in proc.stderr and "Sanitizer" not in proc.stderr, proc.stderr
        head = re.match(r"calls (\d+) ok (\d+) error (\d+) messages (\d+) failures (\d+)", proc.stdout)
        assert head, proc.stdout[:500]
        done, ok, error, _, failures = map(int, head.groups())
        assert failures == 0 and done == calls, (done, failures)
        done_all += done
        for m in re.findall(r"^fn (\w+) ok (\d+) error (\d+)$", proc.stdout, re.M):
            a, b = totals.get(m[0], (0, 0))
            totals[m[0]] = (a + int(m[1]), b + int(m[2]))
    return done_all, totals


def test_fuzz_fmi3_plant(harness):
    calls = 60_000 if harness["sanitize"] else 8_000
    done, totals = _run(harness, "fivebar", (1, 2), calls)
    print(f"\nfmi3 fuzz fivebar ({'ASan+UBSan' if harness['sanitize'] else 'valgrind'}): {done} calls, "
          f"{sum(k for k, _ in totals.values())} ok, {sum(e for _, e in totals.values())} error")
    never = [fn for fn, (k, e) in totals.items() if k + e == 0
             and fn not in ("fmi3FreeInstance", "fmi3GetVersion")]
    assert not never, never
    for fn in ("fmi3DoStep", "fmi3ExitInitializationMode", "fmi3DeserializeFMUState",
               "fmi3SetFMUState", "fmi3GetDirectionalDerivative", "fmi3GetAdjointDerivative",
               "fmi3CompletedIntegratorStep", "fmi3GetContinuousStateDerivatives",
               "fmi3InstantiateCoSimulation", "fmi3GetFloat64", "fmi3SetFloat64"):
        assert totals[fn][0] > 0 and totals[fn][1] > 0, (fn, totals[fn])


def test_fuzz_fmi3_cmac_arrays(harness):
    calls = 30_000 if harness["sanitize"] else 5_000
    done, totals = _run(harness, "cmac_sd", (3,), calls)
    print(f"\nfmi3 fuzz cmac_sd: {done} calls")
    assert totals["fmi3DoStep"][0] > 0 and totals["fmi3GetFloat64"][0] > 0
    assert totals["fmi3GetAdjointDerivative"][0] > 0
