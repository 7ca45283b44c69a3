"""Wall time of one closed loop under five masters: ours (three ways), libcosim, and a
minimal hand-written raw-ctypes loop (the floor for a master written in Python).

    python bench/bench_masters.py [--stop-time 10] [--repeats 5]

The loop is ``scenarios/uncertain.yaml``, cmac_sd variant, h = 1 ms:

  (a) ours, FMU backend, gauss_seidel      (b) ours, FMU backend, jacobi
  (c) ours, in-process backend, gauss_seidel
  (d) libcosimpy (libcosim's fixed-step algorithm, Jacobi; a time-series observer on
      the scenario's recorded signals)
  (e) raw ctypes fmi2SetReal / fmi2DoStep / fmi2GetReal on value-reference arrays and
      numpy buffers prepared once, Gauss-Seidel order, recording the same signals
  (e') the same loop gathering with ``np.take(values, idx, out=buf)`` as our master does
      (the module function costs several us a call more than the ``values.take`` method)

FMU builds happen once before timing and are not counted. Per repeat (the masters
interleaved), each master reports:

* ``load``: getting the units ready, before FMI instantiation where the master allows
  it. Ours: :func:`cosim.scenario.assemble` (which for the FMU backend regenerates the
  C sources to check the FMUs are up to date, and loads the libraries); libcosim:
  creating the execution, adding the four slaves (libcosim instantiates them here) and
  the connections; (e): extracting and loading the FMUs.
* ``init``: instantiate, set start values, initialise, until the first step. Ours and
  libcosim run this inside one call; it is taken as the time to the first progress
  report (ours) or to the end of ``step(1)`` (libcosim) less that many steps at the
  measured cost per step.
* ``steps``: the stepping loop; ``us/step`` is per communication step of all four units.

Medians over the repeats; ratios are to (e).
"""

from __future__ import annotations

import argparse
import ctypes
import dataclasses
import statistics
import time
from pathlib import Path

import numpy as np

from cosim.master import simulate
from cosim.scenario import assemble, have_c_compiler, load_scenario

ROOT = Path(__file__).resolve().parents[1]
VARIANT = "cmac_sd"


def _scenario(stop_time: float, algorithm: str, backend: str):
    s = load_scenario(ROOT / "scenarios" / "uncertain.yaml")
    s = dataclasses.replace(s, stop_time=stop_time, algorithm=algorithm, backend=backend)
    return s, next(v for v in s.comparison() if v.name == VARIANT)


def run_ours(stop_time: float, algorithm: str, backend: str) -> dict[str, float]:
    s, v = _scenario(stop_time, algorithm, backend)
    t0 = time.perf_counter()
    a = assemble(s, v)
    t1 = time.perf_counter()
    marks: list[tuple[int, float]] = []
    rec = simulate(a.units, a.schedule, a.experiment, a.start_values, a.initial_links,
                   progress=lambda k, n: marks.append((k, time.perf_counter())))
    t2 = time.perf_counter()
    assert rec.completed, rec.failure
    (k0, m0), (k1, m1) = marks[0], marks[-1]
    per_step = (m1 - m0) / (k1 - k0)
    n = a.experiment.n_steps
    return {"load": t1 - t0, "init": (m0 - t1) - k0 * per_step, "steps": per_step * n,
            "close": t2 - m1, "n": n}


