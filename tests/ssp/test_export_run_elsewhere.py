"""The uncertain scenario's cmac_sd variant exported as SSP 1.0 and run by other masters.

* the archive validates against the SSP 1.0 schemas fmpy ships, and its FMUs pass
  ``fmpy.validate``; exporting twice gives the same bytes;
* ``cosim run`` of the export (import -> Scenario -> our master) equals the YAML run bit
  for bit (the same FMUs; the initial links resolved to the values our master reads);
* libcosim (``CosimExecution.from_ssp_file``: it reads the step from the osp annotation
  and the parameter bindings from the SSD) against our Jacobi master: equal to 1e-12 on
  the same time grid; the difference is libcosim's integer-nanosecond clock (see
  tests/master/test_against_libcosim.py);
* fmpy's ``simulate_ssp`` (Jacobi; it ignores the SSD's bindings, so they are passed as
  its parameter set): it starts every connector at 0.0 (no exchange before the first
  step), which changes nothing here (at t0 the arm is on the reference, so the tracking
  errors and the torques are 0 either way, and the disturbance is off), and it
  accumulates its clock (t += h). It equals ours to 1e-12 before 4 s; its clock reads
  3.99999999999967 at step 4000, so the disturbance switches on one step later, and the
  whole run equals ours with the switch-on moved to 4.0005 s (the same step) to 1e-12. Runs are 4.2 s so the switch-on is included (fmpy's clock also runs one
step past 4.2 s, which is not compared).
"""

from __future__ import annotations

import dataclasses
import zipfile
from pathlib import Path

import numpy as np
import pytest

from cosim.scenario import load_scenario, run_variant
from cosim.ssp import export_ssp, load_ssp, schema_problems

pytestmark = pytest.mark.needs_cc

ROOT = Path(__file__).resolve().parents[2]
STOP, H = 4.2, 1e-3
N = round(STOP / H)
COMPARED = ("plant.q1", "plant.q2", "controller.tau1", "controller.tau2")


def scenario(t_on: float = 4.0):
    s = load_scenario(ROOT / "scenarios" / "uncertain.yaml")
    units = tuple(dataclasses.replace(u, parameters=(("t_on", t_on),)) if u.name == "disturbance" else u
                  for u in s.units)
    return dataclasses.replace(s, algorithm="jacobi", backend="fmu", stop_time=STOP, units=units)


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    out = tmp_path_factory.mktemp("ssp")
    # t_on = 4 s only: the 4.0005 s case is our own run (ours), compared with fmpy's
    return {4.0: export_ssp(scenario(4.0), "cmac_sd", out / "uncertain.ssp")}


@pytest.fixture(scope="module")
def ours():
    """Our Jacobi master on the YAML variant, for t_on = 4 and 4.0005 s."""
    runs = {}
    for t_on in (4.0, 4.0005):
        s = scenario(t_on)
        run = run_variant(s, s.variant("cmac_sd"))
        assert run.recording.completed
        runs[t_on] = run.recording
    return runs


def test_the_export_validates_and_is_reproducible(exported, tmp_path):
    from fmpy.ssp.ssd import read_ssd
    from fmpy.validation import validate_fmu
    from lxml import etree

    path = exported[4.0]
    with zipfile.ZipFile(path) as zf:
        names = zf.namelist()
        root = etree.fromstring(zf.read("SystemStructure.ssd"))
        assert names[0] == "SystemStructure.ssd"
        assert sorted(names[1:]) == ["resources/cmac_sd.fmu", "resources/disturbance.fmu",
                                     "resources/fivebar.fmu", "resources/reference.fmu"]
        for n in names[1:]:
            (tmp_path / Path(n).name).write_bytes(zf.read(n))
            assert validate_fmu(str(tmp_path / Path(n).name)) == [], n
    assert schema_problems(root) == []
    ssd = read_ssd(str(path), validate=True)  # fmpy's own reading, schema-validated
    assert {c.name for c in ssd.system.elements} == {"reference", "plant", "disturbance", "controller"}
    assert len(ssd.system.connections) == 16
    again = export_ssp(scenario(4.0), "cmac_sd", tmp_path / "again.ssp")
    assert again.read_bytes() == path.read_bytes()
    text = zipfile.ZipFile(path).read("SystemStructure.ssd").decode()
    assert 'baseStepSize="0.001"' in text and 'stopTime="4.2"' in text
    assert "initial links resolved to values at export" in text  # said so in the file


