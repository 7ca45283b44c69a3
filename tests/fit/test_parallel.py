"""Worker processes give the results of the same tasks run here, in task order."""

import os

import numpy as np

from cosim.fit.parallel import Workers


def _task(i):
    def run(kind, z):
        return kind, i, float(np.sum(z) * (i + 1)), os.getpid()
    return run


def test_workers_equal_inline_and_keep_the_order():
    tasks = [_task(i) for i in range(3)]
    w = Workers(tasks, processes=2)
    try:
        got = w.map("jacobian", np.array([1.0, 2.0]))
        assert w.processes == 2
        assert [g[:3] for g in got] == [("jacobian", i, 3.0 * (i + 1)) for i in range(3)]
        assert {g[3] for g in got} != {os.getpid()}  # ran in the children
        assert got[0][3] == got[2][3] != got[1][3]   # task i in worker i % 2
    finally:
        w.close()
    inline = Workers(tasks, processes=1)
    assert [g[:3] for g in inline.map("jacobian", np.array([1.0, 2.0]))] == [g[:3] for g in got]
