"""A C host of a few lines (dlopen, no Python in the loop) instantiates and steps the plant
FMU, survives a bad call, and prints the same numbers fmpy gets."""

import subprocess
from pathlib import Path

import fmpy
import pytest
from fmpy import extract, read_model_description, simulate_fmu

pytestmark = pytest.mark.needs_cc

HOST = r"""
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include "fmi2Functions.h"

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env; (void)name; (void)category;
    printf("log %d %s\n", (int)status, message);
}

#define LOAD(f) f##TYPE *f = (f##TYPE *)dlsym(lib, #f); if (!f) return 2

int main(int argc, char **argv) {
    void *lib = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    fmi2ValueReference tau1 = atoi(argv[3]), out[2] = {atoi(argv[4]), atoi(argv[5])};
    fmi2ValueReference bad = 100000;
    fmi2Real torque = 0.03, y[2];
    const fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    fmi2Component c;
    int k;
    if (!lib || argc != 6) return 1;
    LOAD(fmi2Instantiate); LOAD(fmi2SetupExperiment); LOAD(fmi2EnterInitializationMode);
    LOAD(fmi2ExitInitializationMode); LOAD(fmi2SetReal); LOAD(fmi2GetReal);
    LOAD(fmi2DoStep); LOAD(fmi2Terminate); LOAD(fmi2FreeInstance);
    c = fmi2Instantiate("host", fmi2CoSimulation, argv[2], "", &cb, fmi2False, fmi2False);
    if (!c) return 3;
    fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
    fmi2EnterInitializationMode(c);
    fmi2ExitInitializationMode(c);
    fmi2SetReal(c, &tau1, 1, &torque);
    for (k = 0; k < 1000; k++)
        if (fmi2DoStep(c, k * 1e-3, 1e-3, fmi2True) != fmi2OK) return 4;
    fmi2GetReal(c, out, 2, y);
    printf("values %.17g %.17g\n", y[0], y[1]);
    printf("bad %d\n", (int)fmi2GetReal(c, &bad, 1, y));
    printf("again %d\n", (int)fmi2DoStep(c, 1.0, 1e-3, fmi2True));
    fmi2Terminate(c);
    fmi2FreeInstance(c);
    dlclose(lib);
    return 0;
}
"""


def test_c_host_steps_the_plant(tmp_path, fivebar_fmu):
    src = tmp_path / "host.c"
    src.write_text(HOST)
    exe = tmp_path / "host"
    headers = Path(fmpy.__file__).parent / "c-code"
    subprocess.run(["cc", "-std=c99", "-Wall", "-Werror", f"-I{headers}", str(src), "-o",
                    str(exe), "-ldl"], check=True, capture_output=True)
    folder = extract(str(fivebar_fmu), str(tmp_path / "unzipped"))
    md = read_model_description(folder)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    lib = f"{folder}/binaries/linux64/fivebar.so"
    run = subprocess.run([str(exe), lib, md.guid, str(vr["tau1"]), str(vr["q1"]),
                          str(vr["x"])], capture_output=True, text=True, timeout=60)
    assert run.returncode == 0, run.stdout + run.stderr
    lines = run.stdout.splitlines()
    values = next(line for line in lines if line.startswith("values")).split()[1:]
    ref = simulate_fmu(str(fivebar_fmu), step_size=1e-3, output_interval=1.0, stop_time=1.0,
                       start_values={"tau1": 0.03}, output=["q1", "x"])
    assert [float(v) for v in values] == [ref["q1"][-1], ref["x"][-1]]
    assert "bad 3" in lines  # fmi2Error ...
    assert any(line.startswith("log 3 fmi2GetReal: value reference 100000 does not exist")
               for line in lines)
    assert "again 0" in lines  # ... and the host goes on stepping