def test_round_trip_export_import_run_is_bit_identical(exported, ours):
    s = load_ssp(exported[4.0])
    assert (s.algorithm, s.step_size, s.stop_time) == ("jacobi", H, STOP)
    run = run_variant(s, s.comparison()[0])
    assert run.recording.completed
    mine = ours[4.0]
    for name in mine.names:
        assert np.array_equal(run.recording.column(name), mine.column(name)), name
    assert np.array_equal(run.recording.time, mine.time)


def _vrs(path: Path, unit: str) -> dict[str, int]:
    import fmpy

    with zipfile.ZipFile(path) as zf:
        source = {"plant": "fivebar", "controller": "cmac_sd"}[unit]
        md = fmpy.read_model_description(zf.open(f"resources/{source}.fmu"))
    return {v.name: v.valueReference for v in md.modelVariables}


def test_libcosim_runs_the_export_like_our_jacobi_master(exported, ours):
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.FATAL)  # FMI Library's spurious 'time' variable error
    path = exported[4.0]
    ex = CosimExecution.from_ssp_file(str(path))  # step size from the osp annotation
    observer = CosimObserver.create_time_series()
    ex.add_observer(observer)
    index = {}
    for name in COMPARED:
        unit, var = name.split(".")
        index[name] = (ex.slave_index_from_instance_name(unit), _vrs(path, unit)[var])
        observer.start_time_series(*index[name], CosimVariableType.REAL)
    assert ex.simulate_until(round(STOP * 1e9))
    mine = ours[4.0]
    worst = {}
    for name, (slave, vr) in index.items():
        times, steps, values = observer.time_series_real_samples(slave, vr, 1, N)
        assert list(times) == [k * 1_000_000 for k in range(1, N + 1)], name  # 1 ms grid
        worst[name] = float(np.max(np.abs(np.array(values) - mine.column(name)[1:])))
    print(f"libcosim from SSP vs our Jacobi master, max |difference|: {worst}")
    assert max(worst.values()) <= 1e-12, worst
    assert np.max(np.abs(mine.column("disturbance.tau_d1")[mine.time > 4.0])) > 1e-3  # switched on


def _fmpy_run(path: Path) -> np.ndarray:
    """fmpy's simulate_ssp with the SSD's bindings as its parameter set."""
    from fmpy.ssp.simulation import simulate_ssp
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

    ssd = read_ssd(str(path))
    pset = ParameterSet(name="bindings")
    for comp in ssd.system.elements:
        for b in comp.parameterBindings:
            for values in b.parameterValues:
                for p in values.parameters:
                    pset.parameters.append(Parameter(name=f"{comp.name}.{p.name}", type=p.type,
                                                     value=float(p.value)))
    return simulate_ssp(str(path), stop_time=STOP, step_size=H, parameter_set=pset)


def test_fmpy_simulate_ssp_agrees_once_its_clock_is_accounted_for(exported, ours):
    result = _fmpy_run(exported[4.0])
    # after N additions of h its clock reads 4.19999999999966 < 4.2: it runs one step more
    assert len(result) == N + 1 and result["time"][N] < STOP
    result = result[:N]
    # row k: the time t_k it stepped from (accumulated) and the values after the step
    clock = result["time"]
    assert clock[4000] < 4.0 and clock[4000] == pytest.approx(4.0, abs=1e-12)
    before = clock < 4.0 - 1e-9
    measured = {}
    for name in COMPARED:
        mine = ours[4.0].column(name)[1:]
        measured[name] = float(np.max(np.abs(result[name][before] - mine[before])))
        # the whole run is ours with the switch-on one step later (t_on = 4.0005 s)
        late = float(np.max(np.abs(result[name] - ours[4.0005].column(name)[1:])))
        measured[name + " vs t_on=4.0005, whole run"] = late
        assert measured[name] <= 1e-12 and late <= 1e-12, (name, measured)
    after_switch = max(float(np.max(np.abs(result[n] - ours[4.0].column(n)[1:]))) for n in COMPARED)
    print(f"fmpy simulate_ssp vs our Jacobi master: {measured}; against t_on = 4 s over "
          f"the whole run (its switch-on one step late): {after_switch:.3g}")
    assert after_switch > 1e-9  # the one-step-later switch-on is visible


def test_the_exported_fmus_are_the_ones_cosim_run_loads(exported):
    from cosim.scenario.assembly import unit_fmu
    from cosim.scenario.description import describe

    d = describe(scenario(4.0), "cmac_sd")
    assert d.problems == () and set(d.backends.values()) == {"fmu"}
    with zipfile.ZipFile(exported[4.0]) as zf:
        for u in d.units:
            path = unit_fmu(u)  # the assembly's build cache: what cosim run loads
            assert zf.read(f"resources/{path.name}") == path.read_bytes(), u.name
