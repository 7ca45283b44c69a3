"""cosim tune: the section and parameter files, exact gradients of the objective against
central differences (the raw function's and the scaled one the optimiser gets), fewer
evaluations than Nelder-Mead, convergence through non-smooth loops (a saturating PD, cmac_smc's
sign) against a dense scan, constraints, and the command line's files checked by
running them."""

import json
from pathlib import Path

import numpy as np
import pytest

from cosim.cli import main
from cosim.scenario import ScenarioError, load_scenario, run_scenario
from cosim.tune.optimise import derivative_free, tune
from cosim.tune.problem import QUICK_COMPILE_STEPS, TuneError, tune_problem

ROOT = Path(__file__).resolve().parents[2]
TUNE = """
tune:
  objective: {mse_A: 1.0e6, mse_B: 1.0e6, chattering_A: 1.0e-3, chattering_B: 1.0e-3}
  evaluations: 25
  parameters:
    pd:
      controller.Kp: {relative: 10, log: true}
      controller.Kd: {bounds: [0.1, 2.0]}
    cmac_smc:
      controller.K: {bounds: [0.05, 2.0], log: true}
"""


@pytest.fixture(scope="module")
def short(tmp_path_factory):
    """nominal.yaml cut to 0.4 s with a tune section (pd: 2 gains, cmac_smc: K)."""
    text = (ROOT / "scenarios" / "nominal.yaml").read_text().replace("stop_time: 10.0", "stop_time: 0.4")
    text = text.replace("\nmetrics:\n", TUNE + "\nmetrics:\n")
    path = tmp_path_factory.mktemp("tune") / "short.yaml"
    path.write_text(text)
    return path


def test_section_and_objective_metric(short):
    s = load_scenario(short)
    assert s.tune.objective == (("mse_A", 1e6), ("mse_B", 1e6), ("chattering_A", 1e-3), ("chattering_B", 1e-3))
    assert [p.name for p in s.tune.parameters_of("pd")] == ["controller.Kp", "controller.Kd"]
    assert s.metrics.names()[-1] == "objective"
    (run,) = run_scenario(s, only=("pd",))
    from cosim.report import metric_row

    row = metric_row(s.metrics, run.recording)
    assert row["objective"] == pytest.approx(1e6 * (row["mse_A"] + row["mse_B"])
                                             + 1e-3 * (row["chattering_A"] + row["chattering_B"]), rel=1e-15)


@pytest.mark.parametrize("old, new, key, message", [
    ("{mse_A: 1.0e6,", "{mse_Z: 1.0e6,", "tune.objective.mse_Z", "no metric 'mse_Z' (metrics: e_A, mse_A,"),
    ("{relative: 10, log: true}", "{relative: 1, log: true}", "tune.parameters.pd.controller.Kp.relative",
     "must exceed 1"),
    ("{bounds: [0.1, 2.0]}", "{bounds: [2.0, 0.1]}", "tune.parameters.pd.controller.Kd.bounds",
     "upper must exceed lower"),
    ("{bounds: [0.05, 2.0], log: true}", "{bounds: [-1, 2.0], log: true}",
     "tune.parameters.cmac_smc.controller.K.bounds", "log scale needs positive bounds"),
    ("  evaluations: 25", "  evaluations: 2.5", "tune.evaluations", "expected a whole number"),
    ("  evaluations: 25", "  combine: best", "tune.combine", "'best' is not one of sum, worst"),
    ("{relative: 10, log: true}", "{relative: 10, bounds: [1, 2]}", "tune.parameters.pd.controller.Kp",
     "exactly one of"),
])
def test_section_errors_are_one_line_with_file_line_key(short, tmp_path, old, new, key, message):
    path = tmp_path / "bad.yaml"
    path.write_text(short.read_text().replace(old, new, 1))
    with pytest.raises(ScenarioError) as exc:
        load_scenario(path)
    text = str(exc.value)
    assert "\n" not in text and f"bad.yaml:" in text and f": {key}: " in text and message in text, text


