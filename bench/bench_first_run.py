"""First and warm runs of the main command, and the first tune gradient compile.

    python bench/bench_first_run.py [--repeat 3] [--before DIR] [--no-tune]

Each repetition, for this checkout and (``--before``) another checkout of the project,
one after the other so both see the same machine load:

* ``first``: ``cosim run scenarios/uncertain.yaml`` with a fresh cosim cache
  (``XDG_CACHE_HOME=$(mktemp -d)``): everything built and compiled;
* ``warm``: the same command again on that cache; ``warm --no-figures`` without figures;
* ``tune``: with a fresh cache, the wall time of building and compiling the tune
  gradient of cmac_sd in ``scenarios/tuned_nominal.yaml`` (what a first ``cosim tune``
  waits for before its first evaluation).

Whole processes are timed (interpreter start-up included). Matplotlib's own cache
(``MPLCONFIGDIR``) is shared by all runs and filled once beforehand, so a first run is
cosim's first run, not matplotlib's. Medians are printed per checkout.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

# Runs the cosim of checkout TREE whatever the editable install points at.
_LAUNCH = """
import sys
tree = sys.argv.pop(1)
try:
    import __editable___cosim_0_1_0_finder as finder
    root = finder.MAPPING["cosim"].rsplit("/src/", 1)[0]
    for k, v in list(finder.MAPPING.items()):
        finder.MAPPING[k] = v.replace(root, tree)
    for k, v in list(finder.NAMESPACES.items()):
        finder.NAMESPACES[k] = [x.replace(root, tree) for x in v]
except ImportError:
    pass
sys.path.insert(0, tree + "/src")
"""

_CLI = _LAUNCH + "from cosim.cli import main\nsys.exit(main(sys.argv[1:]))\n"

_TUNE = _LAUNCH + """
import time
t0 = time.perf_counter()
from cosim.scenario import load_scenario
from cosim.tune.problem import tune_problem
p = tune_problem(load_scenario(tree + "/scenarios/tuned_nominal.yaml"), "cmac_sd")
p.function()
print(time.perf_counter() - t0)
"""


def _timed(cmd: list[str], env: dict, cwd: Path) -> float:
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, env=env, cwd=cwd, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise SystemExit(f"bench_first_run: {' '.join(cmd[3:])} failed in {cwd}:\n{proc.stderr[-2000:]}")
    return wall


def one_round(tree: Path, env: dict, tune: bool) -> dict[str, float]:
    out: dict[str, float] = {}
    with tempfile.TemporaryDirectory(prefix="cosim-bench-") as tmp:
        env = dict(env, XDG_CACHE_HOME=str(Path(tmp) / "cache"))
        run = [sys.executable, "-c", _CLI, str(tree), "run", "scenarios/uncertain.yaml",
               "--out", str(Path(tmp) / "results"), "--quiet"]
        out["first"] = _timed(run, env, tree)
        out["warm"] = _timed(run, env, tree)
        out["warm --no-figures"] = _timed(run + ["--no-figures"], env, tree)
    if tune:
        with tempfile.TemporaryDirectory(prefix="cosim-bench-") as tmp:
            env = dict(env, XDG_CACHE_HOME=tmp)
            proc = subprocess.run([sys.executable, "-c", _TUNE, str(tree)], env=env, cwd=tree,
                                  capture_output=True, text=True)
            if proc.returncode != 0:
                raise SystemExit(f"bench_first_run: tune compile failed in {tree}:\n{proc.stderr[-2000:]}")
            out["tune gradient, first"] = float(proc.stdout.split()[-1])
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--before", type=Path, help="another checkout, measured side by side")
    ap.add_argument("--no-tune", action="store_true", help="leave out the tune gradient compile")
    args = ap.parse_args()
    trees = {"this": ROOT}
    if args.before is not None:
        trees = {"before": args.before.resolve(), **trees}
    with tempfile.TemporaryDirectory(prefix="cosim-bench-mpl-") as mpl:
        env = dict(os.environ, MPLCONFIGDIR=mpl)
        subprocess.run([sys.executable, "-c", "import matplotlib.pyplot"], env=env, check=True)
        results: dict[str, list[dict[str, float]]] = {name: [] for name in trees}
        for _ in range(args.repeat):
            for name, tree in trees.items():
                results[name].append(one_round(tree, env, not args.no_tune))
    keys = list(next(iter(results.values()))[0])
    print(f"{'median of ' + str(args.repeat) + ' (s)':28}" + "".join(f"{n:>10}" for n in trees))
    for k in keys:
        print(f"{k:28}" + "".join(f"{statistics.median(r[k] for r in results[n]):10.2f}" for n in trees))


if __name__ == "__main__":
    main()
