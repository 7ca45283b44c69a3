"""tests/ci_skips.py: in CI a skip fails unless allowed, and a missing compiler stops the
run; outside CI skips stay skips. Each case runs a small suite in a fresh pytest process
(serially and on two xdist workers), with the rule installed as tests/conftest.py does."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent

CONFTEST = f"""
import sys
sys.path.insert(0, {str(TESTS)!r})
from ci_skips import *  # noqa: F401,F403 (the hooks)
"""

SAMPLE = """
import pytest

def test_passes():
    pass

def test_declared_dependency_missing():
    pytest.importorskip("no_such_module_for_ci_skips")

def test_allowed_reason():
    pytest.skip("no wine (Debian package wine64)")

@pytest.mark.skip(reason="no chromium (Debian: apt-get install chromium)")
def test_marker_skip():
    pass

@pytest.fixture
def needs_thing():
    pytest.skip("no thing here")

def test_fixture_skip(needs_thing):
    pass

@pytest.mark.xfail(strict=True, reason="known")
def test_expected_failure():
    assert False
"""

MODULE_SKIP = """
import pytest
pytest.skip("no libfoo", allow_module_level=True)

def test_never_collected():
    pass
"""

STATUS = re.compile(r"^(PASSED|FAILED|ERROR|SKIPPED|XFAIL|XPASS) (?:\[\d+\] )?(\S+?)(?::\d+)?(?: - |: |$)")


def _env(ci: bool, **extra) -> dict:
    env = {k: v for k, v in os.environ.items() if not k.startswith("PYTEST_") and k != "CI"}
    if ci:
        env["CI"] = "true"
    env.update(extra)
    return env


def _run(tmp_path: Path, ci: bool, workers: int, source: str = SAMPLE, **env) -> subprocess.CompletedProcess:
    (tmp_path / "conftest.py").write_text(CONFTEST)
    (tmp_path / "test_sample.py").write_text(source)
    args = [sys.executable, "-m", "pytest", "-rA", "-p", "no:cacheprovider", "--rootdir", str(tmp_path)]
    args += ["-p", "no:xdist"] if workers == 0 else ["-n", str(workers)]
    return subprocess.run(args, cwd=tmp_path, env=_env(ci, **env), capture_output=True, text=True,
                          timeout=300)


def _outcomes(stdout: str) -> dict[str, set[str]]:
    """Short-summary status -> the test functions (or files) it names."""
    found: dict[str, set[str]] = {}
    for line in stdout.splitlines():
        m = STATUS.match(line)
        if m:
            found.setdefault(m.group(1), set()).add(m.group(2).split("::")[-1])
    return found


@pytest.mark.parametrize("workers", [0, 2])
def test_in_ci_only_allowed_skips_remain(tmp_path, workers):
    proc = _run(tmp_path, ci=True, workers=workers)
    got = _outcomes(proc.stdout)
    assert proc.returncode == 1, proc.stdout + proc.stderr
    assert got.get("PASSED") == {"test_passes"}, got
    assert got.get("SKIPPED") == {"test_sample.py"}, got  # the one allowed: "no wine ("
    assert proc.stdout.count("no wine (Debian package wine64)") >= 1
    assert got.get("FAILED") == {"test_declared_dependency_missing"}, got
    assert got.get("ERROR") == {"test_marker_skip", "test_fixture_skip"}, got  # skipped at setup
    assert got.get("XFAIL") == {"test_expected_failure"}, got  # an xfail is not a skip
    assert "skipped in CI (CI=true): \"could not import 'no_such_module_for_ci_skips'" in proc.stdout
    assert "CI=true: a skip fails unless its reason starts with one of" in proc.stdout


@pytest.mark.parametrize("workers", [0, 2])
def test_in_ci_a_module_skipped_at_collection_is_a_collection_error(tmp_path, workers):
    proc = _run(tmp_path, ci=True, workers=workers, source=MODULE_SKIP)
    # serially the session is interrupted (2); xdist reports the error and fails (1)
    assert proc.returncode in (pytest.ExitCode.TESTS_FAILED, pytest.ExitCode.INTERRUPTED), proc.stdout
    assert _outcomes(proc.stdout) == {"ERROR": {"test_sample.py"}}
    assert "skipped in CI (CI=true): 'no libfoo'" in proc.stdout


def test_outside_ci_skips_stay_skips_with_their_reasons_even_without_a_compiler(tmp_path):
    proc = _run(tmp_path, ci=False, workers=0, CC=str(tmp_path / "no-such-cc"))
    assert proc.returncode == 0, proc.stdout + proc.stderr
    got = _outcomes(proc.stdout)
    assert set(got) == {"PASSED", "SKIPPED", "XFAIL"}, got
    for reason in ("could not import 'no_such_module_for_ci_skips'", "no wine (Debian package wine64)",
                   "no chromium", "no thing here"):
        assert reason in proc.stdout, reason
    assert "skipped in CI" not in proc.stdout


@pytest.mark.parametrize("workers", [0, 2])
def test_in_ci_no_compiler_is_one_error_before_collection(tmp_path, workers):
    proc = _run(tmp_path, ci=True, workers=workers, CC=str(tmp_path / "no-such-cc"))
    assert proc.returncode == pytest.ExitCode.USAGE_ERROR, proc.stdout + proc.stderr
    errors = [line for line in proc.stderr.splitlines() if line.startswith("ERROR:")]
    assert errors == [f"ERROR: CI=true but no C compiler ($CC='{tmp_path / 'no-such-cc'}' does not exist): "
                      "the needs_cc tests would all skip; install one (Debian: apt-get install gcc)"], proc.stderr
    assert "test_passes" not in proc.stdout  # nothing ran



def test_the_allow_list_is_short_and_each_entry_says_why():
    from ci_skips import ALLOWED_IN_CI, allowed_in_ci

    assert len(ALLOWED_IN_CI) <= 6 and all(len(why) > 20 for why in ALLOWED_IN_CI.values())
    assert allowed_in_ci("no MinGW-w64 (Debian: gcc-mingw-w64-x86-64): win64 build not tried")
    for reason in ("no C compiler on this machine", "could not import 'libcosimpy': No module named 'libcosimpy'",
                   "no chromium (Debian: apt-get install chromium)", "wine cannot start here (exit 1): x",
                   "no git", "neither sanitizers nor valgrind available"):
        assert not allowed_in_ci(reason), reason
