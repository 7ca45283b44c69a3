"""`cosim run` interrupted: SIGKILL at any moment leaves the previous complete results
folder or the new complete one; Ctrl-C (SIGINT) keeps every finished variant and says
which were not run, and a Ctrl-C during the write lets it finish (exit 130). The run
streams into the staging folder, so a Ctrl-C at one of the operations before the write
(opening the staging folder or a variant's file) is a Ctrl-C while running.

The write is stopped deterministically at each of its file-system operations by the test
hook of :mod:`cosim.report.atomic` (:func:`arm_test_signal`), in a forked child that
runs the command line, with the atomic exchange and with the two-rename fallback."""

import itertools
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cosim.cli import main
from cosim.report.atomic import ResultsFolderError, arm_test_signal, recover, staging_folder
from test_run_cli import SHORT, _scenario

COSIM = [sys.executable, "-c", "import sys; from cosim.cli import main; sys.exit(main(sys.argv[1:]))"]
COMPARED = ("pd.csv", "cmac_sd.csv", "metrics.json", "table.txt")


def _contents(out: Path) -> dict[str, bytes]:
    return {n: (out / n).read_bytes() for n in COMPARED}


def test_sigkill_at_any_moment_leaves_one_complete_folder(tmp_path):
    path = _scenario(tmp_path, SHORT.replace("stop_time: 0.2", "stop_time: 1.0"))
    out, ref = tmp_path / "out", tmp_path / "ref"
    base = [*COSIM, "run", str(path), "--quiet", "--engine", "fused"]
    subprocess.run([*base, "--out", str(out)], check=True, timeout=300)
    subprocess.run([*base, "--out", str(ref), "--set", "disturbance.t_on=0.5"], check=True, timeout=300)
    old, new = _contents(out), _contents(ref)
    assert old != new
    seen = set()
    for delay in (0.3, 0.8, 1.3, 1.8, 2.3, 2.8, 3.5, 5.0):
        proc = subprocess.Popen([*base, "--out", str(out), "--set", "disturbance.t_on=0.5"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        time.sleep(delay)
        proc.kill()
        proc.wait(timeout=60)
        now = _contents(out)
        assert now in (old, new), f"a mix after a kill at {delay} s"
        json.loads((out / "run.json").read_text())  # whole
        seen.add("new" if now == new else "old")
        if now == new:  # put the old folder back for the next try
            subprocess.run([*base, "--out", str(out)], check=True, timeout=300)
    leftovers = [p.name for p in tmp_path.iterdir() if p.name.startswith(".out.")]
    subprocess.run([*base, "--out", str(out)], check=True, timeout=300)
    assert not [p.name for p in tmp_path.iterdir() if p.name.startswith(".out.")]  # stale staging removed
    assert "old" in seen, (seen, leftovers)


def test_sigint_keeps_finished_variants_and_names_the_rest(tmp_path):
    text = SHORT.replace("stop_time: 0.2", "stop_time: 20.0")  # about 1.5 s a variant
    text = text.replace("variants:\n", "variants:\n  rbf:\n    label: RBF\n    components: {controller: {component: rbf}}\n")
    path = _scenario(tmp_path, text)
    out = tmp_path / "out"
    proc = subprocess.Popen([*COSIM, "run", str(path), "--out", str(out), "--engine", "python", "--no-figures"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    lines = []
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline:
        line = proc.stderr.readline()
        lines.append(line)
        if "100.0%" in line:  # the first variant finished (one progress line each off a terminal)
            break
    time.sleep(0.5)  # into the second variant
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130
    last = err.strip().splitlines()[-1]
    first = lines[-1].split()[0]
    rest = [v for v in ("rbf", "pd", "cmac_sd") if v != first]
    assert first == "rbf"
    assert last == f"cosim: interrupted: not run: {', '.join(rest)}; kept rbf in {out}/"
    assert sorted(p.name for p in out.iterdir()) == ["metrics.json", "rbf.csv", "report.html", "run.json", "table.txt"]
    info = json.loads((out / "run.json").read_text())
    assert info["not_run"] == rest and list(info["variants"]) == ["rbf"]


def test_a_folder_with_other_files_is_not_replaced(tmp_path):
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.docx").write_text("x")
    with pytest.raises(ResultsFolderError, match=r"mine: holds what a results folder does not \(notes.docx\)"):
        staging_folder(tmp_path / "mine")
    (tmp_path / "file").write_text("x")
    with pytest.raises(ResultsFolderError, match="exists and is not a folder"):
        staging_folder(tmp_path / "file")
    dead = tmp_path / f".res.staging-{2 ** 22 + 17}"  # no such process
    dead.mkdir()
    stage = staging_folder(tmp_path / "res")
    assert not dead.exists() and stage.name == f".res.staging-{os.getpid()}"


def _fork_cosim(argv, n: int, signame: str, out: Path, err: Path, two_renames: bool) -> int:
    """``cosim ARGV`` in a forked child that sends itself ``signame`` just before its
    ``n``-th file-system operation on ``out`` (or its staging/aside siblings); its exit
    status (minus the signal number when killed)."""
    pid = os.fork()
    if pid == 0:  # the child: never returns into pytest
        code = 70
        try:
            signal.signal(signal.SIGINT, signal.default_int_handler)
            signal.signal(signal.SIGTERM, signal.SIG_DFL)
            if two_renames:
                os.environ["COSIM_TEST_NO_EXCHANGE"] = "1"
            sys.stderr = open(err, "w", encoding="utf-8")
            arm_test_signal(n, signame, out)
            code = main(argv)
            sys.stderr.flush()
        finally:
            os._exit(code)
    return os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1])


@pytest.mark.parametrize("two_renames", [False, True], ids=["exchange", "two-renames"])
@pytest.mark.parametrize("signame", ["SIGKILL", "SIGINT"])
def test_a_signal_at_every_step_of_the_write(tmp_path, signame, two_renames):
    """SIGKILL before any one file operation of the write leaves exactly the old complete
    folder or the new one (with two renames the old one may be left aside, and is put
    back); SIGINT there lets the write finish: exit 130, the new folder, one line."""
    path = _scenario(tmp_path)
    out, ref, keep = tmp_path / "out", tmp_path / "ref", tmp_path / "keep"
    base = ["run", str(path), "--quiet", "--no-figures", "--engine", "fused"]
    change = ["--set", "disturbance.t_on=0.1"]
    assert main([*base, "--out", str(out)]) == 0
    assert main([*base, *change, "--out", str(ref)]) == 0
    shutil.copytree(out, keep)
    old, new = _contents(out), _contents(ref)
    assert old != new
    files = sorted(p.name for p in ref.iterdir())
    seen = []
    for n in itertools.count(1):
        err = tmp_path / f"err-{n}.txt"
        code = _fork_cosim([*base, *change, "--out", str(out)], n, signame, out, err, two_renames)
        if code == 0:  # past the write's last operation: the hook did not fire
            break
        assert n < 200, "the hook fires on every operation"
        if signame == "SIGKILL":
            assert code == -signal.SIGKILL
            if not out.exists():  # killed between the two renames: the old folder is aside
                assert two_renames, f"no results folder after a kill before operation {n}"
                assert recover(out)
                seen.append("aside")
            now = _contents(out)
            assert now in (old, new), f"a mix after a kill before operation {n}"
            assert sorted(p.name for p in out.iterdir()) == files
            json.loads((out / "run.json").read_text())  # whole
            seen.append("new" if now == new else "old")
        else:
            assert code == 130, err.read_text()
            last = err.read_text().strip().splitlines()[-1]
            if last.startswith("cosim: interrupted: not run:"):
                # the run streams into the staging folder: a Ctrl-C at one of its operations
                # before the write is a Ctrl-C while running (finished variants kept)
                if last == "cosim: interrupted: not run: pd, cmac_sd; nothing finished":
                    assert _contents(out) == old
                    seen.append("running, nothing finished")
                else:
                    assert last == f"cosim: interrupted: not run: cmac_sd; kept pd in {out}/", last
                    assert (out / "pd.csv").read_bytes() == new["pd.csv"] and not (out / "cmac_sd.csv").exists()
                    assert json.loads((out / "run.json").read_text())["not_run"] == ["cmac_sd"]
                    seen.append("running, pd kept")
            else:
                assert last == f"cosim: interrupted: every variant had finished; kept pd, cmac_sd in {out}/"
                assert _contents(out) == new and sorted(p.name for p in out.iterdir()) == files
                seen.append("new")
        if (out / "pd.csv").read_bytes() == new["pd.csv"]:  # the old folder back for the next point
            shutil.rmtree(out)
            shutil.copytree(keep, out)
    # the kills landed inside the write: before it began, and after the new folder was in
    assert n > len(files) + 2, n
    if signame == "SIGKILL":
        assert "old" in seen and "new" in seen and ("aside" in seen) == two_renames, seen
    else:
        assert {"running, nothing finished", "running, pd kept", "new"} <= set(seen), seen
    assert _contents(out) == new
    assert not [p.name for p in tmp_path.iterdir() if p.name.startswith(".out.")]  # nothing left beside
