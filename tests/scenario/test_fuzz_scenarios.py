"""Hostile scenario files and command lines, generated (hypothesis): every one either runs
or is refused with lines that all start "cosim: error:" (or "cosim: regress:"), the first
naming the file, and a non-zero exit; never a traceback, a hang or unbounded memory.

Profiles (tests/conftest.py): ``ci`` (40 cases a property, fixed) by default;
``HYPOTHESIS_PROFILE=long`` for 1000 random cases a property. The files that found
defects are kept below as regression cases (``FOUND``).
"""

from __future__ import annotations

import contextlib
import io
import math
import resource
import signal
from pathlib import Path

import pytest
import yaml
from hypothesis import example, given
from hypothesis import strategies as st

from cosim.cli import main
from cosim.scenario import ScenarioError, load_scenario
from cosim.scenario.overrides import parse_override, with_overrides

BASE = {
    "stop_time": 0.003,
    "step_size": 0.001,
    "backend": "inprocess",
    "engine": "python",
    "components": {
        "reference": {"component": "reference"},
        "controller": {"component": "pd", "parameters": {"Kp": 100.0}},
        "plant": {"component": "fivebar", "inputs": {"tau_d1": 0.0, "tau_d2": 0.0}},
    },
    "initial": ["reference.q1_ref -> plant.q1_0", "reference.q2_ref -> plant.q2_0"],
    "connections": [f"plant.{s} -> controller.{s}" for s in ("q1", "q2", "dq1", "dq2")]
    + [f"reference.{s} -> controller.{s}" for s in ("q1_ref", "q2_ref", "dq1_ref", "dq2_ref",
                                                     "ddq1_ref", "ddq2_ref")]
    + ["controller.tau1 -> plant.tau1", "controller.tau2 -> plant.tau2"],
    "variants": {"pd": {"label": "PD"}, "soft": {"components": {"controller": {"component": "pd"}}}},
    "metrics": {"e_A": {"mean": "reference.q1_ref - plant.q1", "scale": 1e-3},
                "tv": {"total_variation_rate": "controller.tau1", "from": 0.001}},
    "figures": {"f": {"panels": [{"signals": ["plant.q1"], "reference": ["reference.q1_ref"]}]}},
}

SCALARS = st.one_of(
    st.none(), st.booleans(), st.integers(-2**70, 2**70),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=30), st.sampled_from(["1e-3", "->", "a.b", "plant.q1 -> controller.q1", "\t", "é∂ƒ",
                                           "reference.q1_ref - - plant.q1", "__import__('os')", "~", "*", "&"]),
)
VALUES = st.recursive(SCALARS, lambda inner: st.one_of(st.lists(inner, max_size=4),
                                                       st.dictionaries(st.text(max_size=8), inner, max_size=4)),
                      max_leaves=12)


def _paths(node, prefix=()):
    """Every path to a value in the nested dict/list."""
    yield prefix
    if isinstance(node, dict):
        for k, v in node.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _paths(v, prefix + (i,))


def _mutate(doc, path, how, value, key):
    import copy

    doc = copy.deepcopy(doc)
    if not path:
        return value if how == "replace" else doc
    parent = doc
    for p in path[:-1]:
        parent = parent[p]
    last = path[-1]
    if how == "replace":
        parent[last] = value
    elif how == "delete":
        del parent[last]
    elif how == "add" and isinstance(parent, dict):
        parent[key] = value
    elif how == "add" and isinstance(parent, list):
        parent.insert(0, value)
    return doc


