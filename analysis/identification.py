"""Honest synthetic identification logs of the rig, and the coverage of ``cosim fit``'s intervals.

    python -m cosim.analysis.identification logs [--out scenarios/logs] [--no-angle-noise]
    python -m cosim.analysis.identification coverage [--logs 20] --out FILE.json
                                   [--scenario scenarios/identify_rig.yaml] [--no-angle-noise]
    python -m cosim.analysis.identification check GAINS [--identified FILE] [--json FILE]

There is no rig here, so the logs are simulated at a "true" rig (:data:`TRUE_FACTORS`
times the scenario's defaults) and carry only what a rig measures:

* the applied voltages (the excitation's outputs ``v1 v2``, exact: the DAQ writes them);
* the encoder angles ``q1 q2``: the true angle plus Gaussian read-out noise of std
  :data:`ANGLE_NOISE` (from the log's seed), then quantised to 4096 counts a turn as the
  encoder component does, ``quantise(q + n)``; the fit's angle noise level is then
  :func:`angle_noise_level` = sqrt(ANGLE_NOISE^2 + res^2/12). ``angle_noise=0`` gives the
  quantisation-only logs (``logs --no-angle-noise``), the encoder component's own output;
* the armature currents ``i1 i2`` (``srv02.i1``) plus Gaussian sensor noise of std
  :data:`CURRENT_NOISE` drawn from the log's seed.

The open-loop experiments (``scenarios/rig_identification.yaml``, variants ``prbs`` and
``chirp``) start at rest at the *true* rig's hanging equilibrium g(q) = 0 (the scenario's
start is that of the default masses; with m3 + 10 % the arm hangs 3.5 mrad elsewhere),
as a real rig would. The held-out closed-loop log is ``scenarios/rig_nominal.yaml``
variant ``cmac_sd`` at the true rig (the controller and its voltage stage keep their
design values: only the plant and motors are "true").

``coverage`` refits the ``identify_rig.yaml`` problem on ``--logs`` logs whose current noise,
angle noise and encoder phase (where the count boundaries sit relative to the start pose,
uniform: a real rig starts anywhere in a count; angles are read at mid-count, so the error
stays zero-mean) are drawn independently (seed :data:`COVERAGE_SEED` + k), and counts,
per parameter, how often the truth lies within 2 standard errors of the estimate
(``estimate +- 2 std``). Each log is written to a temporary folder and fitted as the
scenario's problem with its experiments reading it (:func:`fresh_scenario`); with
``--no-angle-noise`` the angles' noise level becomes res/sqrt(12).

``check`` is the last step of the worked example (docs/identification.md): cmac_sd on
``rig_nominal.yaml`` with its default gains and with the re-tuned ``GAINS`` (a parameter
file of ``cosim tune``), each on the identified model (``--identified``, default
``scenarios/identified/rig.yaml``: what the design predicts) and on the true rig (what
the rig would do), scored by ``rig_nominal.yaml``'s metrics.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import sys
from pathlib import Path

import numpy as np

from cosim.analysis.study_output import StudyError, run_study
from cosim.logs import Log, write_log

__all__ = [
    "TRUE_FACTORS", "CURRENT_NOISE", "ANGLE_RESOLUTION", "ANGLE_NOISE", "angle_noise_level",
    "quantise", "SEEDS", "COVERAGE_SEED", "LOGS",
    "SCENARIOS", "true_values", "hanging_equilibrium", "simulate_truth", "make_log", "write_logs",
    "fresh_scenario", "coverage", "check", "main",
]

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ROOT / "scenarios"

#: the true rig: each parameter's default times this factor (the issue's offsets)
TRUE_FACTORS: dict[str, float] = {
    "plant.J1": 1.2, "plant.J2": 1.2,          # inertia incl. the reflected rotor, +20 %
    "srv02.Beq": 1.3, "srv02.tau_c": 1.3,      # viscous and Coulomb friction, +30 %
    "srv02.Rm": 1.1,                           # armature resistance, +10 %
    "plant.m3": 1.1,                           # distal link mass, +10 %
}
#: std of the current sensors' Gaussian noise (A); currents are 0.1-0.8 A here
CURRENT_NOISE = 0.005
#: one encoder count (rad); the quantisation error is uniform in +-res/2, std res/sqrt(12)
ANGLE_RESOLUTION = 2 * math.pi / 4096
#: std of the angle read-out noise added BEFORE quantisation (rad): one count. Without it
#: the quantisation error is a deterministic function of the angle, correlated over the
#: many samples the arm spends in one count at low speed, and the white-noise covariance
#: of the fit is optimistic (friction: tau_c at -3.5 std errors, 2-sigma coverage 25 %;
#: docs/identification.md). Gaussian noise of std >= ~1 count dithers the quantiser: the
#: error's mean and variance no longer depend on the angle (the characteristic function
#: of N(0, s^2) at 2 pi/res is exp(-2 pi^2) = 3e-9 for s = res) and its samples are nearly
#: independent (measured: tests/analysis/test_identification.py).
ANGLE_NOISE = ANGLE_RESOLUTION
#: the logs (generated into scenarios/logs, not committed): name -> (scenario file, variant, noise seed)
LOGS: dict[str, tuple[str, str, int]] = {
    "id_prbs": ("rig_identification.yaml", "prbs", 101),
    "id_chirp": ("rig_identification.yaml", "chirp", 102),
    "closed_cmac_sd": ("rig_nominal.yaml", "cmac_sd", 103),
}
SEEDS = {name: seed for name, (_, _, seed) in LOGS.items()}
#: coverage log k draws its noise from seed COVERAGE_SEED + k (per experiment: + 1000 j)
COVERAGE_SEED = 5000

# log column <- recorded signal, unit
_COLUMNS_OPEN = (("v1", "excitation.u1", "V"), ("v2", "excitation.u2", "V"),
                 ("q1", "encoder.q1_m", "rad"), ("q2", "encoder.q2_m", "rad"),
                 ("i1", "srv02.i1", "A"), ("i2", "srv02.i2", "A"))
_COLUMNS_CLOSED = (("v1", "voltage.v1", "V"), ("v2", "voltage.v2", "V"),
                   ("q1", "encoder.q1_m", "rad"), ("q2", "encoder.q2_m", "rad"),
                   ("i1", "srv02.i1", "A"), ("i2", "srv02.i2", "A"))
_NOISY = ("i1", "i2")
_ANGLES = ("q1", "q2")


def angle_noise_level(angle_noise: float = ANGLE_NOISE) -> float:
    """Std of a logged angle's error quantise(q + n) - q (rad): n's variance plus the
    uniform quantisation error's res^2/12 (independent of n once n dithers; exact for 0)."""
    return math.sqrt(angle_noise ** 2 + ANGLE_RESOLUTION ** 2 / 12)


