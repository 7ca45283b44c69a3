"""What may skip in CI: the suite's one rule, installed by tests/conftest.py.

With ``CI=true`` in the environment (``.ci/run`` sets it; CI services do):

* no C compiler is one error before collection (``pytest.UsageError``): the ``needs_cc``
  tests (about 236) would otherwise all skip and the run would still be green;
* a skipped test (or a module skipped at collection) is a failure, saying so, unless its
  reason starts with one of :data:`ALLOWED_IN_CI`. A missing declared dependency
  (libcosimpy, pandas, playwright, ...) is not on the list: those are imported plainly or
  skipped and so fail here. xfail is not a skip and is left alone.

Outside CI every skip stays a skip, with its reason (``-rs`` prints them). The rule runs
in whichever process runs the test, so it holds serially and on pytest-xdist workers
(reports are rewritten before they are sent to the controller)."""

from __future__ import annotations

import os

import pytest

__all__ = ["ALLOWED_IN_CI", "in_ci", "allowed_in_ci", "check_compiler_in_ci",
           "pytest_configure", "pytest_report_header", "pytest_runtest_makereport",
           "pytest_make_collect_report"]

#: reason prefix -> why that skip is legitimate even in CI. Only optional system tools
#: that neither pip nor .ci/run guarantee (it installs MinGW-w64 and wine only as root
#: with apt-get); every one says in the skip which package is missing.
ALLOWED_IN_CI: dict[str, str] = {
    "no MinGW-w64": "MinGW-w64 (gcc-mingw-w64-x86-64) is an optional system package (README, Dependencies)",
    "no wine (": "wine64 is an optional system package; wine present but unable to start is not this",
    "cmake not available": "CMake is optional, only for 'fmpy compile' of sources/ (README, Dependencies)",
    "valgrind not available": "valgrind is optional; the sanitizer fuzz tests run without it",
}


def in_ci() -> bool:
    """Whether this run is CI: ``CI`` is ``true`` (or ``1``), as CI services set it."""
    return os.environ.get("CI", "").strip().lower() in ("true", "1")


def allowed_in_ci(reason: str) -> bool:
    return reason.startswith(tuple(ALLOWED_IN_CI))


def _failure(reason: str) -> str:
    return (f"skipped in CI (CI=true): {reason!r}; a skip in CI must start with one of "
            f"{sorted(ALLOWED_IN_CI)} (tests/ci_skips.py)")


def check_compiler_in_ci() -> None:
    """In CI, no C compiler is a usage error (one line, before any test is collected)."""
    from cosim.toolchain import find_c_compiler

    if in_ci() and find_c_compiler() is None:
        cc = os.environ.get("CC", "").strip()
        where = f"$CC={cc!r} does not exist" if cc else "none of cc, gcc, clang is on PATH"
        raise pytest.UsageError(f"CI=true but no C compiler ({where}): the needs_cc tests would all "
                                "skip; install one (Debian: apt-get install gcc)")


def pytest_configure(config):
    # On xdist the controller configures first and stops the run before any worker starts.
    check_compiler_in_ci()


def pytest_report_header(config):
    if in_ci():
        return f"CI=true: a skip fails unless its reason starts with one of {sorted(ALLOWED_IN_CI)}"
    return None


def _skip_reason(report) -> str | None:
    if not report.skipped or hasattr(report, "wasxfail"):
        return None
    longrepr = report.longrepr
    text = longrepr[2] if isinstance(longrepr, tuple) and len(longrepr) == 3 else str(longrepr)
    return text[len("Skipped: "):] if text.startswith("Skipped: ") else text


def _enforce(report) -> None:
    if not in_ci():
        return
    reason = _skip_reason(report)
    if reason is not None and not allowed_in_ci(reason):
        report.outcome = "failed"
        report.longrepr = _failure(reason)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_makereport(item, call):
    report = yield
    _enforce(report)
    return report


@pytest.hookimpl(wrapper=True)
def pytest_make_collect_report(collector):
    report = yield
    _enforce(report)
    return report
