"""The Recorder: whatever an engine adds, the sinks get the same points, in time order,
in chunks of CHUNK_POINTS (the last shorter); streamed runs equal runs in memory."""

from types import SimpleNamespace

import numpy as np
import pytest
import toys

from cosim.master import Endpoint as E, Experiment, InProcessUnit, Link, UnitInterface, build_schedule, simulate
from cosim.master.engines.fused import FusedEngine
from cosim.master.recording import CHUNK_POINTS, Recorder


class Chunks:
    """A sink keeping a copy of every chunk it is handed."""

    def __init__(self):
        self.time, self.values, self.closed = [], [], False

    def append(self, time, values):
        self.time.append(time.copy())
        self.values.append(values.copy())

    def close(self):
        self.closed = True


def _schedule(m):
    return SimpleNamespace(record_slots=np.arange(m), record_names=tuple(f"u.y{j}" for j in range(m)),
                           text_record_names=())


def test_small_adds_become_full_chunks_and_a_large_block_goes_whole():
    n, m = 3 * CHUNK_POINTS + 4321, 3
    exp = Experiment(0.25, 1e-3, n)
    rows = np.random.default_rng(3).standard_normal((n + 1, m))
    sink = Chunks()
    rec = Recorder(_schedule(m), exp, [sink])
    rec.add(rows[:1])  # the first point, as the engines add it
    k = 1
    while k < CHUNK_POINTS + 700:  # the fused engine's 100-step chunks
        rec.add(rows[k:k + 100])
        k += 100
    row = rec.row()  # one point written in place, as the python engine does
    row[:] = rows[k]
    rec.commit()
    k += 1
    pending = k % CHUNK_POINTS
    big = 2 * CHUNK_POINTS + 10
    rec.add(rows[k:k + big])  # the buffer topped up, then the rest handed on whole
    k += big
    rec.add(rows[k:])
    result = rec.finish(None, "test")
    sizes = [len(t) for t in sink.time]
    assert sizes == [CHUNK_POINTS, CHUNK_POINTS, big - (CHUNK_POINTS - pending), n + 1 - k]
    assert sum(sizes) == n + 1 and sink.closed
    assert np.array_equal(np.concatenate(sink.values), rows)
    # t_k = t0 + k h, the bits of Experiment.times, whatever the chunking
    assert np.concatenate(sink.time).tobytes() == exp.times().tobytes()
    assert result.points == n + 1 and result.last_time == exp.time(n) and result.values.size == 0


def _system():
    comps = [toys.oscillator(), toys.spring()]
    links = [Link(E("plant", v), E("ctrl", v)) for v in ("q1", "q2", "dq1", "dq2")] + [
        Link(E("ctrl", v), E("plant", v)) for v in ("tau1", "tau2")]
    units = [InProcessUnit(c, n) for c, n in zip(comps, ["plant", "ctrl"])]
    record = [E("plant", "q1"), E("plant", "dq2"), E("ctrl", "tau1")]
    return units, build_schedule([UnitInterface.of(u) for u in units], links, "gauss_seidel", record)


@pytest.mark.parametrize("engine", ["python", "fused"])
def test_a_streamed_run_equals_the_run_in_memory(engine):
    exp = Experiment(0.0, 1e-3, CHUNK_POINTS + 1234)
    start = [{"m": 0.7, "q1_0": 0.25}, {"k": 5.0}]
    run = simulate if engine == "python" else FusedEngine().simulate
    units, s = _system()
    whole = run(units, s, exp, start)
    units, s = _system()
    sink = Chunks()
    streamed = run(units, s, exp, start, sinks=[sink])
    assert [len(t) for t in sink.time] == [CHUNK_POINTS, exp.n_steps + 1 - CHUNK_POINTS]
    assert np.concatenate(sink.values).tobytes() == whole.values.tobytes()
    assert np.concatenate(sink.time).tobytes() == whole.time.tobytes()
    assert streamed.points == len(whole.time) and np.ptp(whole.column("plant.q1")) > 1e-3


def test_background_hands_the_same_chunks_in_order_and_raises_the_sinks_error():
    from cosim.master.recording import Background

    rng = np.random.default_rng(5)
    chunks = [(np.arange(k, k + 50) * 1e-3, rng.standard_normal((50, 2))) for k in range(0, 5000, 50)]
    inner = Chunks()
    inner.bytes_written = 42
    bg = Background(inner, depth=1)
    reused = np.empty((50, 2))
    for t, v in chunks:
        reused[:] = v  # the caller reuses its array after the call, as the Recorder does
        bg.append(t, reused)
    bg.close()
    assert inner.closed and bg.bytes_written == 42
    assert np.array_equal(np.concatenate(inner.values), np.concatenate([v for _, v in chunks]))
    assert np.array_equal(np.concatenate(inner.time), np.concatenate([t for t, _ in chunks]))

    class Full(Chunks):
        def append(self, time, values):
            raise OSError("disk full")

    bg = Background(Full())
    bg.append(*chunks[0])
    with pytest.raises(OSError, match="disk full"):
        try:
            for t, v in chunks[1:]:  # raised by a later append or by close, never lost
                bg.append(t, v)
        finally:
            bg.close()