@st.composite
def mutated(draw):
    """A mutated scenario text: structural mutations (replace, delete, add at any path),
    then sometimes a text-level one (tabs, truncation, a duplicated line, odd bytes)."""
    doc = BASE
    for _ in range(draw(st.integers(1, 3))):
        paths = list(_paths(doc))
        path = draw(st.sampled_from(paths))
        doc = _mutate(doc, path, draw(st.sampled_from(["replace", "delete", "add"])), draw(VALUES),
                      draw(st.text(min_size=1, max_size=8)))
    try:
        text = yaml.safe_dump(doc, allow_unicode=True, sort_keys=False)
    except yaml.YAMLError:
        text = repr(doc)
    edit = draw(st.sampled_from(["none", "tab", "truncate", "duplicate", "garbage", "anchor"]))
    lines = text.splitlines(keepends=True) or [""]
    i = draw(st.integers(0, max(0, len(lines) - 1)))
    if edit == "tab":
        lines[i] = "\t" + lines[i]
    elif edit == "truncate":
        text = text[: draw(st.integers(0, len(text)))]
        return text
    elif edit == "duplicate":
        lines.insert(i, lines[i])
    elif edit == "garbage":
        lines.insert(i, draw(st.text(max_size=20)) + "\n")
    elif edit == "anchor":
        lines[i] = lines[i].replace(": ", ": &x ", 1) + "extra: *x\n"
    return "".join(lines)


@contextlib.contextmanager
def _bounded(seconds=60, memory=4 * 1024**3):
    """Fail (not hang) after ``seconds``; cap the address space growth."""
    def alarm(signum, frame):
        raise TimeoutError(f"no answer within {seconds} s")

    old = signal.signal(signal.SIGALRM, alarm)
    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    signal.alarm(seconds)
    try:
        resource.setrlimit(resource.RLIMIT_AS, (memory if hard == resource.RLIM_INFINITY else min(memory, hard), hard))
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def _cli(argv) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()), _bounded():
        try:
            code = main(argv)
        except SystemExit as exc:  # argparse: an option's value that looks like an option
            code = exc.code
            assert code == 2 and "error: argument" in err.getvalue(), err.getvalue()
            return 1, "cosim: error: command line: " + err.getvalue().strip().splitlines()[-1]
    return code, err.getvalue()


def _check(code: int, err: str, path: Path) -> None:
    lines = [l for l in err.splitlines() if l.strip()]
    assert "Traceback" not in err, err
    if code == 0:
        return
    assert code == 1, (code, err)
    assert lines and all(l.startswith(("cosim: error:", "cosim: regress:")) for l in lines), err
    first = lines[0]
    # a loading problem names the file; a failed run names the variant, unit and time
    assert str(path.parent) in first or "variant" in first or "command line" in first, first


def test_the_base_scenario_runs(tmp_path):
    path = tmp_path / "base.yaml"
    path.write_text(yaml.safe_dump(BASE))
    code, err = _cli(["run", str(path), "--out", str(tmp_path / "out"), "--no-figures", "--quiet"])
    assert code == 0, err


@given(text=mutated())
def test_fuzz_mutated_scenarios_run_or_give_one_line(tmp_path_factory, text):
    folder = tmp_path_factory.mktemp("fz")
    path = folder / "s.yaml"
    path.write_text(text, encoding="utf-8")
    code, err = _cli(["run", str(path), "--out", str(folder / "out"), "--no-figures", "--quiet"])
    _check(code, err, path)
    code, err = _cli(["regress", str(path), "--baselines", str(folder / "b")])
    _check(code, err, path)


@given(data=st.binary(max_size=300))
def test_fuzz_arbitrary_bytes_are_refused_with_one_line(tmp_path_factory, data):
    folder = tmp_path_factory.mktemp("fzb")
    path = folder / "s.yaml"
    path.write_bytes(data)
    for argv in (["run", str(path), "--out", str(folder / "o"), "--quiet"], ["tune", str(path)],
                 ["sweep", str(path), "--quiet"], ["export-ssp", str(path), "-o", str(folder / "x.ssp")]):
        code, err = _cli(argv)
        assert code != 0
        _check(code, err, path)


# any text, and number texts (non-finite and overflowing ones included) on a known name
SET_TEXTS = st.one_of(st.text(max_size=40),
                      st.floats().map(lambda x: f"plant.m={x!r}"),
                      st.floats().map(lambda x: f"plant.m = {x:.3e}9 "))  # 1.798e+3089: overflows