def test_parameter_files_apply_to_their_variant_and_set_wins(short, tmp_path):
    (tmp_path / "pd.yaml").write_text("controller.Kp: 40.0\ncontroller.Kd: 0.3\n")
    text = short.read_text().replace("    components: {controller: {component: pd}}\n",
                                     "    components: {controller: {component: pd}}\n    parameter_files: [pd.yaml]\n")
    path = tmp_path / "with_file.yaml"
    path.write_text(text)
    s = load_scenario(path)
    units = {u.name: u for u in s.units_of(s.variant("pd"))}
    assert dict(units["controller"].parameters) == {"Kp": 40.0, "Kd": 0.3}
    assert dict({u.name: u for u in s.units_of(s.variant("rbf"))}["controller"].parameters) == {}
    from cosim.scenario.overrides import with_overrides

    s2 = with_overrides(s, ["controller.Kp=50"])
    assert dict({u.name: u for u in s2.units_of(s2.variant("pd"))}["controller"].parameters)["Kp"] == 50.0
    (tmp_path / "pd.yaml").write_text("robot.Kp: 40.0\n")
    s = load_scenario(path)
    with pytest.raises(ScenarioError, match=r"pd.yaml:1: robot.Kp: no component called 'robot' in variant 'pd'"):
        run_scenario(s, only=("pd",))
    (tmp_path / "pd.yaml").write_text("controller.Kp: fast\n")
    with pytest.raises(ScenarioError, match=r"pd.yaml:1: controller.Kp: expected a number"):
        load_scenario(path)


def test_gradient_equals_central_differences(short):
    problem = tune_problem(load_scenario(short), "pd")
    z = problem.nominal_z() + np.array([-0.3, 0.0])  # Kp 78: not saturating at the start
    J, J_cases, g, failed, dJ, dg = (np.asarray(o, dtype=float).ravel() for o in problem.function()(z))
    fwd = problem.forward()
    assert float(fwd(z)[0]) == pytest.approx(J[0], rel=1e-13) and not failed.any()
    for i in range(len(z)):
        d = 1e-6
        zp, zm = z.copy(), z.copy()
        zp[i] += d
        zm[i] -= d
        fd = (float(fwd(zp)[0]) - float(fwd(zm)[0])) / (2 * d)
        assert dJ[i] == pytest.approx(fd, rel=1e-5), problem.names[i]


def _scan(problem, points):
    fwd = problem.forward()
    lo, hi = problem.bounds_z()[0]
    zs = np.linspace(lo, hi, points)
    return min(float(fwd(np.array([z]))[0]) for z in zs)


def test_converges_through_a_saturating_switching_loop(short):
    """cmac_smc's K sign(s) and the torque limit: the gradient is that of the branch taken;
    L-BFGS-B from the nominal K still ends at least as low as a 41-point scan of K."""
    problem = tune_problem(load_scenario(short), "cmac_smc")
    result = tune(problem, starts=1, evaluations=25)
    assert result.objective_final < result.objective_initial
    assert result.objective_final <= _scan(problem, 41) * (1 + 1e-3)
    lo, hi = problem.free[0].lower, problem.free[0].upper
    assert lo <= result.parameters["controller.K"] <= hi


def test_the_gradient_the_optimiser_receives_equals_differences_of_what_it_minimises(short):
    """scipy gets ``_Counted``: the objective and its gradient in y = z / scale (log
    parameters z = log p). Both chain-rule factors, dp/dz = p and dz/dy = scale, must be
    in the gradient it is given; central differences of the value it is given check that
    (Kp is log, scale 0.25; Kd linear, scale 0.19: a factor dropped is off 4 or 5 times)."""
    from cosim.tune.optimise import _Counted

    problem = tune_problem(load_scenario(short), "pd")
    seen, plain = _Counted(problem, 10), _Counted(problem, 10, gradient=False)
    assert not np.allclose(seen.scale, 1.0)
    y = seen.y_of(problem.nominal_z() + np.array([-0.3, 0.0]))  # Kp 78: not saturating
    value, grad = seen(y)
    assert value == plain(y)
    for i in range(len(y)):
        d = 1e-5  # measured: agreement 1e-8 (Kp), 7e-8 (Kd); 1e-6 is rounding-limited on Kd
        yp, ym = y.copy(), y.copy()
        yp[i] += d
        ym[i] -= d
        fd = (plain(yp) - plain(ym)) / (2 * d)
        assert grad[i] == pytest.approx(fd, rel=1e-6), problem.names[i]


def test_exact_gradients_reach_the_best_in_fewer_evaluations_than_nelder_mead(short):
    """From the same nominal point, L-BFGS-B with the exact gradient stops at its best
    within 25 evaluations; Nelder-Mead, given twice that, needs more to reach it
    (measured: 14 against 23; Powell does not reach it in 25)."""
    problem = tune_problem(load_scenario(short), "pd")
    result = tune(problem, starts=2, evaluations=25)
    assert result.objective_final < 0.5 * result.objective_initial
    assert len(result.starts) == 2 and result.evaluations <= 2 * 25 + 2
    first = result.starts[0]  # from the nominal point, as Nelder-Mead starts
    assert first["outcome"] == "best" and first["evaluations"] <= 25
    nm = derivative_free(problem, result.objective_final, 2 * 25, "Nelder-Mead")
    print(f"L-BFGS-B: {first['evaluations']} evaluations; Nelder-Mead reached it after {nm['reached_after']}")
    assert nm["reached_after"] is None or nm["reached_after"] > first["evaluations"]


