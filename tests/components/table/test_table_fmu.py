"""The table as an FMU (FMI 2.0 and 3.0): its samples in resources/, read at
instantiation; bit for bit the in-process unit; a missing, truncated or foreign resource
fails instantiation with a logged message; fmpy's own results read back by read_log."""

import dataclasses
import os
import shutil
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.util import write_csv

from cosim import components
from cosim.build import build_fmu
from cosim.logs import Log, read_log, write_log
from cosim.scenario import load_scenario, run_variant

from test_table import make_log, unit_times

pytestmark = pytest.mark.needs_cc

OPTIONS = {"interpolation": {"c": "hold"}, "outside": "error", "offset": 0.125}


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    """(log, component, FMI 2.0 FMU, FMI 3.0 FMU) of a table with both interpolations."""
    out = tmp_path_factory.mktemp("table_fmu")
    log = make_log(out / "l.csv", n=400, seed=5)
    c = components.load("table", file=str(out / "l.csv"), **OPTIONS)
    return log, c, build_fmu(c, out / "fmus"), build_fmu(c, out / "fmus", fmi_version="3.0")


def test_the_data_is_a_resource_not_code(built):
    log, c, fmu2, fmu3 = built
    for path in (fmu2, fmu3):
        with zipfile.ZipFile(path) as zf:
            data = zf.read("resources/table_data.bin")
            code = zf.read("sources/table_casadi.c").decode()
        assert data[:8] == b"COSIMDAT" and len(data) == 16 + 8 * c.data.n
        assert np.array_equal(np.frombuffer(data[16:], "<f8")[: len(log.time)], log.time)
        samples = [f"{v:.12e}"[:12] for v in log.columns["b"]]  # CasADi writes %.16e
        assert not [s for s in samples if s in code]  # no sample in the C


def _scenario(tmp_path, fmu=None, stop=1.0):
    src = f"fmu: {fmu}" if fmu else f"component: table\n    options: {OPTIONS | {'file': 'l.csv'}}"
    (tmp_path / "s.yaml").write_text(f"start_time: 0.2\nstop_time: {stop}\nstep_size: 0.001\n"
                                     f"components:\n  log:\n    {src}\n")
    return load_scenario(tmp_path / "s.yaml")


@pytest.mark.parametrize("version", ["2.0", "3.0"])
def test_fmu_equals_the_in_process_unit_bit_for_bit(built, tmp_path, version):
    log, c, fmu2, fmu3 = built
    shutil.copy(log.source, tmp_path / "l.csv")
    inproc = _scenario(tmp_path)
    stop = float(log.time[-1]) + 0.125 + 0.5  # the run goes past the log: outside, error
    inproc = dataclasses.replace(inproc, stop_time=round(stop, 3), backend="inprocess", engine="python")
    fmu = _scenario(tmp_path, fmu2 if version == "2.0" else fmu3)
    fmu = dataclasses.replace(fmu, stop_time=inproc.stop_time, engine="python")
    a = run_variant(inproc, inproc.variant(inproc.variant_names()[0])).recording
    b = run_variant(fmu, fmu.variant(fmu.variant_names()[0])).recording
    assert len(a.time) > 500 and np.array_equal(a.time, b.time)
    assert np.array_equal(a.values, b.values)  # every output at every step
    seen = unit_times(a.time, 0.001) - 0.125
    for i, (name, mode) in enumerate((("a", "linear"), ("b", "linear"), ("c", "hold"))):
        assert np.array_equal(a.values[:, i], log.at(name, seen, mode))
    # both stop at the same step with the log's range in the message
    assert a.failure is not None and b.failure is not None
    assert a.failure.time == b.failure.time
    for f in (a.failure, b.failure):
        assert "outside the range" in str(f) and "l.csv" in str(f)
    assert a.time[-1] <= log.time[-1] + 0.125 < a.time[-1] + 0.0011


def test_backend_fmu_builds_the_table_from_the_scenario(built, tmp_path):
    """`component: table` with backend fmu: built with its data, the same recording."""
    log, *_ = built
    shutil.copy(log.source, tmp_path / "l.csv")
    sc = _scenario(tmp_path)
    runs = [run_variant(s, s.variant(s.variant_names()[0])).recording
            for s in (dataclasses.replace(sc, backend="fmu", engine="c"),
                      dataclasses.replace(sc, backend="inprocess", engine="fused"))]
    assert runs[0].completed and runs[0].engine == "c"
    assert np.array_equal(runs[0].values, runs[1].values)


class Logged:
    def __init__(self):
        self.messages = []


def _instantiate2(folder):
    from fmpy import calloc, free
    from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                           fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)

    logged = Logged()

    def log(env, name, status, category, message):
        logged.messages.append((status, message.decode()))

    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(log)
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    md = read_model_description(folder)
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=folder, modelIdentifier="table", instanceName="t")
    logged.fmu, logged.keep = fmu, (cb, log)
    try:
        fmu.instantiate(callbacks=cb)
        logged.ok = True
    except Exception:
        logged.ok = False
    return logged


