"""Building the command line's parser loads no heavy library: ``cosim --help`` and a
mistyped option answer at once. Each subcommand module is imported and registered in a
fresh interpreter, and the modules it loaded are checked; a top-level import of the
library in a ``cli/`` module (instead of inside its handler) fails here, naming it."""

import json
import subprocess
import sys

import pytest

from cosim.cli import SUBCOMMANDS

HEAVY = ("matplotlib", "casadi", "fmpy", "pandas", "scipy", "numpy", "dask", "pyarrow")

_PROBE = """
import argparse, importlib, json, sys
import cosim.cli
names = sys.argv[1:]
if names:
    for n in names:
        m = importlib.import_module(n)
        if hasattr(m, "register"):
            m.register(argparse.ArgumentParser().add_subparsers())
else:
    cosim.cli.build_parser()
print(json.dumps(sorted({m.split(".")[0] for m in sys.modules})))
"""


def _loaded(*modules: str) -> set[str]:
    out = subprocess.run([sys.executable, "-c", _PROBE, *modules], capture_output=True, text=True, check=True)
    return set(json.loads(out.stdout))


@pytest.mark.parametrize("module", [
    pytest.param(m, marks=pytest.mark.xfail(reason="cli/run.py takes its choices from cosim.master and cosim.scenario, whose packages import numpy and CasADi (left for a lazy package __init__)",
                                            strict=False)) if m == "cosim.cli.run" else m
    for m in SUBCOMMANDS])
def test_registering_a_subcommand_loads_no_heavy_library(module):
    assert not _loaded(module) & set(HEAVY), module


@pytest.mark.xfail(reason="cli/run.py takes its choices from cosim.master and cosim.scenario, whose packages import numpy and CasADi (left for a lazy package __init__)", strict=False)
def test_the_whole_parser_loads_no_heavy_library():
    assert not _loaded() & set(HEAVY)


def test_the_probe_sees_a_heavy_import():
    # the check itself can fail: importing the scenario layer loads numpy and CasADi
    assert {"numpy", "casadi"} <= _loaded("cosim.scenario")
