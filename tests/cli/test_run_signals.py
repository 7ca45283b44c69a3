"""`cosim run` interrupted: SIGKILL at any moment leaves the previous complete results
folder or the new complete one; Ctrl-C (SIGINT) keeps every finished variant and says
which were not run."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from cosim.report.atomic import ResultsFolderError, staging_folder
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