def test_a_constraint_is_held(short, tmp_path):
    text = short.read_text().replace("  evaluations: 25\n", "  evaluations: 25\n  constraints: {rms_tau_A: {max: 0.12}}\n")
    path = tmp_path / "constrained.yaml"
    path.write_text(text)
    free = tune(tune_problem(load_scenario(short), "pd"), starts=1, evaluations=25)
    problem = tune_problem(load_scenario(path), "pd")
    held = tune(problem, starts=1, evaluations=25)
    assert held.method == "SLSQP"
    g = np.asarray(problem.forward()(problem.z_of(list(held.parameters.values())))[2]).ravel()
    assert g[0] <= 0.12 * (1 + 1e-6)
    assert held.objective_final >= free.objective_final * (1 - 1e-6)


def test_command_line_files_reproduce_the_objective(short, tmp_path, capsys):
    out = tmp_path / "tuned"
    assert main(["tune", str(short), "--variant", "pd", "--out", str(out), "--evaluations", "10"]) == 0
    assert "pd: objective" in capsys.readouterr().out
    doc = json.loads((out / "pd.json").read_text())
    assert set(doc) >= {"variant", "objective_initial", "objective_final", "parameters", "evaluations", "wall_s"}
    text = short.read_text().replace("    components: {controller: {component: pd}}\n",
                                     f"    components: {{controller: {{component: pd}}}}\n    parameter_files: [{out / 'pd.yaml'}]\n")
    path = tmp_path / "check.yaml"
    path.write_text(text)
    assert main(["run", str(path), "--variant", "pd", "--out", str(tmp_path / "r"), "--no-figures", "--quiet"]) == 0
    got = json.loads((tmp_path / "r" / "metrics.json").read_text())["variants"]["pd"]["values"]["objective"]
    assert got == pytest.approx(doc["objective_final"], rel=1e-10)


def test_errors(short):
    with pytest.raises(TuneError, match="variant 'rbf' has no free parameters under tune.parameters"):
        tune_problem(load_scenario(short), "rbf")
    with pytest.raises(TuneError, match="no 'tune:' section"):
        tune_problem(load_scenario(ROOT / "scenarios" / "nominal.yaml"), "pd")


def _including(short, tmp_path, params, name):
    """``short`` with pd reading the parameter file ``params`` (what a rerun sees)."""
    text = short.read_text().replace("    components: {controller: {component: pd}}\n",
                                     f"    components: {{controller: {{component: pd}}}}\n"
                                     f"    parameter_files: [{params}]\n")
    path = tmp_path / name
    path.write_text(text)
    return path


def test_a_rerun_on_its_own_results_keeps_the_bounds(short, tmp_path, capsys):
    """The issue's drift (Kp 105 -> 1050 -> 3588): relative bounds came from the tuned
    value a scenario includes; they come from the component's default (Kp = 105)."""
    first = tmp_path / "first"
    assert main(["tune", str(short), "--variant", "pd", "--out", str(first), "--evaluations", "10", "--quiet"]) == 0
    kp1 = json.loads((first / "pd.json").read_text())["parameters"]["controller.Kp"]
    assert kp1 != pytest.approx(105.0, rel=1e-3)  # the first tune moved Kp: a rerun starts elsewhere
    rerun = _including(short, tmp_path, first / "pd.yaml", "rerun.yaml")
    bounds = {f.name: (f.lower, f.upper) for f in tune_problem(load_scenario(rerun), "pd").free}
    assert bounds["controller.Kp"] == pytest.approx((10.5, 1050.0), rel=1e-12)
    assert bounds["controller.Kd"] == (0.1, 2.0)
    second = tmp_path / "second"
    assert main(["tune", str(rerun), "--variant", "pd", "--out", str(second), "--evaluations", "10", "--quiet"]) == 0
    kp2 = json.loads((second / "pd.json").read_text())["parameters"]["controller.Kp"]
    assert 10.5 <= kp2 <= 1050.0 * (1 + 1e-12)