def _instantiate3(folder):
    from fmpy.fmi3 import FMU3Slave

    logged = Logged()

    def log(env, status, category, message):
        logged.messages.append((status, message.decode()))

    md = read_model_description(folder)
    fmu = FMU3Slave(guid=md.instantiationToken, unzipDirectory=folder, modelIdentifier="table",
                    instanceName="t")
    logged.fmu = fmu
    try:
        fmu.instantiate(logMessage=log)
        logged.ok = True
    except Exception:
        logged.ok = False
    return logged


def _damage(path, how):
    if how == "removed":
        os.remove(path)
    elif how == "truncated":
        data = open(path, "rb").read()
        open(path, "wb").write(data[: len(data) - 12])
    elif how == "changed":  # same size, one value changed: the checksum
        data = bytearray(open(path, "rb").read())
        data[40] ^= 1
        open(path, "wb").write(bytes(data))
    else:  # foreign
        open(path, "wb").write(b"time,a\n0,1\n")


@pytest.mark.parametrize("version", ["2.0", "3.0"])
@pytest.mark.parametrize("how, words", [("removed", "cannot open the data file"),
                                        ("truncated", "is truncated"),
                                        ("changed", "checksum"),
                                        ("foreign", "not a cosim data file")])
def test_a_damaged_resource_fails_instantiation_with_a_message(built, tmp_path, version, how, words):
    _, c, fmu2, fmu3 = built
    folder = extract(str(fmu2 if version == "2.0" else fmu3), str(tmp_path / "x"))
    good = (_instantiate2 if version == "2.0" else _instantiate3)(folder)
    assert good.ok and not good.messages
    good.fmu.freeInstance()
    _damage(os.path.join(folder, "resources", "table_data.bin"), how)
    bad = (_instantiate2 if version == "2.0" else _instantiate3)(folder)
    assert not bad.ok
    assert len(bad.messages) == 1 and bad.messages[0][0] == 3  # fmi2Error / fmi3Error
    assert words in bad.messages[0][1] and "table_data.bin" in bad.messages[0][1]


def test_a_resource_location_that_is_not_a_file_uri(built, tmp_path):
    from ctypes import byref

    from fmpy import calloc, free
    from fmpy.fmi2 import (fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                           fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, fmi2CoSimulation)

    _, c, fmu2, _ = built
    folder = extract(str(fmu2), str(tmp_path / "a b%c"))  # as a URI: a%20b%25c
    logged = _instantiate2(folder)
    assert logged.ok and not logged.messages  # fmpy's URI (Path.as_uri) decoded
    logged.fmu.fmi2FreeInstance(logged.fmu.component)  # the library stays loaded
    messages = []
    cb = fmi2CallbackFunctions()
    cb.logger = fmi2CallbackLoggerTYPE(lambda env, name, status, category, m: messages.append(m.decode()))
    cb.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    cb.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    guid = read_model_description(folder).guid.encode()
    uri = "file://localhost" + (Path(folder) / "resources").as_uri()[len("file://"):]
    for location, expect in ((b"http://example.org/resources", "is not a file URI"),
                             (b"file://host/x", "not a local absolute path"),
                             (b"file:///tmp/%zz", "bad %%-escape"),  # FMI 2.0: a format, % doubled
                             (None, "resource location is NULL"),
                             (uri.encode(), None)):
        messages.clear()
        comp = logged.fmu.fmi2Instantiate(b"t", fmi2CoSimulation, guid, location, byref(cb), False, False)
        if expect is None:
            assert comp and not messages
            logged.fmu.fmi2FreeInstance(comp)
        else:
            assert not comp and len(messages) == 1 and expect in messages[0], (location, messages)


def test_a_log_written_from_fmpy_reads_back_equal(built, tmp_path):
    """fmpy simulates our FMU; its result, written by fmpy's CSV writer and by write_log,
    reads back equal (every column, every row)."""
    log, c, fmu2, _ = built
    t0 = float(log.time[0]) + 0.125 + 0.01  # inside the log (outside: error)
    result = simulate_fmu(str(fmu2), start_time=t0, stop_time=t0 + 0.5, output_interval=0.001)
    names = result.dtype.names
    assert names[0] == "time" and set(names[1:]) == {"a", "b", "c"}
    write_csv(str(tmp_path / "fmpy.csv"), result)
    ours = Log(result["time"], {n: result[n] for n in names[1:]}, {}, "fmpy")
    for path in (tmp_path / "fmpy.csv", tmp_path / "ours.csv", tmp_path / "ours.mat", tmp_path / "ours.parquet"):
        if path.name != "fmpy.csv":
            write_log(path, ours)
        back = read_log(path)
        assert np.array_equal(back.time, result["time"]), path.name
        for n in names[1:]:
            assert np.array_equal(back.column(n), result[n]), (path.name, n)
