"""`cosim sweep` end to end on a tiny sweep: the files, the short terminal summary, the baseline key."""

import pytest

from cosim.cli import main
from cosim.sweep import load_sweep
from cosim.sweep.design import sweep_variants
from cosim.sweep.summary import SHORT_LINES
from cosim.scenario.located import ScenarioError
from sweep_files import TINY_SWEEP, scenario_with_sweep


def test_a_sweep_writes_the_overview_in_each_format_and_prints_a_short_summary(tmp_path, capsys):
    path = scenario_with_sweep(tmp_path, TINY_SWEEP.replace("variants: [pd, cmac_smc]",
                                                            "variants: [pd, cmac_smc]\n  baseline: cmac_smc"))
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out), "--workers", "1", "--figure-format", "png,svg",
                 "--dpi", "40"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) <= SHORT_LINES
    assert lines[0].startswith("Sweep of tiny: 6 samples x 2 variants, 12 ok, 0 failed (12 runs now")
    assert any(l.startswith("  e_A: ") and " > " in l and "this order in" in l for l in lines)
    assert any(l.startswith("against cmac_smc, |e_A|") for l in lines)
    assert lines[-1].startswith(f"results in {out}/ (summary.md, overview.png, overview.svg, bands.png")
    for name in ("overview", "bands", "sensitive"):
        assert (out / f"{name}.png").stat().st_size > 1000 and (out / f"{name}.svg").is_file()
    assert not list(out.glob("scatter_*")) and not (out / "distributions.png").exists()
    text = (out / "summary.md").read_text()
    assert "## Paired differences against cmac_smc" in text and "### mse_A (mrad^2)" in text


def test_the_baseline_must_be_one_of_the_sweeps_variants(tmp_path):
    path = scenario_with_sweep(tmp_path, TINY_SWEEP.replace("variants: [pd, cmac_smc]",
                                                            "variants: [pd, cmac_smc]\n  baseline: rbf"))
    scenario, spec = load_sweep(path)
    with pytest.raises(ScenarioError, match=r"tiny.yaml:\d+.*sweep.baseline.*'rbf' is not one of the sweep's "
                                            r"variants: pd, cmac_smc"):
        sweep_variants(scenario, spec)


def test_bad_figure_formats_and_dpi_are_refused_on_the_command_line(tmp_path, capsys):
    for bad, message in ((["--figure-format", "png,gif"], "--figure-format: 'gif' is not one of png, svg, pdf"),
                         (["--dpi", "0"], "--dpi: expected a positive number of dots per inch (< 10000), got '0'")):
        with pytest.raises(SystemExit):
            main(["sweep", str(tmp_path / "x.yaml"), *bad])
        assert message in capsys.readouterr().err  # the same words as cosim run's
