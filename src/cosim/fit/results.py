"""What ``cosim fit`` reports: fit percentages, the JSON, the parameter file and figures.

* :func:`fit_percent`: the NRMSE fit ``100 (1 - |y - y_hat| / |y - mean y|)`` of a
  measured ``y`` and simulated ``y_hat`` (100: exact; 0: no better than the mean).
* :func:`signal_fits` splits stacked residuals back into ``(experiment, signal)``
  blocks: since ``r = (y_hat - y) / noise``, ``y_hat = y + noise r``.
* :func:`result_document`: the JSON (``estimates``, ``std_errors``, ``correlation``,
  ``fit_percent``, ``validation``, ``evaluations``, ``wall_s``, ``cost``, ``starts``,
  ``warnings``...).
* :func:`write_results`: ``fit.json``, ``parameters.yaml`` (a parameter file that
  scenarios include with ``parameter_files:``; shared parameters only) and
  ``figures/EXPERIMENT.png`` (measured against simulated, and the residuals, per
  compared signal) in one folder.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from cosim.fit.problem import FitProblem
from cosim.fit.solve import FitResult
from cosim.report.figures import display_points, draw_in_two
from cosim.report.html.studies import write_fit_report
from cosim.scenario.parameter_files import write_parameter_file

__all__ = ["fit_percent", "signal_fits", "validation_fits", "result_document", "write_results"]


def fit_percent(y: np.ndarray, y_hat: np.ndarray) -> float:
    """``100 (1 - |y - y_hat| / |y - mean y|)`` (Euclidean norms)."""
    y, y_hat = np.asarray(y, dtype=float), np.asarray(y_hat, dtype=float)
    spread = np.linalg.norm(y - y.mean())
    if spread == 0:
        return float("nan")
    return float(100.0 * (1.0 - np.linalg.norm(y - y_hat) / spread))


def signal_fits(problem: FitProblem, r: np.ndarray, experiments=None) -> list[dict]:
    """One entry per compared signal: experiment, signal, column, times, measured,
    simulated, residuals (normalised) and fit_percent."""
    out, k = [], 0
    exps = problem.experiments if experiments is None else experiments
    for e in exps:
        for m in e.measured:
            rb = np.asarray(r[k:k + m.index.size], dtype=float)
            k += m.index.size
            y_hat = m.values + m.noise * rb
            out.append({"experiment": e.name, "signal": m.signal, "column": m.column,
                        "time": e.times[m.index], "measured": m.values, "simulated": y_hat,
                        "residuals": rb, "fit_percent": fit_percent(m.values, y_hat)})
    return out


def validation_fits(problem: FitProblem, result: FitResult) -> tuple[list[dict], bool]:
    """:func:`signal_fits` of the held-out experiments at the estimates, and whether
    their runs succeeded."""
    if not problem.held_out:
        return [], True
    r, failed = problem.validation()(result.z[:problem.n_shared])
    r = np.asarray(r, dtype=float).ravel()
    return signal_fits(problem, r, problem.held_out), not np.asarray(failed).any()


def _by_experiment(fits: list[dict]) -> dict:
    out: dict = {}
    for f in fits:
        out.setdefault(f["experiment"], {})[f["signal"]] = f["fit_percent"]
    return out


def _finite(x: float):
    return float(x) if np.isfinite(x) else None  # JSON has no inf/NaN


def result_document(problem: FitProblem, result: FitResult, fits: list[dict], held: list[dict],
                    held_ok: bool = True, compile_s: float | None = None) -> dict:
    """The JSON document of a fit (see the module docstring); non-finite numbers are null."""
    names = list(result.names)
    lo, hi = problem.bounds_z()
    doc = {
        "scenario": str(problem.scenario.path),
        "parameters": names,
        "estimates": dict(zip(names, result.estimates.tolist())),
        "std_errors": {n: _finite(s) for n, s in zip(names, result.std_errors)},
        "relative_std_errors": {n: _finite(s / abs(e)) if e else None
                                for n, s, e in zip(names, result.std_errors, result.estimates)},
        "nominal": {f.label: f.nominal for f in problem.free},
        "bounds": {f.label: [f.lower if np.isfinite(f.lower) else None, f.upper if np.isfinite(f.upper) else None]
                   for f in problem.free},
        "log_scale": {f.label: f.log for f in problem.free},
        "correlation": [[_finite(c) for c in row] for row in result.correlation],
        "fit_percent": _by_experiment(fits),
        "validation": {"fit_percent": _by_experiment(held), "runs_succeeded": held_ok,
                       "cost": 0.5 * float(sum(float(f["residuals"] @ f["residuals"]) for f in held))} if held else {},
        "cost": result.cost,
        "cost_initial": _finite(result.cost_initial),
        "residual_variance": result.s2,
        "n_residuals": result.n_residuals,
        "jacobian_rank": result.rank,
        "loss": problem.spec.loss,
        "evaluations": result.evaluations,
        "wall_s": round(result.wall_s, 3),
        "starts": result.starts,
        "warnings": result.warnings,
        "succeeded": result.ok,
    }
    if compile_s is not None:
        doc["setup_s"] = round(compile_s, 3)
    return doc


def _figure(fits: list[dict], title: str, path: Path) -> None:
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    n = len(fits)
    fig = Figure(figsize=(11, 2.6 * n + 0.6), dpi=80)
    FigureCanvasAgg(fig)
    axes = fig.subplots(n, 2, squeeze=False, gridspec_kw={"width_ratios": [3, 2]})
    for (a, b), f in zip(axes, fits):
        t = f["time"]
        a.plot(*display_points(t, f["measured"]), color="0.55", lw=0.8, label=f"measured ({f['column']})")
        a.plot(*display_points(t, f["simulated"]), color="C0", lw=1.0, label="simulated")
        a.set_title(f"{f['signal']}: fit {f['fit_percent']:.1f} %", fontsize=9)
        a.legend(fontsize=7, loc="upper right")
        b.plot(*display_points(t, f["residuals"]), color="C3", lw=0.6)
        b.axhline(0.0, color="0.3", lw=0.5)
        b.set_title("residual (simulated - measured) / noise", fontsize=9)
        for ax in (a, b):
            ax.grid(alpha=0.3)
            ax.tick_params(labelsize=7)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)", fontsize=8)
    fig.suptitle(title, fontsize=10)
    fig.tight_layout()
    fig.savefig(path, metadata={"Software": "cosim"})


def write_results(out: Path, problem: FitProblem, result: FitResult, doc: dict, fits: list[dict],
                  held: list[dict], figures: bool = True) -> list[Path]:
    """``out/fit.json``, ``out/parameters.yaml``, (``figures``) ``out/figures/*.png`` and
    ``out/report.html`` (all of it in one page); the paths written."""
    out.mkdir(parents=True, exist_ok=True)
    written = [out / "fit.json"]
    written[0].write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    shared = dict(zip(result.names[:problem.n_shared], result.estimates[:problem.n_shared].tolist()))
    comment = (f"cosim fit {problem.scenario.path}: cost {result.cost_initial:.6g} -> {result.cost:.6g}"
               f" ({result.evaluations['jacobians']} Jacobians, {result.evaluations['residuals']} residual "
               f"evaluations)")
    written.append(write_parameter_file(out / "parameters.yaml", shared, comment))
    if figures:
        (out / "figures").mkdir(exist_ok=True)
        jobs = [([f for f in group if f["experiment"] == name], f"experiment {name}{label}",
                 out / "figures" / f"{name}.png")
                for group, label in ((fits, ""), (held, " (validation, held out)"))
                for name in dict.fromkeys(f["experiment"] for f in group)]
        draw_in_two(jobs, lambda job: _figure(*job))
        written += [path for _, _, path in jobs]
    written.append(write_fit_report(out / "report.html", doc, out / "figures" if figures else None,
                                    f"{problem.scenario.name}: fit"))
    return written