def quantise(q: np.ndarray, q0: float, phase: float = 0.5) -> np.ndarray:
    """The encoder component's count ``floor((q - q0)/res + phase)`` read as the middle of
    its interval, ``q0 + (n + 0.5 - phase) res``: at phase 0.5 exactly ``encoder.q_m``; at
    any phase the error stays in [-res/2, res/2), zero-mean."""
    n = np.floor((np.asarray(q, dtype=float) - q0) / ANGLE_RESOLUTION + phase)
    return q0 + (n + (0.5 - phase)) * ANGLE_RESOLUTION


def _fused(scenario_file: str, variant: str):
    from cosim.scenario.batch import fused_variant
    from cosim.scenario.loader import load_scenario

    return fused_variant(load_scenario(SCENARIOS / scenario_file), variant)


def hanging_equilibrium(fv, values: dict[str, float]) -> tuple[float, float]:
    """The joint angles (q1, q2) where gravity's torque g(q) vanishes for the plant
    parameters of ``fv`` with ``values`` set, by Newton from the scenario's start."""
    import casadi as ca

    from cosim.components.fivebar import dynamics
    from cosim.components.fivebar.parameters import FiveBarParameters

    names = [f.name for f in dataclasses.fields(FiveBarParameters)]
    P = fv.parameters(values)
    p = ca.DM([P[fv.system.index(f"plant.{n}")] for n in names])
    q = ca.SX.sym("q", 2)
    g = dynamics.gravity(q, p)
    newton = ca.Function("newton", [q], [q - ca.solve(ca.jacobian(g, q), g)])
    x = ca.DM([P[fv.system.index("plant.q1_0")], P[fv.system.index("plant.q2_0")]])
    for _ in range(50):
        x_new = newton(x)
        if float(ca.norm_inf(x_new - x)) < 1e-15:
            break
        x = x_new
    g_end = ca.Function("g", [q], [g])(x_new)
    if float(ca.norm_inf(g_end)) > 1e-12:
        raise StudyError(f"{fv.scenario.path.name}: no hanging equilibrium near the start (|g| = "
                         f"{float(ca.norm_inf(g_end)):.3g} N.m)")
    return float(x_new[0]), float(x_new[1])


