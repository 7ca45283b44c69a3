"""Sweeps on Dask: a LocalCluster, a remote scheduler and worker, resume, failures, a
worker that dies, and rows that `cosim run --set` reproduces exactly."""

import json
import os
import socket
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest

from cosim.cli import main
from cosim.report.metrics import flatten
from cosim.sweep import load_sweep, run_sweep
from cosim.sweep.results import LOST
from cosim.sweep.tasks import run_task
from sweep_files import scenario_with_sweep

ONE_VARIANT = """
sweep:
  variants: [pd]
  samples: 2
  parameters:
    plant.m1: {relative: 0.1}
"""


def _table(folder):
    return pq.read_table(Path(folder) / "runs.parquet")


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    """The tiny sweep (2 variants x 2 grid points x 3 draws, 0.5 s) run twice: 1 worker
    with the default batches, 2 workers with batches of 2 runs."""
    folder = tmp_path_factory.mktemp("tiny")
    path = scenario_with_sweep(folder)
    scenario, spec = load_sweep(path)
    one = run_sweep(scenario, spec, folder / "one", workers=1)
    two = run_sweep(scenario, spec, folder / "two", workers=2, batch=2)
    return path, scenario, spec, one, two


def test_one_or_two_workers_give_the_same_table(tiny):
    path, scenario, spec, one, two = tiny
    a, b = _table(one.store.folder), _table(two.store.folder)
    assert one.executed == two.executed == len(a) == 12
    assert a.equals(b)
    assert (one.store.folder / "bands.parquet").read_bytes() == (two.store.folder / "bands.parquet").read_bytes()
    rows = a.to_pylist()
    assert {r["status"] for r in rows} == {"ok"} and all(r["end_time"] == 0.5 for r in rows)
    assert [r["variant"] for r in rows] == ["pd"] * 6 + ["cmac_smc"] * 6
    assert all(r["mse_A"] > 0 for r in rows)


def test_a_row_is_reproduced_by_cosim_run_with_its_values(tiny, tmp_path):
    path, scenario, spec, one, _ = tiny
    rows = _table(one.store.folder).to_pylist()
    params = [p.name for p in spec.parameters]
    for row in (rows[0], rows[10]):
        sets = [a for p in params for a in ("--set", f"{p}={row[p]!r}")]
        out = tmp_path / row["run_id"]
        assert main(["run", str(path), "--variant", row["variant"], *sets, "--out", str(out),
                     "--no-figures", "--quiet"]) == 0
        metrics = {k: v for (_, k), v in flatten(json.loads((out / "metrics.json").read_text())).items()}
        assert len(metrics) == 14 and metrics == {k: row[k] for k in metrics}  # exact


def test_a_rerun_skips_what_is_done(tiny):
    path, scenario, spec, _, two = tiny
    before = _table(two.store.folder)
    again = run_sweep(scenario, spec, two.store.folder, workers=1)
    assert (again.executed, again.skipped) == (0, 12)
    kept = before.slice(0, 9)  # as if killed after 9 runs
    pq.write_table(kept, two.store.folder / "runs.parquet")
    again = run_sweep(scenario, spec, two.store.folder, workers=1)
    assert (again.executed, again.skipped) == (3, 9)
    assert _table(two.store.folder).equals(before)


