"""Our master against an independent one, libcosim (libcosimpy), on the closed loop of
``scenarios/uncertain.yaml`` (cmac_sd controller, FMU backend, Jacobi, h = 1 ms, 5 s, so
the uncertainty switching on at 4 s is included).

libcosim's fixed-step algorithm (``fixed_step_algorithm.cpp``, ``slave_simulator.cpp``,
``fmi/v2/fmu.cpp`` of libcosim), read from its source:

* Initialisation: setupExperiment + enterInitializationMode; then N rounds (N = number of
  simulators) of "set the connected inputs, get the outputs, transfer" inside
  initialisation mode; then set inputs, exitInitializationMode, get outputs, transfer.
  With no algebraic loop this leaves every input equal to its source's output at t0,
  as our one propagation pass in Gauss-Seidel order does (after exitInitializationMode).
* Step k: every simulator sets the inputs transferred after step k-1, calls doStep from
  t_k and gets its outputs; only then are all outputs transferred. So an input sees its
  source's output at t_k: Jacobi with the one-step delay through each connection and no
  other delay, the same as ours. The comparison is therefore made without a time shift
  (a shift by one step leaves differences of 2e-4 rad, checked below).
* Time: libcosim counts integer nanoseconds and passes doStep the doubles
  ``t_k = (k h_ns) / 1e9`` and ``h_k = t_{k+1} - t_k``; ours passes ``t_k = t0 + k h`` and the
  constant ``h``. Both are 1 ms to the last bit or two, but not equal: h_k differs from
  0.001 in most steps, and the plant and controller integrate with h. That is the only
  difference: a hand-written raw-ctypes Jacobi loop on the same FMUs reproduces libcosim
  bit for bit on libcosim's time grid, and our master bit for bit on ours. Between the
  two grids the loop agrees to about 1e-13 (measured: 1.5e-13 N.m in tau, 1e-15 rad in
  q), asserted at 1e-12.

libcosimpy's time-series reader drops samples whose step number is 0, so the comparison
covers steps 1..n (t0 itself is compared through the initial pose).
"""

from __future__ import annotations

import ctypes
import dataclasses
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2Real, fmi2ValueReference

from cosim.master import simulate
from cosim.scenario import assemble, load_scenario

pytestmark = pytest.mark.needs_cc

ROOT = Path(__file__).resolve().parents[2]
STOP, H_NS = 5.0, 1_000_000
N = round(STOP / (H_NS * 1e-9))
COMPARED = ("plant.q1", "plant.q2", "controller.tau1", "controller.tau2")
TOL = 1e-12  # rad and N.m; see the module docstring for why not 0


def libcosim_grid(k: int) -> tuple[float, float]:
    """``(t_k, h_k)`` as libcosim passes them to fmi2DoStep (integer nanoseconds)."""
    t, t_next = (k * H_NS) / 1e9, ((k + 1) * H_NS) / 1e9
    return t, t_next - t


def our_grid(k: int) -> tuple[float, float]:
    """``(t_k, h)`` as :func:`cosim.master.simulate` passes them (t0 = 0)."""
    h = H_NS * 1e-9
    return 0.0 + k * h, h


@pytest.fixture(scope="module")
def ours():
    """The scenario through our master, and what libcosim and the loop need of it."""
    s = load_scenario(ROOT / "scenarios" / "uncertain.yaml")
    s = dataclasses.replace(s, algorithm="jacobi", backend="fmu", stop_time=STOP,
                            step_size=H_NS * 1e-9)
    variant = next(v for v in s.comparison() if v.name == "cmac_sd")
    a = assemble(s, variant)  # builds the FMUs into fmus/ unless they are up to date
    system = {
        "paths": {u.name: u.path for u in a.units},
        "vr": {u.name: {n: v.value_reference for n, v in u.variables.items()} for u in a.units},
        "order": a.schedule.order_names(),
        "links": [ls.link for ls in s.connections],
        "start": {u.name: dict(sv) for u, sv in zip(a.units, a.start_values)},
        "initial": a.initial_links,
    }
    assert a.experiment.n_steps == N
    rec = simulate(a.units, a.schedule, a.experiment, a.start_values, a.initial_links)
    assert rec.completed, rec.failure
    return system, rec


