"""`cosim run --checkpoint-every S` and `cosim run --resume DIR`: a run killed (SIGKILL) or
interrupted (SIGINT) part way goes on from its latest checkpoint and leaves the bytes of an
uninterrupted run; what cannot be checkpointed or resumed is one line naming why."""

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cosim.cli import main

ROOT = Path(__file__).resolve().parents[2]
UNCERTAIN = ROOT / "scenarios" / "uncertain.yaml"
# 40 s of cmac_sd (40,001 points, fused engine): a few seconds, checkpoints every 2 s
RUN = [str(UNCERTAIN), "--variant", "cmac_sd", "--stop-time", "40", "--no-figures", "--quiet"]


def _started(argv, cwd: Path) -> subprocess.Popen:
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    code = "import sys; from cosim.cli import main; sys.exit(main(sys.argv[1:]))"
    return subprocess.Popen([sys.executable, "-c", code, "run", *argv], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _after_checkpoints(proc: subprocess.Popen, folder: Path, n: int, timeout: float = 120.0) -> None:
    """Wait until ``folder`` holds a checkpoint of at least the n-th interval."""
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        files = sorted(folder.glob("checkpoint-*.ckpt")) if folder.is_dir() else []
        if files and int(files[-1].stem.split("-")[1]) >= n * 2000:
            return
        if proc.poll() is not None:
            pytest.fail(f"the run ended before its checkpoint {n}: {proc.stderr.read()}")
        time.sleep(0.005)
    pytest.fail("no checkpoint written")


@pytest.mark.needs_cc
@pytest.mark.parametrize("how, fmt", [(signal.SIGKILL, "parquet"), (signal.SIGINT, "csv")])
def test_killed_run_resumes_to_the_bytes_of_an_uninterrupted_one(tmp_path, monkeypatch, capsys, how, fmt):
    monkeypatch.chdir(tmp_path)
    argv = [*RUN, "--format", fmt]
    assert main(["run", *argv, "--out", "whole"]) == 0
    proc = _started([*argv, "--out", "cut", "--checkpoint-every", "2"], tmp_path)
    _after_checkpoints(proc, tmp_path / "cut.running" / "checkpoints", 3)
    proc.send_signal(how)
    _, err = proc.communicate(timeout=60)
    if how == signal.SIGINT:
        assert proc.returncode == 130 and "cosim run --resume cut" in err, err
    assert not (tmp_path / "cut").exists() and (tmp_path / "cut.running" / "resume.json").exists()
    capsys.readouterr()
    assert main(["run", "--resume", "cut"]) == 0, capsys.readouterr().err
    assert not (tmp_path / "cut.running").exists()
    for name in (f"cmac_sd.{fmt}", "metrics.json", "table.txt"):
        assert (tmp_path / "cut" / name).read_bytes() == (tmp_path / "whole" / name).read_bytes(), name


def _one_line_error(argv, capsys, status=1) -> str:
    capsys.readouterr()
    assert main(argv) == status
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    return err.strip()


def test_checkpoints_are_of_one_variant(tmp_path, capsys):
    line = _one_line_error(["run", str(UNCERTAIN), "--out", str(tmp_path / "o"), "--checkpoint-every", "1",
                            "--no-figures", "--quiet"], capsys, 2)
    assert line == ("cosim: error: --checkpoint-every: checkpoints are of one run; choose one variant with "
                    "--variant (this run has cmac_sd, cmac_smc, rbf, pd)")
    assert not (tmp_path / "o.running").exists()


def test_resume_needs_a_run_to_continue(tmp_path, capsys):
    line = _one_line_error(["run", "--resume", str(tmp_path / "nothing")], capsys)
    assert line.startswith(f"cosim: error: --resume {tmp_path / 'nothing'}: no run with checkpoints to continue")
    line = _one_line_error(["run", str(UNCERTAIN), "--resume", str(tmp_path)], capsys)
    assert "give no scenario file" in line


@pytest.mark.needs_cc
def test_a_left_run_is_not_overwritten_and_a_changed_scenario_not_resumed(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    scenario = tmp_path / "u.yaml"
    scenario.write_text(UNCERTAIN.read_text())
    argv = [str(scenario), "--variant", "pd", "--stop-time", "40", "--no-figures", "--quiet",
            "--out", "r", "--checkpoint-every", "2"]
    proc = _started(argv, tmp_path)
    _after_checkpoints(proc, tmp_path / "r.running" / "checkpoints", 1)
    proc.send_signal(signal.SIGKILL)
    proc.communicate(timeout=60)
    line = _one_line_error(["run", *argv], capsys)
    assert line == (f"cosim: error: {Path('r.running')}: a run with checkpoints was left here; continue it "
                    f"with cosim run --resume r, or remove r.running to start anew")
    scenario.write_text(scenario.read_text() + "\n# edited\n")
    line = _one_line_error(["run", "--resume", "r"], capsys)
    assert "scenario sha256 was" in line and "cannot be resumed (start it anew)" in line