def true_values(fv, open_loop: bool) -> dict[str, float]:
    """The true rig's parameter values for the variant ``fv``: the defaults times
    :data:`TRUE_FACTORS`, and (open loop) the start at the true hanging equilibrium."""
    values = {n: float(fv.P[fv.system.index(n)]) * f for n, f in TRUE_FACTORS.items()}
    if open_loop:
        values["plant.q1_0"], values["plant.q2_0"] = hanging_equilibrium(fv, values)
    return values


def simulate_truth(name: str, phase: float | None = None):
    """``(recording, true values)`` of the log ``name`` (:data:`LOGS`); ``phase`` (in
    (0, 1]) is where the start pose sits inside its encoder count (default: the
    encoder's 0.5, as the written logs; see :func:`make_log` for the other phases)."""
    scenario_file, variant, _ = LOGS[name]
    fv = _fused(scenario_file, variant)
    values = true_values(fv, open_loop=scenario_file == "rig_identification.yaml")
    run = dict(values) if phase is None else {**values, "encoder.phase": float(phase)}
    rec = fv.run_batch([run], source=f"cosim.analysis.identification ({name})")[0]
    if not rec.completed:
        raise StudyError(f"{name}: the true rig's run failed: {rec.failure}")
    return rec, values


def _log_of(rec, columns, seed: int, source: str, phase: float, angle_noise: float) -> Log:
    rng = np.random.default_rng(seed)
    data, units = {}, {"time": "s"}
    for col, signal, unit in columns:
        if col in _NOISY:
            y = np.array(rec.column(signal), dtype=float)
            y = y + rng.normal(0.0, CURRENT_NOISE, y.shape)
        elif col in _ANGLES:
            # the true angle (the encoder counts from the start pose, as the encoder component)
            q = np.array(rec.column(f"plant.{col}"), dtype=float)
            y = quantise(q, float(q[0]), phase)
        else:
            y = np.array(rec.column(signal), dtype=float)
        data[col], units[col] = y, unit
    if angle_noise > 0:   # drawn after the currents': the currents do not depend on it
        for col in _ANGLES:
            q = np.array(rec.column(f"plant.{col}"), dtype=float)
            data[col] = quantise(q + rng.normal(0.0, angle_noise, q.shape), float(q[0]), phase)
    return Log(np.array(rec.time, dtype=float), data, units, source)


def make_log(name: str, seed: int | None = None, recording=None, phase: float = 0.5,
             angle_noise: float = ANGLE_NOISE) -> Log:
    """The log ``name`` (:data:`LOGS`) with noise from ``seed`` (default: its own), from
    ``recording`` (default: :func:`simulate_truth`) whose encoders started at ``phase``
    inside their count: the angles are read at the middle of each count, so the start
    pose's count is centred on it only at phase 0.5 (the written logs); an open-loop
    log at another phase has the same zero-mean quantisation error on a shifted grid.
    ``angle_noise`` (rad) is the std of the read-out noise added before quantisation."""
    scenario_file = LOGS[name][0]
    if recording is None:
        recording = simulate_truth(name, None if phase == 0.5 else phase)[0]
    columns = _COLUMNS_OPEN if scenario_file == "rig_identification.yaml" else _COLUMNS_CLOSED
    return _log_of(recording, columns, SEEDS[name] if seed is None else seed, name, phase,
                   angle_noise)


def write_logs(out: Path, angle_noise: float = ANGLE_NOISE) -> list[Path]:
    """Write every log of :data:`LOGS` as ``out/NAME.parquet`` (float64, units in the
    field metadata); returns the paths."""
    out = Path(out)
    paths = []
    for name in LOGS:
        path = out / f"{name}.parquet"
        write_log(path, make_log(name, angle_noise=angle_noise))
        paths.append(path)
    return paths


# -- coverage -------------------------------------------------------------------------------

def _log_name(path: Path) -> str | None:
    return next((n for n in LOGS if path.name == f"{n}.parquet"), None)


