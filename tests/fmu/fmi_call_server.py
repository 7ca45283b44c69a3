"""Runs FMI 2.0 call sequences on one FMU, one sequence a line, in its own process.

    python fmi_call_server.py FMU_PATH

Reads JSON lines ``[[name, arg, ...], ...]`` from stdin. Each sequence runs on a fresh
instance (fmi2Instantiate first, fmi2FreeInstance last, whatever happened in between)
through the raw ctypes functions, so invalid arguments reach the FMU as given. Answers
one JSON line per sequence: ``{"status": [...], "logged": [...], "values": [...]}``, per
call the fmi2Status, how many messages the FMU logged during it, and what a getter read.
A crash of the FMU ends this process: the parent sees it (the point of running here).
"""

import ctypes
import json
import math
import sys

from fmpy import extract, read_model_description
from fmpy.fmi2 import (FMU2Slave, fmi2Boolean, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2FMUstate, fmi2Integer, fmi2Real,
                       fmi2ValueReference)
from fmpy import calloc, free


def main(path: str) -> None:
    folder = extract(path)
    md = read_model_description(folder)
    log: list[str] = []

    def logger(env, name, status, category, message):
        log.append(message.decode(errors="replace") if message else "")

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    slave = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier=md.coSimulation.modelIdentifier,
                      instanceName="fuzz")
    dll = slave.dll
    kinds = {"Real": (fmi2Real, "Real"), "Integer": (fmi2Integer, "Integer"), "Boolean": (fmi2Boolean, "Boolean")}
    for line in sys.stdin:
        calls = json.loads(line)
        status, logged, values = [], [], []
        slave.instantiate(callbacks=callbacks, loggingOn=False)
        c = slave.component
        states = []
        for call in calls:
            name, args = call[0], call[1:]
            before = len(log)
            value = None
            if name == "setup":
                s = dll.fmi2SetupExperiment(c, 0, 0.0, float(args[0]), 0, 0.0)
            elif name == "enter":
                s = dll.fmi2EnterInitializationMode(c)
            elif name == "exit":
                s = dll.fmi2ExitInitializationMode(c)
            elif name in ("setReal", "setInteger", "setBoolean", "getReal", "getInteger", "getBoolean"):
                ctype, family = kinds[name[3:]]
                vrs = args[0]
                vr = (fmi2ValueReference * len(vrs))(*[v % 2**32 for v in vrs])
                if name.startswith("set"):
                    vals = [float(x) if family == "Real" else int(x) for x in args[1]]
                    buf = (ctype * len(vrs))(*vals[: len(vrs)])
                    s = getattr(dll, f"fmi2Set{family}")(c, vr, len(vrs), buf)
                else:
                    buf = (ctype * len(vrs))()
                    s = getattr(dll, f"fmi2Get{family}")(c, vr, len(vrs), buf)
                    if s <= 1:
                        value = [float(x) for x in buf]
                        if family == "Real" and not all(math.isfinite(x) for x in value):
                            value = ["non-finite"]
            elif name == "doStep":
                s = dll.fmi2DoStep(c, float(args[0]), float(args[1]), 1)
            elif name == "terminate":
                s = dll.fmi2Terminate(c)
            elif name == "reset":
                s = dll.fmi2Reset(c)
            elif name == "getState":
                st = fmi2FMUstate()
                s = dll.fmi2GetFMUstate(c, ctypes.byref(st))
                if s <= 1:
                    states.append(st)
            elif name == "setState":
                st = states[args[0] % len(states)] if states else fmi2FMUstate()
                s = dll.fmi2SetFMUstate(c, st)
            elif name == "freeState":
                st = states.pop(args[0] % len(states)) if states else fmi2FMUstate()
                s = dll.fmi2FreeFMUstate(c, ctypes.byref(st))
            else:
                raise SystemExit(f"unknown call {name}")
            status.append(int(s))
            logged.append(len(log) - before)
            values.append(value)
        for st in states:
            dll.fmi2FreeFMUstate(c, ctypes.byref(st))
        dll.fmi2FreeInstance(c)
        slave.component = None
        print(json.dumps({"status": status, "logged": logged, "values": values}), flush=True)


if __name__ == "__main__":
    main(sys.argv[1])
