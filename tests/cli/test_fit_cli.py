"""`cosim fit` in-process: every file written and usable, warnings on stderr, and a bad
section refused with one line and exit status 1."""

import json
import re

import pytest

from cosim.cli import main
from cosim.scenario import load_scenario
from toy_fit_system import FIT_SECTION, TOY_SCENARIO, toy_fit_folder


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    path = toy_fit_folder(tmp_path_factory.mktemp("fit_cli"))
    return path.parent


def test_writes_everything_and_the_parameter_file_is_usable(folder, capsys):
    out, js = folder / "out", folder / "single.json"
    assert main(["fit", str(folder / "fit.yaml"), "--out", str(out), "--json", str(js), "--starts", "1"]) == 0
    printed = capsys.readouterr()
    assert re.search(r"plant\.c +=", printed.out) and "validation check/plant.x:" in printed.out and printed.err == ""
    doc = json.loads((out / "fit.json").read_text())
    assert json.loads(js.read_text())["estimates"] == doc["estimates"]
    for key in ("estimates", "std_errors", "correlation", "fit_percent", "validation", "evaluations", "wall_s",
                "cost", "starts", "warnings"):
        assert key in doc, key
    assert len(doc["starts"]) == 1 and doc["warnings"] == []
    assert {p.name for p in (out / "figures").iterdir()} == {"sines.png", "check.png"}
    # a scenario including the parameter file runs with the estimates
    (folder / "uses.yaml").write_text(TOY_SCENARIO.format(stop=1.0, step=0.001)
                                      + "parameter_files: [out/parameters.yaml]\n")
    s = load_scenario(folder / "uses.yaml")
    plant = {u.name: u for u in s.units_of(s.comparison()[0])}["plant"]
    assert dict(plant.parameters)["c"] == doc["estimates"]["plant.c"]
    assert dict(plant.parameters)["k"] == doc["estimates"]["plant.k"]


def test_unidentifiable_parameters_are_warned_on_stderr(tmp_path, capsys):
    section = FIT_SECTION.replace("    plant.k: {relative: 3, log: true}\n",
                                  "    forcing.a: {relative: 4, log: true}\n    forcing.b: {relative: 4, log: true}\n")
    path = toy_fit_folder(tmp_path, section=section, stop=1.0)
    assert main(["fit", str(path), "--out", str(tmp_path / "out"), "--starts", "1", "--no-figures", "--quiet"]) == 0
    err = capsys.readouterr().err
    assert "cosim: warning: forcing.a and forcing.b: correlation -1.0000" in err, err
    doc = json.loads((tmp_path / "out" / "fit.json").read_text())
    assert any("forcing.a and forcing.b" in w for w in doc["warnings"])
    assert not (tmp_path / "out" / "figures").exists()


@pytest.mark.parametrize("old, new, message", [
    ("  starts: 2", "  starts: two", r"fit.yaml:\d+: fit.starts: expected a number"),
    ("plant.c: {bounds", "plant.cc: {bounds", r"fit.yaml:\d+: fit.parameters.plant.cc: experiment 'sines'"),
    ("log: sines.csv", "log: nowhere.csv", r"fit.yaml:\d+: fit.experiments.sines: log .*nowhere.csv not found"),
])
def test_a_bad_section_is_one_line_and_exit_1(folder, tmp_path, capsys, old, new, message):
    text = (folder / "fit.yaml").read_text()
    assert old in text
    (folder / "fit_bad.yaml").write_text(text.replace(old, new, 1))
    try:
        code = main(["fit", str(folder / "fit_bad.yaml"), "--out", str(tmp_path / "o")])
    finally:
        (folder / "fit_bad.yaml").unlink()
    err = capsys.readouterr().err
    assert code == 1 and "Traceback" not in err and err.count("\n") == 1, err
    assert err.startswith("cosim: error: ") and re.search(message.replace("fit.yaml", "fit_bad.yaml"), err), err
    assert not (tmp_path / "o").exists()


def test_no_section_and_bad_options(folder, capsys):
    (folder / "plain.yaml").write_text(TOY_SCENARIO.format(stop=1.0, step=0.001))
    assert main(["fit", str(folder / "plain.yaml")]) == 1
    assert "no 'fit:' section" in capsys.readouterr().err
    assert main(["fit", str(folder / "fit.yaml"), "--starts", "0"]) == 1
    assert "--starts: expected a whole number >= 1" in capsys.readouterr().err
    assert main(["fit", str(folder / "fit.yaml"), "--variant", "nope"]) == 1
    assert "no variant 'nope'" in capsys.readouterr().err


def test_finite_difference_iterations_reach_the_exact_fits_optimum(folder, capsys):
    """--jacobian 2-point: scipy's differences drive the iterations; the same optimum, and
    the standard errors still from the exact Jacobian at it."""
    docs = {}
    for jac in ("exact", "2-point"):
        js = folder / f"{jac}.json"
        assert main(["fit", str(folder / "fit.yaml"), "--out", str(folder / jac), "--json", str(js),
                     "--starts", "1", "--no-figures", "--quiet", "--jacobian", jac]) == 0
        docs[jac] = json.loads(js.read_text())
    capsys.readouterr()
    assert docs["2-point"]["jacobian"] == "2-point"
    # the iterations took no exact Jacobian, and the differences cost residual evaluations
    assert docs["2-point"]["evaluations"]["jacobians"] == 0 < docs["exact"]["evaluations"]["jacobians"]
    assert docs["2-point"]["evaluations"]["residuals"] > docs["exact"]["evaluations"]["residuals"]
    for name, value in docs["exact"]["estimates"].items():
        std = docs["exact"]["std_errors"][name]
        assert abs(docs["2-point"]["estimates"][name] - value) < 0.01 * std, name
        assert docs["2-point"]["std_errors"][name] == pytest.approx(std, rel=1e-3), name
    with pytest.raises(SystemExit) as exc:  # argparse's usage error
        main(["fit", str(folder / "fit.yaml"), "--jacobian", "complex"])
    assert exc.value.code == 2 and "--jacobian" in capsys.readouterr().err