def fresh_scenario(scenario, recordings: dict, seed: int, folder: Path,
                   angle_noise: float = ANGLE_NOISE):
    """``scenario`` with each fitted experiment reading a fresh log written to ``folder``:
    noise and encoder phase from ``seed`` (module docstring), angle read-out noise
    ``angle_noise`` and the angles' noise level :func:`angle_noise_level` of it; held-out
    experiments unchanged."""
    spec = scenario.fit
    rng = np.random.default_rng(seed)
    experiments = []
    for j, e in enumerate(x for x in spec.experiments if not x.validation):
        name = _log_name(e.log)
        phase = 1.0 - float(rng.random())  # in (0, 1]
        # open loop the encoder feeds nothing back: the true trajectory is the same
        rec = recordings[name] if LOGS[name][0] == "rig_identification.yaml" else \
            simulate_truth(name, phase=phase)[0]
        path = Path(folder) / f"{name}_{seed}.parquet"
        write_log(path, make_log(name, seed=seed + 1000 * j, recording=rec, phase=phase,
                                 angle_noise=angle_noise))
        level = angle_noise_level(angle_noise)
        compare = tuple(dataclasses.replace(c, noise=level) if c.column in _ANGLES else c for c in e.compare)
        experiments.append(dataclasses.replace(e, log=path, compare=compare))
    fresh = iter(experiments)
    spec = dataclasses.replace(spec, experiments=tuple(e if e.validation else next(fresh)
                                                      for e in spec.experiments))
    return dataclasses.replace(scenario, fit=spec)


def coverage(scenario: Path, n_logs: int, starts: int = 1, angle_noise: float = ANGLE_NOISE) -> dict:
    """Refit ``scenario``'s ``fit:`` problem on ``n_logs`` independent noise draws (angle
    read-out noise ``angle_noise``, 0: quantisation only); the fraction of ``estimate +-
    2 std`` intervals holding the truth, per parameter and overall."""
    import tempfile

    from cosim.fit.problem import fit_problem
    from cosim.fit.solve import fit
    from cosim.scenario.loader import load_scenario

    base = load_scenario(scenario)
    problem = fit_problem(base)
    recordings, truth = {}, {}
    for e in problem.experiments:
        name = _log_name(e.spec.log)
        if name is None:
            raise StudyError(f"coverage: experiment {e.name!r} reads {e.spec.log.name}, not one of the "
                             f"logs this module writes ({', '.join(LOGS)})")
        if name not in recordings:
            recordings[name], values = simulate_truth(name)
            truth.update({f"{e.name}:{k}": v for k, v in values.items()})
            truth.update({k: v for k, v in values.items() if k in TRUE_FACTORS})
    names = problem.names
    missing = [n for n in names if n not in truth]
    if missing:
        raise StudyError(f"coverage: no true value of {missing[0]} (free parameters must be among "
                         f"{', '.join(TRUE_FACTORS)} or an open-loop experiment's initial angles)")
    t_true = np.array([truth[n] for n in names])
    rows = []
    for k in range(n_logs):
        seed = COVERAGE_SEED + k
        # the fit's compiled functions hold no measured data: one problem per log costs a
        # load from the cache, not a compile
        with tempfile.TemporaryDirectory(prefix="cosim-coverage-") as folder:
            result = fit(fit_problem(fresh_scenario(base, recordings, seed, Path(folder), angle_noise)),
                         starts)
        inside = np.abs(result.estimates - t_true) <= 2 * result.std_errors
        rows.append({"seed": seed, "estimates": result.estimates.tolist(),
                     "std_errors": result.std_errors.tolist(), "inside": inside.tolist(),
                     "z_scores": ((result.estimates - t_true) / result.std_errors).tolist(),
                     "cost": result.cost, "s2": result.s2, "wall_s": result.wall_s,
                     "evaluations": result.evaluations})
        print(f"coverage: log {k + 1}/{n_logs}: {int(inside.sum())}/{len(names)} inside, "
              f"s2 {result.s2:.4f}, {result.wall_s:.1f} s", file=sys.stderr)
    inside = np.array([r["inside"] for r in rows])
    z = np.array([r["z_scores"] for r in rows])
    return {
        "scenario": str(scenario), "logs": n_logs, "current_noise_A": CURRENT_NOISE,
        "angle_noise_rad": angle_noise, "angle_noise_level_rad": angle_noise_level(angle_noise),
        "parameters": list(names), "truth": t_true.tolist(),
        "coverage": dict(zip(names, inside.mean(axis=0).tolist())),
        "overall": float(inside.mean()),
        "z_mean": dict(zip(names, z.mean(axis=0).tolist())),
        "z_std": dict(zip(names, z.std(axis=0, ddof=1).tolist())) if n_logs > 1 else {},
        "runs": rows,
    }


# -- the tuned controller on the true rig -------------------------------------------------

CHECK_METRICS = ("mse_A", "mse_B", "max_abs_e_A", "max_abs_e_B", "chattering_A", "chattering_B")


