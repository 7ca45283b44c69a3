"""The studies' shared output: CSV/markdown writers, assignments, exit codes, figure metadata."""

import matplotlib

matplotlib.use("Agg")

import math

import matplotlib.pyplot as plt
import pytest
from PIL import Image

from cosim.analysis.study_output import (
    StudyError,
    parse_assignments,
    run_study,
    save_figure,
    write_csv,
    write_markdown_report,
)
from cosim.errors import CosimError


def test_csv_keeps_full_precision_and_names_non_finite_values(tmp_path):
    path = tmp_path / "t.csv"
    write_csv(path, ["a", "b"], [[0.1 + 0.2, math.nan], [-math.inf, "x"]])
    assert path.read_text() == "a,b\n0.30000000000000004,nan\n-inf,x\n"


def test_markdown_report_escapes_bars(tmp_path):
    path = tmp_path / "t.md"
    write_markdown_report(path, "T", ["k", "v"], [["a|b", 1.23456]], preamble="why")
    assert path.read_text() == "# T\n\nwhy\n\n| k | v |\n|---|---|\n| a\\|b | 1.235 |\n"


def test_assignments_and_one_line_errors(capsys):
    assert parse_assignments(["mode=-1", " Lm1 =0.5"]) == {"mode": -1.0, "Lm1": 0.5}
    with pytest.raises(StudyError, match="--param must be NAME=NUMBER, got 'mode'"):
        parse_assignments(["mode"])
    assert issubclass(StudyError, CosimError) and issubclass(StudyError, ValueError)

    def fail():
        raise StudyError("bad n")

    assert run_study("toy", fail) == 1
    assert capsys.readouterr().err == "toy: error: bad n\n"
    assert run_study("toy", lambda: ["a.png"]) == 0
    assert capsys.readouterr().out == "wrote a.png\n"


def test_figures_carry_cosim_as_software_and_are_reproducible(tmp_path):
    files = []
    for name in ("a.png", "b.png"):
        fig, ax = plt.subplots()
        ax.plot([0, 1], [1, 0])
        save_figure(fig, tmp_path / name)
        plt.close(fig)
        files.append(tmp_path / name)
    assert files[0].read_bytes() == files[1].read_bytes()
    with Image.open(files[0]) as img:
        assert img.info.get("Software") == "cosim"