class _System:
    """What (d) and (e) need: FMU paths, value references, connections, start values
    (the plant's initial pose read from the reference FMU as the scenario's
    ``initial:`` does), the recorded signals and the Gauss-Seidel order."""

    def __init__(self, stop_time: float):
        s, v = _scenario(stop_time, "gauss_seidel", "fmu")
        a = assemble(s, v)
        try:
            self.paths = {u.name: u.path for u in a.units}
            self.vr = {u.name: {n: x.value_reference for n, x in u.variables.items()}
                       for u in a.units}
            self.order = a.schedule.order_names()
            self.links = [ls.link for ls in s.connections]
            self.record = [tuple(r.split(".")) for r in a.schedule.record_names]
            self.n = a.experiment.n_steps
            self.h = a.experiment.step_size
            start = {u.name: dict(sv) for u, sv in zip(a.units, a.start_values)}
            ref = _load(self.paths["reference"], "reference")
            ref.instantiate(loggingOn=False)
            ref.setupExperiment(startTime=0.0)
            ref.enterInitializationMode()
            ref.exitInitializationMode()
            for link in a.initial_links:
                value = ref.getReal([self.vr["reference"][link.source.variable]])[0]
                start[link.target.unit][link.target.variable] = value
            ref.terminate()
            ref.freeInstance()
            self.start = start
        finally:
            a.close()


def _load(path: Path, name: str):
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    folder = extract(str(path))
    md = read_model_description(folder)
    return FMU2Slave(guid=md.guid, unzipDirectory=folder,
                     modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)


def run_libcosim(system: _System) -> dict[str, float]:
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    h_ns = round(system.h * 1e9)
    vr = system.vr
    t0 = time.perf_counter()
    ex = CosimExecution.from_step_size(h_ns)
    idx = {u: ex.add_local_slave(CosimLocalSlave(fmu_path=str(system.paths[u]), instance_name=u))
           for u in system.order}
    for u, values in system.start.items():
        for name, value in values.items():
            ex.real_initial_value(idx[u], vr[u][name], value)
    for l in system.links:
        ex.connect_real_variables(idx[l.source.unit], vr[l.source.unit][l.source.variable],
                                  idx[l.target.unit], vr[l.target.unit][l.target.variable])
    observer = CosimObserver.create_time_series()
    ex.add_observer(observer)
    for u, name in system.record:
        observer.start_time_series(idx[u], vr[u][name], CosimVariableType.REAL)
    t1 = time.perf_counter()
    assert ex.step(1)
    t2 = time.perf_counter()
    assert ex.simulate_until(system.n * h_ns)
    t3 = time.perf_counter()
    per_step = (t3 - t2) / (system.n - 1)
    return {"load": t1 - t0, "init": (t2 - t1) - per_step, "steps": per_step * system.n,
            "n": system.n}


