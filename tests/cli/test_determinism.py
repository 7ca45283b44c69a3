"""The same scenario gives bit-identical CSVs and metrics in separate processes, on each
engine, and the engines agree with each other byte for byte."""

import subprocess
import sys

import pytest

from test_run_cli import SHORT, _scenario

COSIM = [sys.executable, "-c", "import sys; from cosim.cli import main; sys.exit(main(sys.argv[1:]))"]
FILES = ("pd.csv", "cmac_sd.csv", "metrics.json", "table.txt")


@pytest.mark.needs_cc
def test_bit_identical_across_processes_and_engines(tmp_path):
    path = _scenario(tmp_path, SHORT.replace("backend: inprocess\n", ""))
    got = {}
    for engine in ("fused", "c", "python"):
        for k in range(2):
            out = tmp_path / f"{engine}{k}"
            subprocess.run([*COSIM, "run", str(path), "--out", str(out), "--engine", engine, "--quiet",
                            "--no-figures"], check=True, timeout=300)
            got[(engine, k)] = {f: (out / f).read_bytes() for f in FILES}
    first = got[("fused", 0)]
    assert all(v == first for v in got.values())
    assert len(first["pd.csv"].splitlines()) == 202