def test_a_parameter_ending_on_a_bound_is_named_and_progress_is_one_line_per_step(short, tmp_path, capsys):
    """Kd capped at 0.2, well below PD's default 0.525: a tracking objective pushes it to
    the cap, and the output says so."""
    text = short.read_text().replace("controller.Kd: {bounds: [0.1, 2.0]}", "controller.Kd: {bounds: [0.1, 0.2]}")
    path = tmp_path / "capped.yaml"
    path.write_text(text)
    assert main(["tune", str(path), "--variant", "pd", "--out", str(tmp_path / "o"), "--evaluations", "10",
                 "--starts", "2"]) == 0
    captured = capsys.readouterr()
    doc = json.loads((tmp_path / "o" / "pd.json").read_text())
    assert doc["at_bounds"].get("controller.Kd") == "upper"
    assert doc["parameters"]["controller.Kd"] == pytest.approx(0.2, rel=1e-3)
    assert "controller.Kd = 0.2 ended on its upper bound 0.2" in captured.out
    lines = captured.err.strip().splitlines()
    assert [x for x in lines if "iteration" not in x] == [
        "pd: start 1/2 from the nominal point", "pd: start 2/2 from a point drawn in the bounds"]
    assert 2 < len(lines) <= 2 + doc["evaluations"]  # at most one line per evaluation: no flood
    assert sum(r["outcome"] == "best" for r in doc["starts"]) >= 1
    assert main(["tune", str(path), "--variant", "pd", "--out", str(tmp_path / "q"), "--evaluations", "3",
                 "--quiet"]) == 0
    assert capsys.readouterr() == ("", "")


def test_a_start_far_above_the_best_is_reported_as_such():
    from cosim.tune.optimise import FAR_ABOVE, _outcome

    assert _outcome(2.0, 2.0) == (1.0, "best")
    ratio, text = _outcome(3.0 * FAR_ABOVE, 1.0)
    assert ratio == pytest.approx(3.0 * FAR_ABOVE) and "worse local minimum" in text
    assert _outcome(1.1, 1.0)[1] == "ended within 10 % of the best"
    assert "no point" in _outcome(float("inf"), 1.0)[1]


def _line_of(path: Path, text: str) -> int:
    return next(i for i, line in enumerate(path.read_text().splitlines(), 1) if text in line)


@pytest.mark.parametrize("old, new, message", [
    ("controller.Kd: {bounds: [0.1, 2.0]}", "controller.Kd: {bounds: [-0.5, 2.0]}",
     "tune.parameters.pd.controller.Kd: bounds -0.5..2 reach below the declared minimum: controller.Kd must be "
     ">= 0 (variant 'pd')"),
    ("controller.Kd: {bounds: [0.1, 2.0]}", "reference.w2: {relative: 2}",  # around the default 1
     "tune.parameters.pd.reference.w2: bounds 0.5..2 reach above the declared maximum: reference.w2 must be "
     "within -1..1 (variant 'pd')"),
])
def test_bounds_reaching_outside_a_declared_range_are_refused_before_tuning(short, tmp_path, old, new, message):
    path = tmp_path / "bad.yaml"
    path.write_text(short.read_text().replace(old, new, 1))
    line = _line_of(path, new.split(":")[0] + ":")
    with pytest.raises(ScenarioError) as exc:
        tune_problem(load_scenario(path), "pd")
    assert str(exc.value) == f"{path}:{line}: {message}"


def test_the_command_line_checks_every_variants_bounds_before_tuning_the_first(short, tmp_path, capsys):
    path = tmp_path / "bad.yaml"  # pd (tuned first) is fine, cmac_smc's K may not be negative
    path.write_text(short.read_text().replace("controller.K: {bounds: [0.05, 2.0], log: true}",
                                              "controller.K: {bounds: [-1, 2.0]}", 1))
    out = tmp_path / "out"
    assert main(["tune", str(path), "--out", str(out), "--quiet"]) == 1
    line = _line_of(path, "controller.K: {bounds: [-1")
    assert capsys.readouterr().err == (
        f"cosim: error: {path}:{line}: tune.parameters.cmac_smc.controller.K: bounds -1..2 reach below the "
        f"declared minimum: controller.K must be >= 0 (variant 'cmac_smc')\n")
    assert not out.exists()  # pd was not tuned either


def test_short_rollouts_compile_at_O0_and_long_ones_at_O1():
    """The compile-or-evaluate trade (bench/bench_tune_compile.py): a rollout of at most
    QUICK_COMPILE_STEPS steps over the cases is compiled at -O0, a longer one at -O1."""
    s = load_scenario(ROOT / "scenarios" / "tuned_nominal.yaml")
    short, full = tune_problem(s, "pd", 0.4), tune_problem(s, "pd")
    assert len(short.fv.system.experiment.times()) * len(short.case_P) <= QUICK_COMPILE_STEPS
    assert (short.optimise(), full.optimise()) == ("-O0", "-O1")