def run_raw_loop(system: _System, module_take: bool = False) -> dict[str, float]:
    """(e). ``module_take``: gather with ``np.take(values, idx, out=buf)`` as
    :func:`cosim.master.simulate` does, instead of the ``values.take`` method (numpy 2.4:
    about 4 us against 1.1 us a call for ten doubles)."""
    from fmpy.fmi2 import fmi2Real, fmi2ValueReference

    ptr = ctypes.POINTER(fmi2Real)
    vr, names = system.vr, system.order
    t0 = time.perf_counter()
    fmus = {u: _load(system.paths[u], u) for u in names}
    t1 = time.perf_counter()
    for u in names:
        f = fmus[u]
        f.instantiate(loggingOn=False)
        f.setupExperiment(startTime=0.0)
        if system.start[u]:
            f.setReal([vr[u][n] for n in system.start[u]], list(system.start[u].values()))
        f.enterInitializationMode()
        f.exitInitializationMode()
    sources = sorted({(l.source.unit, l.source.variable) for l in system.links} | set(system.record))
    slot = {s: i for i, s in enumerate(sources)}
    values = np.zeros(len(sources))
    plan = []
    for u in names:
        ins = [l for l in system.links if l.target.unit == u]
        outs = [s for s in sources if s[0] == u]
        ib, ob = np.zeros(len(ins)), np.zeros(len(outs))
        dll = fmus[u].dll
        plan.append((dll.fmi2SetReal, dll.fmi2DoStep, dll.fmi2GetReal, fmus[u].component,
                     (fmi2ValueReference * len(ins))(*[vr[u][l.target.variable] for l in ins]),
                     len(ins), ib, ib.ctypes.data_as(ptr),
                     np.array([slot[(l.source.unit, l.source.variable)] for l in ins], dtype=np.intp),
                     (fmi2ValueReference * len(outs))(*[vr[u][v] for _, v in outs]),
                     len(outs), ob, ob.ctypes.data_as(ptr),
                     np.array([slot[s] for s in outs], dtype=np.intp)))
    for set_, _, get, c, ivr, ni, ib, ip, isl, ovr, no, ob, op, osl in plan:
        np.take(values, isl, out=ib)
        set_(c, ivr, ni, ip)
        get(c, ovr, no, op)
        values[osl] = ob
    rec = np.array([slot[r] for r in system.record], dtype=np.intp)
    data = np.zeros((system.n + 1, len(rec)))
    np.take(values, rec, out=data[0])
    t2 = time.perf_counter()
    h = system.h
    take = np.take if module_take else None
    for k in range(system.n):
        t = k * h
        if module_take:
            for set_, do, get, c, ivr, ni, ib, ip, isl, ovr, no, ob, op, osl in plan:
                take(values, isl, out=ib)
                set_(c, ivr, ni, ip)
                if do(c, t, h, 1) > 1:
                    raise RuntimeError(f"doStep failed at t = {t}")
                get(c, ovr, no, op)
                values[osl] = ob
            take(values, rec, out=data[k + 1])
        else:
            for set_, do, get, c, ivr, ni, ib, ip, isl, ovr, no, ob, op, osl in plan:
                values.take(isl, out=ib)
                set_(c, ivr, ni, ip)
                if do(c, t, h, 1) > 1:
                    raise RuntimeError(f"doStep failed at t = {t}")
                get(c, ovr, no, op)
                values[osl] = ob
            values.take(rec, out=data[k + 1])
    t3 = time.perf_counter()
    for f in fmus.values():
        f.terminate()
        f.freeInstance()
    return {"load": t1 - t0, "init": t2 - t1, "steps": t3 - t2, "n": system.n}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--stop-time", type=float, default=10.0)
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    if not have_c_compiler():
        raise SystemExit("bench_masters needs a C compiler (the FMU backend)")
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    log_output_level(CosimLogLevel.FATAL)  # FMI Library's spurious 'time' start warning
    system = _System(args.stop_time)  # builds the FMUs if needed (not timed)
    masters = {
        "(a) ours fmu gauss_seidel": lambda: run_ours(args.stop_time, "gauss_seidel", "fmu"),
        "(b) ours fmu jacobi": lambda: run_ours(args.stop_time, "jacobi", "fmu"),
        "(c) ours inprocess g-s": lambda: run_ours(args.stop_time, "gauss_seidel", "inprocess"),
        "(d) libcosimpy": lambda: run_libcosim(system),
        "(e) raw ctypes loop": lambda: run_raw_loop(system),
        "(e') raw loop, np.take": lambda: run_raw_loop(system, module_take=True),
    }
    for run in masters.values():  # warm-up (imports, caches)
        run()
    results: dict[str, list[dict[str, float]]] = {m: [] for m in masters}
    for _ in range(args.repeats):
        for m, run in masters.items():
            results[m].append(run())
    med = {m: {k: statistics.median(r[k] for r in rs) for k in ("load", "init", "steps")}
           for m, rs in results.items()}
    floor = med["(e) raw ctypes loop"]["steps"]
    n = system.n
    print(f"uncertain.yaml / {VARIANT}, {n} steps of {system.h * 1e3:g} ms, "
          f"median of {args.repeats} interleaved repeats")
    print(f"{'master':27} {'load s':>8} {'init ms':>8} {'steps s':>8} {'us/step':>8} {'x (e)':>6}")
    for m, r in med.items():
        print(f"{m:27} {r['load']:8.3f} {1e3 * r['init']:8.1f} {r['steps']:8.3f} "
              f"{1e6 * r['steps'] / n:8.1f} {r['steps'] / floor:6.2f}")


if __name__ == "__main__":
    main()
