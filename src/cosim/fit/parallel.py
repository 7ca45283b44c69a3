"""Experiments evaluated side by side in worker processes.

CasADi's Python calls hold the GIL (Python threads do not run them together) and its
thread map runs serially in this build, so a fit's experiments run in forked worker
processes: :class:`Workers` forks ``min(tasks, cores)`` children once, after the
problem is set up and its libraries compiled, so each child inherits the loaded
functions (nothing is pickled but ``z`` and the results). Task ``i`` runs in worker
``i % workers``. Where ``fork`` does not exist, or with one task or one core, the tasks
run in this process. The results are the same numbers either way.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import traceback
from typing import Callable, Sequence

__all__ = ["Workers", "cores"]


def cores() -> int:
    """The CPUs this process may run on."""
    if hasattr(os, "sched_getaffinity"):
        return len(os.sched_getaffinity(0))
    return os.cpu_count() or 1


def _serve(conn, tasks, mine) -> None:
    while True:
        try:
            msg = conn.recv()
        except EOFError:
            return
        if msg is None:
            return
        kind, z = msg
        try:
            conn.send(("ok", [tasks[i](kind, z) for i in mine]))
        except BaseException as exc:  # the parent raises it again
            conn.send(("error", f"{type(exc).__name__}: {exc}\n{traceback.format_exc()}"))


class Workers:
    """``map(kind, z) -> [task(kind, z) for task in tasks]``, the tasks spread over
    worker processes (module docstring)."""

    def __init__(self, tasks: Sequence[Callable], processes: int | None = None) -> None:
        self.tasks = list(tasks)
        n = min(len(self.tasks), processes if processes is not None else cores())
        self._conns, self._procs, self._owned = [], [], []
        if n < 2 or "fork" not in mp.get_all_start_methods():
            return
        ctx = mp.get_context("fork")
        for w in range(n):
            mine = list(range(w, len(self.tasks), n))
            parent, child = ctx.Pipe()
            p = ctx.Process(target=_serve, args=(child, self.tasks, mine), daemon=True)
            p.start()
            child.close()
            self._conns.append(parent)
            self._procs.append(p)
            self._owned.append(mine)

    @property
    def processes(self) -> int:
        return max(1, len(self._procs))

    def map(self, kind: str, z) -> list:
        if not self._procs:
            return [t(kind, z) for t in self.tasks]
        for c in self._conns:
            c.send((kind, z))
        out: list = [None] * len(self.tasks)
        errors = []
        for c, mine in zip(self._conns, self._owned):
            status, value = c.recv()
            if status == "ok":
                for i, v in zip(mine, value):
                    out[i] = v
            else:
                errors.append(value)
        if errors:
            raise RuntimeError(f"a fit worker failed: {errors[0]}")
        return out

    def close(self) -> None:
        for c in self._conns:
            try:
                c.send(None)
                c.close()
            except OSError:
                pass
        for p in self._procs:
            p.join(timeout=5)
            if p.is_alive():
                p.terminate()
        self._conns, self._procs, self._owned = [], [], []

    def __del__(self) -> None:
        try:
            self.close()
        except Exception:
            pass
