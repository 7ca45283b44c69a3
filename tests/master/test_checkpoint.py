"""Checkpoints: a run stopped after a checkpoint (and one killed with SIGKILL mid-run),
resumed, gives the bytes of the uninterrupted run's CSV, Parquet and MAT files and the
bits of its metrics, on the python, fused and c engines; FMU states round-trip through
serialisation; what cannot be resumed or checkpointed is refused with one line."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))  # toys, also when this file runs as the SIGKILL driver

import toys  # noqa: E402
from test_fmu_foreign import foreign  # noqa: E402,F401  (fixture: tally.fmu, no FMU state)

from cosim.master import (  # noqa: E402
    Endpoint as E,
    Experiment,
    InProcessUnit,
    Link,
    UnitInterface,
    build_schedule,
)
from cosim.master.checkpoint import (  # noqa: E402
    FORMAT, Checkpointing, CheckpointError, CheckpointStop, latest, load,
)
from cosim.master.engines.registry import get_engine  # noqa: E402
from cosim.master.recording import Decimated  # noqa: E402
from cosim.report.writers import open_writer, reopen_writer  # noqa: E402

ROOT = HERE.parents[1]
LINKS = [Link(E("plant", v), E("ctrl", v)) for v in ("q1", "q2", "dq1", "dq2")] + [
    Link(E("ctrl", v), E("plant", v)) for v in ("tau1", "tau2")
] + [Link(E("g", "t_out"), E("ctrl", "q_ref")), Link(E("plant", "q1"), E("g", "u"))]
RECORD = [E("plant", "q1"), E("plant", "dq2"), E("ctrl", "tau1"), E("ctrl", "tau2"), E("g", "y")]
START = [{"m": 0.7, "q1_0": 0.25}, {"k": 5.0}, {}]
NAMES = ("plant", "ctrl", "g")
#: 0.4 s checkpoints: python at steps 400, 800...; fused at 400 (a multiple of its chunk)
EXP = Experiment(0.0, 1e-3, 3457)


def _units(fmus=None, fmi="2.0"):
    """The toys in-process, or as FMUs of ``fmi`` ("isolated": FMI 2.0, the plant in a
    child process)."""
    if fmus is None:
        return [InProcessUnit(c, n) for c, n in zip((toys.oscillator(), toys.spring(), toys.gain()), NAMES)]
    from cosim.master.units.fmi import open_fmu
    from cosim.master.units.isolated import IsolatedUnit

    if fmi == "isolated":
        return [IsolatedUnit(fmus["2.0"]["plant"], "plant")] + [open_fmu(fmus["2.0"][n], n) for n in NAMES[1:]]
    return [open_fmu(fmus[fmi][n], n) for n in NAMES]


def _system(fmus=None, fmi="2.0", algorithm="gauss_seidel"):
    units = _units(fmus, fmi)
    return units, build_schedule([UnitInterface.of(u) for u in units], LINKS, algorithm, RECORD)


def _same_file(a: Path, b: Path, fmt: str) -> bool:
    # a MAT v5 header holds the second it was written at; the data after it must agree
    skip = 128 if fmt == "mat" else 0
    return a.read_bytes()[skip:] == b.read_bytes()[skip:]


def _stop_and_resume(engine, fmt, path, directory, every_s, stops=(3, 2), fmus=None, fmi="2.0",
                     algorithm="gauss_seidel", exp=EXP):
    """Run with checkpoints, stopping after ``stops[0]`` checkpoints, then resume from
    the latest, stopping after ``stops[1]`` more each time, until the run completes;
    the steps of the checkpoints resumed from."""
    units, s = _system(fmus, fmi, algorithm)
    cp = Checkpointing(directory, every_s, (("scenario sha256", "abc"),), stop_after=stops[0])
    resumed = []
    try:
        get_engine(engine).simulate(units, s, exp, START, sinks=[open_writer(fmt, path, s.record_names)],
                                    checkpointing=cp)
        return resumed
    except CheckpointStop:
        pass
    while True:
        c = latest(directory)
        resumed.append(c.step)
        units, s = _system(fmus, fmi, algorithm)
        try:
            get_engine(engine).simulate(units, s, exp, START, sinks=[reopen_writer(fmt, path, s.record_names)],
                                        checkpointing=c.checkpointing(stop_after=stops[1]), resume_from=c)
            return resumed
        except CheckpointStop:
            continue


def _reference(engine, fmt, path, fmus=None, fmi="2.0", algorithm="gauss_seidel", exp=EXP):
    units, s = _system(fmus, fmi, algorithm)
    w = open_writer(fmt, path, s.record_names)
    rec = get_engine(engine).simulate(units, s, exp, START, sinks=[w])
    assert rec.completed and rec.points == exp.n_steps + 1
    return rec


@pytest.mark.parametrize("fmt", ["csv", "parquet", "mat"])
@pytest.mark.parametrize("engine", ["python", "fused"])
def test_stopped_and_resumed_run_writes_the_uninterrupted_bytes(tmp_path, engine, fmt):
    ref, run = tmp_path / f"ref.{fmt}", tmp_path / f"run.{fmt}"
    _reference(engine, fmt, ref)
    (tmp_path / f"run.{fmt}.part7").write_bytes(b"of a run killed before its first checkpoint")
    resumed = _stop_and_resume(engine, fmt, run, tmp_path / "ck", 0.4)
    assert resumed == [1200, 2000, 2800]  # stopped three times, each after a checkpoint
    assert _same_file(ref, run, fmt)
    left = {"ck", f"ref.{fmt}", f"run.{fmt}"} | ({f"run.{fmt}.part7"} if fmt != "parquet" else set())
    assert {p.name for p in tmp_path.iterdir()} == left  # Parquet: parts joined, stale ones gone


def test_checkpoints_fall_on_the_engines_chunks(tmp_path):
    """0.25 s = 250 steps: the python loop checkpoints there, the fused engine at the next
    multiple of its 100-step chunk; the newest ``keep`` files stay."""
    from cosim.master.engines.fused import CHUNK

    for engine, first in (("python", 250), ("fused", -(-250 // CHUNK) * CHUNK)):
        d = tmp_path / engine
        units, s = _system()
        cp = Checkpointing(d, 0.25, keep=2, stop_after=3)
        with pytest.raises(CheckpointStop) as stop:
            get_engine(engine).simulate(units, s, EXP, START, sinks=[open_writer("csv", d.with_suffix(".csv"),
                                                                                s.record_names)], checkpointing=cp)
        assert stop.value.step == 3 * first
        assert [load(p).step for p in sorted(d.iterdir())] == [2 * first, 3 * first]


def test_metrics_and_decimated_files_resume_to_the_same_bits(tmp_path):
    """The uncertain scenario's cmac_sd variant (fused engine): its 14 metrics from the
    chunks and a CSV of every 7th point, stopped twice and resumed."""
    from cosim.report.stream_metrics import MetricSink
    from cosim.scenario import load_scenario
    from cosim.scenario.assembly import assemble

    scenario = load_scenario(ROOT / "scenarios" / "uncertain.yaml")

    def run(path, checkpointing=None, resume_from=None):
        a = assemble(scenario, "cmac_sd")
        names = a.schedule.record_names
        writer = reopen_writer("csv", path, names) if resume_from else open_writer("csv", path, names)
        metrics = MetricSink(scenario.metrics, names)
        a.engine.simulate(a.units, a.schedule, a.experiment, a.start_values, a.initial_links,
                          sinks=[metrics, Decimated(writer, 7)], checkpointing=checkpointing,
                          resume_from=resume_from)
        return metrics.values()

    whole = run(tmp_path / "ref.csv")
    d = tmp_path / "ck"
    with pytest.raises(CheckpointStop):
        # 1.234 s: every 1300 steps (13 fused chunks); stops at 2.6 s, before the uncertainty
        run(tmp_path / "run.csv", Checkpointing(d, 1.234, stop_after=2))
    c = latest(d)
    assert c.time == pytest.approx(2.6)
    with pytest.raises(CheckpointStop):
        run(tmp_path / "run.csv", c.checkpointing(stop_after=3), c)  # 6.5 s: past its switch-on at 4 s
    c = latest(d)
    assert c.time == pytest.approx(6.5)
    resumed = run(tmp_path / "run.csv", c.checkpointing(), c)
    assert (tmp_path / "ref.csv").read_bytes() == (tmp_path / "run.csv").read_bytes()
    assert resumed.keys() == whole.keys() and len(whole) == 14
    for name in whole:
        assert np.float64(resumed[name]).tobytes() == np.float64(whole[name]).tobytes(), name
    assert whole["mse_A"] > 0


# -- a real kill --------------------------------------------------------------------

KILL_EXP = Experiment(0.0, 1e-3, 8000)
_SLOW = 0.02  # s of sleep per progress call in the killed run: about 2 s on every engine


def _drive(engine: str, directory: str, csv: str, parquet: str, fmus: str) -> None:
    """The run the SIGKILL test kills: checkpoints every 0.5 s, slowed by its progress
    callback (which changes no value)."""
    units, s = _system({"2.0": json.loads(fmus)} if fmus else None)
    sinks = [open_writer("csv", csv, s.record_names), open_writer("parquet", parquet, s.record_names)]
    get_engine(engine).simulate(units, s, KILL_EXP, START, progress=lambda k, n: time.sleep(_SLOW), sinks=sinks,
                                checkpointing=Checkpointing(directory, 0.5, (("scenario sha256", "k"),)))


@pytest.mark.parametrize("engine", ["python", "fused", pytest.param("c", marks=pytest.mark.needs_cc)])
def test_a_run_killed_mid_run_resumes_to_the_uninterrupted_bytes(tmp_path, request, engine):
    fmus = {n: str(request.getfixturevalue("toy_fmus")["2.0"][n]) for n in NAMES} if engine == "c" else None
    d, csv, pq = tmp_path / "ck", tmp_path / "run.csv", tmp_path / "run.parquet"
    child = subprocess.Popen([sys.executable, __file__, engine, str(d), str(csv), str(pq),
                              json.dumps(fmus) if fmus else ""], cwd=ROOT)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and child.poll() is None:
        if d.is_dir() and len([p for p in d.iterdir() if p.suffix == ".ckpt"]) >= 2:
            break
        time.sleep(0.01)
    time.sleep(0.137)  # somewhere between two checkpoints, mid-chunk
    assert child.poll() is None, "the run ended before it could be killed"
    os.kill(child.pid, signal.SIGKILL)
    child.wait()
    c = latest(d)
    assert 0 < c.step < KILL_EXP.n_steps and c.engine == engine
    assert csv.stat().st_size > 0 and not pq.exists()  # the Parquet data sits in parts until the end
    units, s = _system({"2.0": fmus} if fmus else None)
    sinks = [reopen_writer("csv", csv, s.record_names), reopen_writer("parquet", pq, s.record_names)]
    rec = get_engine(engine).simulate(units, s, KILL_EXP, START, sinks=sinks, checkpointing=c.checkpointing(),
                                      resume_from=c)
    assert rec.completed and rec.points == KILL_EXP.n_steps + 1 and rec.last_time == KILL_EXP.time(KILL_EXP.n_steps)
    units, s = _system({"2.0": fmus} if fmus else None)
    ref = [tmp_path / "ref.csv", tmp_path / "ref.parquet"]
    get_engine(engine).simulate(units, s, KILL_EXP, START,
                                sinks=[open_writer("csv", ref[0], s.record_names),
                                       open_writer("parquet", ref[1], s.record_names)])
    assert ref[0].read_bytes() == csv.read_bytes()
    assert ref[1].read_bytes() == pq.read_bytes()
    assert not list(tmp_path.glob("run.parquet.*"))


# -- FMUs ----------------------------------------------------------------------------

@pytest.fixture(scope="module")
def toy_fmus(tmp_path_factory):
    """``toy_fmus[fmi][name]``: the toys as FMUs, each built on first use (FMI "3.0": the
    plant as FMI 3.0, the others FMI 2.0: a mixed system)."""
    from cosim.build import build_fmu

    makers = dict(zip(NAMES, (toys.oscillator, toys.spring, toys.gain)))
    built: dict = {}

    class Version(dict):
        def __init__(self, fmi):
            super().__init__()
            self.fmi = fmi

        def __missing__(self, name):
            fmi = self.fmi if name == "plant" else "2.0"
            if (name, fmi) not in built:
                built[name, fmi] = build_fmu(makers[name](), tmp_path_factory.mktemp(f"{name}{fmi[0]}"),
                                             fmi_version=fmi)
            return built[name, fmi]

    return {fmi: Version(fmi) for fmi in ("2.0", "3.0")}


@pytest.mark.needs_cc
@pytest.mark.parametrize("fmi", ["2.0", "3.0"])
def test_fmu_state_round_trips_through_serialisation_into_another_instance(toy_fmus, fmi):
    from cosim.master.units.fmi import open_fmu

    def started():
        u = open_fmu(toy_fmus[fmi]["plant"], "plant")
        u.instantiate(0.0, 1.0)
        u.set_start({"m": 0.7, "q1_0": 0.25})
        u.initialize()
        return u, u.bind(["tau1", "tau2"], ["q1", "q2", "dq1", "dq2"], 1e-3)

    def steps(port, k0, k1):
        out = []
        for k in range(k0, k1):
            port.inputs[:] = (np.sin(k * 1e-3), 0.3)
            assert port.push() == 0 and port.step(k * 1e-3, 1e-3) == 0 and port.pull() == 0
            out.append(port.outputs.copy())
        return np.array(out)

    a, pa = started()
    steps(pa, 0, 150)
    state = a.save_state()
    assert isinstance(state, bytes) and len(state) > 8 * 4
    after = steps(pa, 150, 300)
    b, pb = started()  # a fresh instance, its own library copy: as in another process
    b.restore_state(state)
    again = steps(pb, 150, 300)
    assert np.array_equal(after, again) and np.ptp(after[:, 0]) > 1e-3
    with pytest.raises(Exception, match="plant"):  # bytes of no FMU state are refused, naming the unit
        b.restore_state(b"\0" * len(state))
    a.close(), b.close()


@pytest.mark.needs_cc
@pytest.mark.parametrize("fmi,fmt", [("2.0", "csv"), ("3.0", "parquet")])
def test_c_engine_resumes_fmus_to_the_uninterrupted_bytes(tmp_path, toy_fmus, fmi, fmt):
    ref, run = tmp_path / f"ref.{fmt}", tmp_path / f"run.{fmt}"
    _reference("c", fmt, ref, toy_fmus, fmi, "jacobi")
    resumed = _stop_and_resume("c", fmt, run, tmp_path / "ck", 0.4, (2, 3), toy_fmus, fmi, "jacobi")
    every = EXP.n_steps // 100  # the c engine's call: checkpoints at its multiples
    assert resumed and all(k % every == 0 for k in resumed)
    assert _same_file(ref, run, fmt)


@pytest.mark.needs_cc
def test_an_isolated_fmu_saves_its_state_through_its_process(tmp_path, toy_fmus):
    ref, run = tmp_path / "ref.csv", tmp_path / "run.csv"
    exp = Experiment(0.0, 1e-3, 900)
    _reference("python", "csv", ref, toy_fmus, "isolated", exp=exp)
    resumed = _stop_and_resume("python", "csv", run, tmp_path / "ck", 0.2, (2, 2), toy_fmus, "isolated", exp=exp)
    assert resumed == [400, 800]
    assert ref.read_bytes() == run.read_bytes()


@pytest.mark.needs_cc
def test_fmu_without_can_get_and_set_state_is_refused(tmp_path, foreign):  # noqa: F811
    from cosim.master import FmuUnit

    unit = FmuUnit(foreign["tally"], "tally")
    s = build_schedule([UnitInterface.of(unit)], [], "gauss_seidel", [E("tally", "y")])
    with pytest.raises(CheckpointError) as err:
        get_engine("python").simulate([unit], s, Experiment(0.0, 0.1, 10), [{}],
                                      sinks=[open_writer("csv", tmp_path / "t.csv", s.record_names)],
                                      checkpointing=Checkpointing(tmp_path / "ck", 0.5))
    msg = str(err.value)
    assert "tally" in msg and "canGetAndSetFMUstate and canSerializeFMUstate" in msg and "\n" not in msg
    assert not (tmp_path / "ck").exists()


# -- refusals --------------------------------------------------------------------------

def _one_checkpoint(tmp_path, identity=(("scenario sha256", "abc"),)):
    d = tmp_path / "ck"
    units, s = _system()
    with pytest.raises(CheckpointStop):
        get_engine("python").simulate(units, s, EXP, START, sinks=[open_writer("csv", tmp_path / "r.csv", s.record_names)],
                                      checkpointing=Checkpointing(d, 0.4, identity, stop_after=1))
    return latest(d)


def _resume(tmp_path, c, identity=(("scenario sha256", "abc"),), exp=EXP, engine="python"):
    units, s = _system()
    get_engine(engine).simulate(units, s, exp, START, sinks=[reopen_writer("csv", tmp_path / "r.csv", s.record_names)],
                                checkpointing=Checkpointing(c.path.parent, 0.4, identity), resume_from=c)


def test_a_changed_scenario_engine_or_experiment_is_refused(tmp_path):
    c = _one_checkpoint(tmp_path)
    size = (tmp_path / "r.csv").stat().st_size
    with pytest.raises(CheckpointError, match=r"scenario sha256 was abc, this run has def; .*start it anew"):
        _resume(tmp_path, c, (("scenario sha256", "def"),))
    with pytest.raises(CheckpointError, match="engine was python, this run has fused"):
        _resume(tmp_path, c, engine="fused")
    with pytest.raises(CheckpointError, match="n_steps was 3457, this run has 4000"):
        _resume(tmp_path, c, exp=Experiment(0.0, 1e-3, 4000))
    assert (tmp_path / "r.csv").stat().st_size == size  # nothing touched by a refused resume


def test_missing_corrupted_and_foreign_checkpoints_are_refused(tmp_path):
    with pytest.raises(CheckpointError, match="no checkpoint folder .*nowhere"):
        latest(tmp_path / "nowhere")
    (tmp_path / "empty").mkdir()
    with pytest.raises(CheckpointError, match="no checkpoint in .*empty"):
        latest(tmp_path / "empty")
    c = _one_checkpoint(tmp_path)
    data = c.path.read_bytes()
    c.path.write_bytes(data[:-10])
    with pytest.raises(CheckpointError, match="truncated or corrupted"):
        load(c.path)
    with pytest.raises(CheckpointError, match="no checkpoint in .*truncated or corrupted"):
        latest(c.path.parent)
    c.path.write_bytes(data.replace(b"CHECKPOINT %d" % FORMAT, b"CHECKPOINT 99", 1))
    with pytest.raises(CheckpointError, match="format version 99, this cosim reads version 1"):
        load(c.path)
    import pickle

    evil = pickle.dumps(os.system)
    import hashlib

    c.path.write_bytes(b"COSIM-CHECKPOINT 1 " + hashlib.sha256(evil).hexdigest().encode() + b"\n" + evil)
    with pytest.raises(CheckpointError, match="unreadable content: posix.system is not allowed"):
        load(c.path)


def test_a_cut_recording_and_points_in_memory_are_refused(tmp_path):
    c = _one_checkpoint(tmp_path)
    (tmp_path / "r.csv").write_bytes(b"time [s]\n")
    with pytest.raises(Exception, match=r"r\.csv: its header is not this run's columns"):
        _resume(tmp_path, c)
    units, s = _system()
    with pytest.raises(CheckpointError, match="MemorySink cannot resume"):
        get_engine("python").simulate(units, s, EXP, START, checkpointing=Checkpointing(tmp_path / "m", 1.0))


def test_a_fused_batch_of_runs_is_not_checkpointed(tmp_path):
    from cosim.master.engines.fused import fused_system

    units, s = _system()
    system = fused_system(units, s, EXP)
    P, UC = system.default_values()
    with pytest.raises(CheckpointError, match="checkpoints are of one run; this batch has 2"):
        system.run_batch(np.column_stack([P, P]), UC[:, None], checkpointing=Checkpointing(tmp_path, 1.0))


@pytest.mark.parametrize("bad", [{"every_s": 0}, {"every_s": float("nan")}, {"every_s": True},
                                 {"every_s": 1.0, "keep": 0}, {"every_s": 1.0, "stop_after": 0}])
def test_checkpointing_options_are_checked(tmp_path, bad):
    with pytest.raises(CheckpointError):
        Checkpointing(tmp_path, **bad)


def test_accumulator_state_continues_to_the_same_bits():
    from cosim.signals.reducers import reducer

    rng = np.random.default_rng(3)
    t = np.arange(10000) * 1e-3
    y = rng.standard_normal(10000)
    # 10000 samples: two whole blocks of 4096 and a partial one, cut at 5000 mid-block
    for name in ("mean", "rms", "std", "max_abs", "integral", "total_variation", "final"):
        whole = reducer(name).start()
        whole.add(t, y)
        first = reducer(name).start()
        first.add(t[:5000], y[:5000])
        second = reducer(name).start()
        second.restore(first.state())
        second.add(t[5000:], y[5000:])
        assert np.float64(second.value()).tobytes() == np.float64(whole.value()).tobytes(), name


if __name__ == "__main__":  # the run the SIGKILL test starts and kills
    _drive(*sys.argv[1:6])
