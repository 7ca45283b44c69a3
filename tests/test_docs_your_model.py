"""docs/your-model.md: the worked example's commands run, in a temporary copy of
docs/examples/dc_motor/, through cosim.cli.main, and do what the page says."""

import csv
import re
import shlex
import shutil
from pathlib import Path

import numpy as np
import pytest

from cosim.cli import main
from cosim.logs import split_header

ROOT = Path(__file__).resolve().parents[1]
PAGE = (ROOT / "docs" / "your-model.md").read_text()


def _commands() -> list[list[str]]:
    block = re.search(r"```sh\n(.*?)```", PAGE, re.S).group(1)
    return [shlex.split(line) for line in block.splitlines() if line.strip()]


def _column(path: Path, name: str) -> np.ndarray:
    with open(path) as f:
        rows = list(csv.reader(f))
    k = [split_header(c)[0] for c in rows[0]].index(name)  # "motor.w [rad/s]" or "motor.w"
    return np.array([float(r[k]) for r in rows[1:] if r and r[0][:1].isdigit()])


@pytest.mark.needs_cc
def test_the_pages_commands_run_and_do_what_it_says(tmp_path, monkeypatch, capsys):
    folder = tmp_path / "dc_motor"
    shutil.copytree(ROOT / "docs" / "examples" / "dc_motor", folder,
                    ignore=shutil.ignore_patterns("__pycache__", "results*", "fmus"))
    project = tmp_path / "project_fmus"
    monkeypatch.setenv("COSIM_FMU_DIR", str(project))
    monkeypatch.chdir(folder)
    commands = _commands()
    assert [c[:2] for c in commands] == [["cosim", "run"], ["cosim", "run"], ["cosim", "build"],
                                        ["cosim", "linearize"], ["cosim", "run"]]
    outputs = []
    for argv in commands[:-1]:
        assert main(argv[1:] + (["--no-figures"] if argv[1] == "run" else [])) == 0, argv
        outputs.append(capsys.readouterr().out)
    # in-process (fused) and FMUs (c engine): the same recording; the speed on its set point
    w = _column(folder / "results" / "dc_motor.csv", "motor.w")
    np.testing.assert_array_equal(_column(folder / "results_fmu" / "dc_motor.csv", "motor.w"), w)
    assert w[-1] == pytest.approx(100.0, abs=1e-3)
    i = _column(folder / "results" / "dc_motor.csv", "motor.i")
    assert i[-1] == pytest.approx((1e-4 * 100 + 0.01) / 0.05, rel=1e-4)  # (b w + tau_l) / K
    # the FMUs beside the user, paths printed; nothing in the project's fmus/
    for p in (folder / "fmus" / "dc_motor.fmu", folder / "fmus" / "fmi3" / "dc_motor.fmu"):
        assert p.is_file() and str(p) in outputs[2]
    assert not project.exists()
    # linearised at the held speed: V = R i + K w; poles of the 2x2 electro-mechanical block
    lin = outputs[3]
    assert "V=5.4*" in lin and "equilibrium: NO" in lin  # theta still turns
    R, L, K, J, b = 1.0, 5e-3, 0.05, 1e-4, 1e-4
    poles = np.sort(np.linalg.eigvals([[-R / L, -K / L], [K / J, -b / J]]).real)
    for p in poles:
        assert f"{p:g}"[:6] in lin
    # the refused value: the line the page shows
    assert main(commands[-1][1:]) == 1
    err = capsys.readouterr().err.strip()
    assert err in PAGE and err.startswith("cosim: error: command line: --set motor.R=-1: motor.R:")