def _open(path: Path, name: str):
    folder = extract(str(path))
    md = read_model_description(folder)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=folder,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
    fmu.instantiate(loggingOn=False)
    return fmu


def reference_first_point(system) -> dict[str, dict[str, float]]:
    """The plant's start values from the scenario's ``initial:`` links, read from the
    reference FMU at t0 (it has no inputs), plus each unit's scenario parameters."""
    start = {u: dict(v) for u, v in system["start"].items()}
    ref = _open(system["paths"]["reference"], "reference")
    try:
        ref.setupExperiment(startTime=0.0)
        ref.enterInitializationMode()
        ref.exitInitializationMode()
        for link in system["initial"]:
            assert link.source.unit == "reference"
            vr = system["vr"]["reference"][link.source.variable]
            start[link.target.unit][link.target.variable] = ref.getReal([vr])[0]
    finally:
        ref.terminate()
        ref.freeInstance()
    return start


class _LoopUnit:
    """One FMU of the hand-written loop: value-reference arrays and numpy buffers
    prepared once, raw ctypes calls in the loop."""

    def __init__(self, fmu, in_vrs, in_slots, out_vrs, out_slots):
        ptr = ctypes.POINTER(fmi2Real)
        self.fmu, self.dll, self.comp = fmu, fmu.dll, fmu.component
        self.n_in, self.n_out = len(in_vrs), len(out_vrs)
        self.in_vr = (fmi2ValueReference * self.n_in)(*in_vrs)
        self.out_vr = (fmi2ValueReference * self.n_out)(*out_vrs)
        self.in_buf, self.out_buf = np.zeros(self.n_in), np.zeros(self.n_out)
        self.in_ptr, self.out_ptr = self.in_buf.ctypes.data_as(ptr), self.out_buf.ctypes.data_as(ptr)
        self.in_slots = np.asarray(in_slots, dtype=np.intp)
        self.out_slots = np.asarray(out_slots, dtype=np.intp)

    def push(self, values: np.ndarray) -> None:
        np.take(values, self.in_slots, out=self.in_buf)
        assert self.dll.fmi2SetReal(self.comp, self.in_vr, self.n_in, self.in_ptr) == 0

    def pull(self, values: np.ndarray) -> None:
        assert self.dll.fmi2GetReal(self.comp, self.out_vr, self.n_out, self.out_ptr) == 0
        values[self.out_slots] = self.out_buf


def jacobi_loop(system, grid, record: tuple[str, ...]) -> np.ndarray:
    """A hand-written Jacobi loop over raw fmi2SetReal/DoStep/GetReal: inputs from the
    outputs at t_k, every unit stepped by ``(t_k, h_k) = grid(k)``, then every output
    read. Returns ``(N, len(record))``, the values at t_1..t_N."""
    start = reference_first_point(system)
    names, vr, links = list(system["order"]), system["vr"], system["links"]
    fmus = {u: _open(system["paths"][u], u) for u in names}
    try:
        for u in names:
            fmus[u].setupExperiment(startTime=0.0)
            if start[u]:
                fmus[u].setReal([vr[u][n] for n in start[u]], list(start[u].values()))
            fmus[u].enterInitializationMode()
            fmus[u].exitInitializationMode()
        sources = sorted({(l.source.unit, l.source.variable) for l in links}
                         | {tuple(r.split(".")) for r in record})
        slot = {s: i for i, s in enumerate(sources)}
        units = []
        for u in names:
            ins = [l for l in links if l.target.unit == u]
            outs = [s for s in sources if s[0] == u]
            units.append(_LoopUnit(
                fmus[u],
                [vr[u][l.target.variable] for l in ins],
                [slot[(l.source.unit, l.source.variable)] for l in ins],
                [vr[u][v] for _, v in outs], [slot[s] for s in outs]))
        values = np.zeros(len(sources))
        for p in units:  # outputs consistent at t0, in Gauss-Seidel order
            p.push(values)
            p.pull(values)
        rec = np.array([slot[tuple(r.split("."))] for r in record], dtype=np.intp)
        out = np.zeros((N, len(record)))
        for k in range(N):
            t, h = grid(k)
            for p in units:
                p.push(values)
            for p in units:
                assert p.dll.fmi2DoStep(p.comp, t, h, 1) == 0, (p.fmu.instanceName, t)
            for p in units:
                p.pull(values)
            out[k] = values[rec]
        return out
    finally:
        for f in fmus.values():
            f.terminate()
            f.freeInstance()