@given(text=SET_TEXTS)
@example(text="plant.m=1e999")
@example(text="plant.m=-inf")
@example(text="plant.m=NaN")
def test_fuzz_set_values_parse_or_are_refused(text):
    raw = text.partition("=")[2].strip()
    try:
        number = float(raw)
    except ValueError:
        number = None
    try:
        o = parse_override(text)
    except ScenarioError as exc:
        assert str(exc).startswith("command line: --set ") and "\n" not in str(exc)
        if text.startswith("plant.m"):  # a known name: refused only for a non-finite number
            assert number is not None and not math.isfinite(number), str(exc)
    else:
        assert "=" in text
        if isinstance(o.value, str):
            assert number is None or raw.startswith(("'", '"'))  # a number text is read as one
        else:
            assert isinstance(o.value, float) and math.isfinite(o.value), o.value
            if number is not None:
                assert o.value == number


@given(texts=st.lists(st.text(max_size=25), max_size=3))
def test_fuzz_set_on_a_scenario(tmp_path_factory, texts):
    folder = tmp_path_factory.mktemp("fzs")
    path = folder / "s.yaml"
    path.write_text(yaml.safe_dump(BASE))
    argv = ["run", str(path), "--out", str(folder / "o"), "--no-figures", "--quiet"]
    for t in texts:
        argv += ["--set", t]
    code, err = _cli(argv)
    _check(code, err, path)


SECTIONS = {
    "tune": {"objective": {"e_A": 1.0}, "evaluations": 1, "parameters": {"pd": {"controller.Kp": {"relative": 2}}}},
    "sweep": {"samples": 2, "seed": 1, "parameters": {"controller.Kp": {"uniform": [50, 150]}}},
}


@given(which=st.sampled_from(sorted(SECTIONS)), path=st.integers(0, 50), value=VALUES)
def test_fuzz_tune_and_sweep_sections_parse_or_give_one_line(tmp_path_factory, which, path, value):
    from cosim.sweep.spec import load_sweep

    section = SECTIONS[which]
    paths = list(_paths(section))
    doc = dict(BASE)
    doc[which] = _mutate(section, paths[path % len(paths)], "replace", value, "x")
    folder = tmp_path_factory.mktemp("fzt")
    p = folder / "s.yaml"
    p.write_text(yaml.safe_dump(doc, allow_unicode=True))
    with _bounded():
        try:
            load_sweep(p) if which == "sweep" else load_scenario(p)
        except ScenarioError as exc:  # one located line per problem
            assert all(line.startswith(str(p)) for line in str(exc).splitlines()), str(exc)


FOUND = {  # files that found defects (each was a traceback before its fix)
    "deep": ("[" * 20000 + "]" * 20000, "nested too deeply"),
    "binary": (b"\x00\xc3\x28\xff\xfe", "not UTF-8 text"),
    "bigint": ("stop_time: " + "9" * 400 + "\nstep_size: 1\ncomponents: {}\n", "integer too large for a float"),
    "value_tag": ("=", "expected a mapping of keys"),  # YAML's '=' value tag had no constructor
    "empty_mapping": ("{}\n", "components: missing required key"),  # after DefaultExperiment support
    "python_tag": ("stop_time: !!python/object:os.system ls\nstep_size: 1\ncomponents: {}\n",
                   "stop_time: expected a number"),
    "bomb": ("stop_time: 1\nstep_size: 0.1\ncomponents:\n  p: {component: pd, options: {x: ["
             + "".join(f"&{c} [{', '.join(['*' + p] * 10) if p else ', '.join(['1'] * 10)}], "
                       for c, p in zip("abcdef", ["", "a", "b", "c", "d", "e"]))
             + "[" + ", ".join(["*f"] * 10) + "]]}}\n", "expands to more than 200000 values"),
}


@pytest.mark.parametrize("name", sorted(FOUND))
def test_found_cases_stay_fixed(tmp_path, name):
    content, message = FOUND[name]
    path = tmp_path / f"{name}.yaml"
    if isinstance(content, bytes):
        path.write_bytes(content)
    else:
        path.write_text(content)
    code, err = _cli(["run", str(path), "--out", str(tmp_path / "o"), "--quiet"])
    lines = err.strip().splitlines()
    assert code == 1 and all(l.startswith(f"cosim: error: {path}") for l in lines) and message in err, err
    code, err = _cli(["run", str(tmp_path), "--quiet"])  # a folder
    assert code == 1 and "is a folder, not a scenario file" in err