@pytest.mark.needs_cc
def test_the_c_engine_gives_the_fused_engines_rows(tiny, tmp_path):
    path, scenario, spec, one, _ = tiny
    text = path.read_text().replace("backend: auto ", "engine: c\nbackend: auto ", 1)
    text = text.replace("samples: 3", "samples: 1")
    c_path = tmp_path / "tiny_c.yaml"
    c_path.write_text(text)
    sc, sp = load_sweep(c_path)
    assert sc.engine == "c"
    res = run_sweep(sc, sp, tmp_path / "c", workers=2)
    fused = {(r["variant"], r["sample"]): r for r in _table(one.store.folder).to_pylist()}
    rows = _table(tmp_path / "c").to_pylist()
    assert res.executed == len(rows) == 4
    metrics = res.store.metrics
    for r in rows:
        f = fused[(r["variant"], 3 * (r["sample"] // 1))]  # grid point g: sample g (c) and 3 g (fused)
        assert r["status"] == "ok" and [r[m] for m in metrics] == [f[m] for m in metrics]


def test_failed_runs_are_rows_with_their_message_and_the_sweep_goes_on(tmp_path, capsys):
    path = scenario_with_sweep(tmp_path, """
sweep:
  variants: [pd]
  parameters:
    plant.L3: {grid: [0.127, 0.01]}     # 0.01 m: the loop cannot close
    controller.Kp: {grid: [105, 0]}
    controller.Kd: {grid: [0.525, 0]}   # no gains: the arm falls into a singularity
""", stop_time=1.0)
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--workers", "1", "--no-figures", "--quiet"]) == 1
    assert "cosim: sweep: 5 run(s) failed; see status and message in" in capsys.readouterr().err
    rows = {(r["plant.L3"], r["controller.Kp"], r["controller.Kd"]): r for r in _table(out).to_pylist()}
    assert len(rows) == 8
    assert rows[(0.127, 105.0, 0.525)]["status"] == "ok" and rows[(0.127, 0.0, 0.525)]["status"] == "ok"
    assert rows[(0.127, 105.0, 0.0)]["status"] == "ok"
    fell = rows[(0.127, 0.0, 0.0)]
    assert fell["status"] == "failed" and 0.5 < fell["end_time"] < 1.0
    assert "plant: step from t = " in fell["message"] and "singularity" in fell["message"]
    for key, r in rows.items():
        if key[0] == 0.01:
            assert r["status"] == "failed" and "five-bar loop cannot close" in r["message"]
    summary = (out / "summary.md").read_text()
    assert "pd: 3 ok, 5 failed" in summary and "five-bar loop cannot close" in summary


def test_a_worker_that_dies_is_retried_once_then_its_runs_fail(tmp_path):
    path = scenario_with_sweep(tmp_path, ONE_VARIANT)
    scenario, spec = load_sweep(path)
    marker = tmp_path / "died"

    def dies_once(*args, **kwargs):  # pickled by value: runs in the worker
        if not marker.exists():
            marker.write_text(str(os.getpid()))
            os._exit(3)
        return run_task(*args, **kwargs)

    res = run_sweep(scenario, spec, tmp_path / "once", workers=1, task=dies_once)
    assert marker.exists() and int(marker.read_text()) != os.getpid()
    assert [r["status"] for r in _table(tmp_path / "once").to_pylist()] == ["ok", "ok"]

    def always_dies(*args, **kwargs):
        os._exit(3)

    res = run_sweep(scenario, spec, tmp_path / "twice", workers=1, task=always_dies)
    rows = _table(tmp_path / "twice").to_pylist()
    assert [r["status"] for r in rows] == ["failed", "failed"]
    assert all(r["message"].startswith(f"{LOST} (twice): KilledWorker") for r in rows)
    res = run_sweep(scenario, spec, tmp_path / "twice", workers=1)  # lost runs are tried again
    assert res.executed == 2 and _table(tmp_path / "twice").equals(_table(tmp_path / "once"))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_a_remote_scheduler_and_worker_give_the_local_table(tiny, tmp_path):
    from distributed import Client

    path, scenario, spec, one, _ = tiny
    dask = str(Path(sys.executable).parent / "dask")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    logs = [open(tmp_path / f"{n}.log", "w") for n in ("scheduler", "worker")]
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                               "--no-dashboard"], stdout=logs[0], stderr=subprocess.STDOUT)]
    try:
        procs.append(subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--nworkers", "1",
                                       "--host", "127.0.0.1", "--no-dashboard"],
                                      stdout=logs[1], stderr=subprocess.STDOUT))
        with Client(address, timeout="30s") as c:
            c.wait_for_workers(1, timeout=60)
        res = run_sweep(scenario, spec, tmp_path / "remote", scheduler=address)
        assert res.executed == 12
        assert _table(tmp_path / "remote").equals(_table(one.store.folder))
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=20)
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait(timeout=10)
        for f in logs:
            f.close()


def test_ctrl_c_is_one_line_with_the_runs_saved_and_a_rerun_resumes(tmp_path):
    """SIGINT to the whole process group (what a terminal's Ctrl-C does) once the first
    runs are saved: one line, exit 130, and the rerun runs exactly the rest."""
    import signal

    path = scenario_with_sweep(tmp_path, ONE_VARIANT.replace("samples: 2", "samples: 60"))
    out = tmp_path / "out"
    cmd = [sys.executable, "-c", "import sys; from cosim.cli import main; sys.exit(main(sys.argv[1:]))",
           "sweep", str(path), "--out", str(out), "--workers", "1", "--batch", "2", "--no-figures"]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)
    deadline = time.monotonic() + 240
    while not (out / "runs.parquet").exists() and proc.poll() is None and time.monotonic() < deadline:
        time.sleep(0.05)
    assert proc.poll() is None, "the sweep ended before it could be interrupted"
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130
    saved = len(_table(out))
    assert 0 < saved < 60
    assert err.strip().splitlines() == [f"cosim: sweep interrupted: {saved} of 60 runs saved in {out}/; "
                                        "rerun the same command to resume"]
    scenario, spec = load_sweep(path)
    again = run_sweep(scenario, spec, out, workers=1)
    assert (again.skipped, again.executed) == (saved, 60 - saved)
    rows = _table(out).to_pylist()
    assert len(rows) == 60 and {r["status"] for r in rows} == {"ok"}


def test_a_metric_unit_of_another_dimension_is_refused_before_any_run(tmp_path):
    path = scenario_with_sweep(tmp_path)
    path.write_text(path.read_text().replace("unit: mrad^2}", "unit: mm}", 1))
    scenario, spec = load_sweep(path)
    with pytest.raises(ValueError, match=r"tiny.yaml:\d+: metrics.mse_A.unit: .*'mm'"):
        run_sweep(scenario, spec, tmp_path / "out")
    assert not (tmp_path / "out" / "runs.parquet").exists()  # nothing ran, nothing written


def test_ctrl_c_while_the_report_is_written_keeps_runs_and_report(tmp_path):
    """SIGINT just before summary.md is opened (the test hook of cosim.report.atomic):
    the summary, report.html and the run table are written whole, then exit 130 with one
    line; a rerun runs nothing and writes the same summary."""
    path = scenario_with_sweep(tmp_path, ONE_VARIANT)
    out = tmp_path / "out"
    cmd = [sys.executable, "-c", "import sys; from cosim.cli import main; sys.exit(main(sys.argv[1:]))",
           "sweep", str(path), "--out", str(out), "--workers", "1", "--no-figures", "--quiet"]
    env = {**os.environ, "COSIM_TEST_WRITE_SIGNAL": f"1 SIGINT {out / 'summary.md'}"}
    proc = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 130, proc.stderr
    assert proc.stderr.strip().splitlines() == [
        f"cosim: sweep interrupted: every run had finished; kept the runs and the report in {out}/"]
    first = (out / "summary.md").read_text()
    assert len(_table(out)) == 2 and (out / "report.html").stat().st_size > 0
    again = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    assert again.returncode == 0, again.stderr
    assert (out / "summary.md").read_text() == first