def run_libcosim(system, record: tuple[str, ...]) -> dict[str, np.ndarray]:
    """The same system through libcosim's fixed-step algorithm; values at t_1..t_N."""
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver
    from libcosimpy.CosimSlave import CosimLocalSlave

    # FMI Library logs a spurious error for the 'time' variable (independent, no start,
    # as FMI 2.0 requires); keep the test output to real failures.
    log_output_level(CosimLogLevel.FATAL)
    vr = system["vr"]
    start = reference_first_point(system)
    ex = CosimExecution.from_step_size(H_NS)
    idx = {u: ex.add_local_slave(CosimLocalSlave(fmu_path=str(system["paths"][u]), instance_name=u))
           for u in system["order"]}
    for u, values in start.items():
        for n, v in values.items():
            assert ex.real_initial_value(idx[u], vr[u][n], v)
    for l in system["links"]:
        ex.connect_real_variables(idx[l.source.unit], vr[l.source.unit][l.source.variable],
                                  idx[l.target.unit], vr[l.target.unit][l.target.variable])
    observer = CosimObserver.create_time_series()
    ex.add_observer(observer)
    for r in record:
        u, n = r.split(".")
        observer.start_time_series(idx[u], vr[u][n], CosimVariableType.REAL)
    assert ex.simulate_until(N * H_NS)
    got = {}
    for r in record:
        u, n = r.split(".")
        times, steps, values = observer.time_series_real_samples(idx[u], vr[u][n], 1, N)
        assert list(steps) == list(range(1, N + 1)), r
        assert list(times) == [k * H_NS for k in range(1, N + 1)], r
        got[r] = np.array(values)
    return got


def test_libcosim_jacobi_agrees_with_ours_and_the_difference_is_its_time_grid(ours):
    system, rec = ours
    lib = run_libcosim(system, COMPARED)
    loop_lib = jacobi_loop(system, libcosim_grid, COMPARED)
    loop_ours = jacobi_loop(system, our_grid, COMPARED)
    assert rec.column("plant.q1")[0] == rec.column("reference.q1_ref")[0]  # initial: links
    worst = {}
    for j, name in enumerate(COMPARED):
        mine = rec.column(name)[1:]
        assert np.array_equal(loop_lib[:, j], lib[name]), name  # libcosim = loop, its grid
        assert np.array_equal(loop_ours[:, j], mine), name  # ours = loop, our grid
        worst[name] = float(np.max(np.abs(mine - lib[name])))
        assert worst[name] <= TOL, (name, worst)
        # The aligned comparison is the right one: one step of shift is far off.
        assert np.max(np.abs(mine[1:] - lib[name][:-1])) > 1e-5, name
    # Not a trivial run: the arm tracks the moving reference, the uncertainty acts.
    assert np.ptp(rec.column("plant.q1")) > 0.1
    tau_d = rec.column("disturbance.tau_d1")
    t = rec.time
    assert np.all(tau_d[t < 4.0 - 1e-9] == 0.0) and np.max(np.abs(tau_d[t > 4.0])) > 1e-3