def _parameter_values(path: Path) -> dict[str, float]:
    from cosim.scenario.located import ScenarioError
    from cosim.scenario.parameter_files import read_parameter_file

    if not Path(path).is_file():
        raise StudyError(f"{path}: parameter file not found")
    overrides, problems = read_parameter_file(Path(path))
    if problems:
        raise ScenarioError(problems[:1])
    return {str(o.target): float(o.value) for o in overrides}


def check(gains: Path, identified: Path) -> dict:
    """Metrics of cmac_sd (default and ``gains``) on the identified model and on the
    true rig; ``{"model"|"truth": {"default"|"tuned": {metric: value}}}``."""
    from cosim.report.metrics import metric_row

    fv = _fused("rig_nominal.yaml", "cmac_sd")
    plants = {"model": _parameter_values(identified), "truth": true_values(fv, open_loop=False)}
    tuned = _parameter_values(gains)
    out: dict = {"gains": {k: v for k, v in tuned.items()}, "identified": plants["model"],
                 "truth_values": plants["truth"]}
    sets, keys = [], []
    for plant, values in plants.items():
        for label, g in (("default", {}), ("tuned", tuned)):
            sets.append({**values, **g})
            keys.append((plant, label))
    recs = fv.run_batch(sets, source="cosim.analysis.identification check")
    for (plant, label), rec in zip(keys, recs):
        row = metric_row(fv.scenario.metrics, rec)
        out.setdefault(plant, {})[label] = {m: row[m] for m in CHECK_METRICS}
        out[plant][label]["completed"] = rec.completed
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog="python -m cosim.analysis.identification",
                                 description=__doc__.split("\n\n")[0])
    sub = ap.add_subparsers(dest="command", required=True)
    lg = sub.add_parser("logs", help="write the identification and closed-loop logs")
    lg.add_argument("--out", default=str(SCENARIOS / "logs"), help="folder (default: scenarios/logs)")
    noise_help = "angles quantised only, no read-out noise (the finding of docs/identification.md)"
    lg.add_argument("--no-angle-noise", action="store_true", help=noise_help)
    cv = sub.add_parser("coverage", help="2-sigma coverage over independent noise draws")
    cv.add_argument("--logs", type=int, default=20)
    cv.add_argument("--starts", type=int, default=1)
    cv.add_argument("--scenario", default=str(SCENARIOS / "identify_rig.yaml"))
    cv.add_argument("--out", required=True, help="JSON file")
    cv.add_argument("--no-angle-noise", action="store_true", help=noise_help + "; the angles' noise "
                    "level becomes res/sqrt(12)")
    ck = sub.add_parser("check", help="default and re-tuned cmac_sd on the identified model and the true rig")
    ck.add_argument("gains", help="parameter file of cosim tune (cmac_sd.yaml)")
    ck.add_argument("--identified", default=str(SCENARIOS / "identified" / "rig.yaml"))
    ck.add_argument("--json", help="write the table as JSON here")
    args = ap.parse_args(argv)
    if args.command == "check":
        def run_check():
            doc = check(Path(args.gains), Path(args.identified))
            print(f"{'plant':<6} {'gains':<8} " + " ".join(f"{m:>13}" for m in CHECK_METRICS))
            for plant in ("model", "truth"):
                for label in ("default", "tuned"):
                    row = doc[plant][label]
                    print(f"{plant:<6} {label:<8} " + " ".join(f"{row[m]:13.6g}" for m in CHECK_METRICS))
            if not args.json:
                return []
            Path(args.json).write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
            return [Path(args.json)]
        return run_study("identification", run_check)
    if args.command == "logs":
        return run_study("identification", lambda: write_logs(
            Path(args.out), 0.0 if args.no_angle_noise else ANGLE_NOISE))

    def run_coverage():
        if args.logs < 2:
            raise StudyError(f"--logs: expected a whole number >= 2, got {args.logs}")
        doc = coverage(Path(args.scenario), args.logs, args.starts,
                       0.0 if args.no_angle_noise else ANGLE_NOISE)
        out = Path(args.out)
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
        width = max(len(n) for n in doc["parameters"])
        for n in doc["parameters"]:
            print(f"  {n:<{width}}  inside {100 * doc['coverage'][n]:5.1f} %   z mean "
                  f"{doc['z_mean'][n]:+.2f} std {doc['z_std'][n]:.2f}")
        print(f"  {'overall':<{width}}  inside {100 * doc['overall']:5.1f} %")
        return [out]
    return run_study("identification", run_coverage)


if __name__ == "__main__":
    raise SystemExit(main())
