"""Shared test configuration: the ``needs_cc`` marker skips where no C compiler exists
(the same rule as building: :func:`cosim.toolchain.have_c_compiler`); with ``CI=true`` a
missing compiler is an error and a skip is a failure unless tests/ci_skips.py allows it;
FMUs built by the tests go to a temporary folder (``COSIM_FMU_DIR``), never into the
checkout's fmus/; the catalog's FMUs are compiled once per session (``catalog_fmu``)."""

import os

import pytest
from hypothesis import HealthCheck, settings

# Property-based tests: a bounded profile for CI (the default) and a long one for local
# runs: HYPOTHESIS_PROFILE=long python -m pytest tests/ -k fuzz
settings.register_profile("ci", max_examples=40, deadline=None, derandomize=True,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
settings.register_profile("long", max_examples=1000, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow, HealthCheck.function_scoped_fixture])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

from ci_skips import (pytest_configure, pytest_make_collect_report,  # noqa: F401 (hooks)
                      pytest_report_header, pytest_runtest_makereport)
from cosim.toolchain import have_c_compiler


def pytest_collection_modifyitems(config, items):
    if have_c_compiler():
        return
    skip = pytest.mark.skip(reason="no C compiler on this machine")
    for item in items:
        if "needs_cc" in item.keywords:
            item.add_marker(skip)


@pytest.fixture
def compiled_names(tmp_path, monkeypatch):
    """An empty compile cache, and the names of the C files compiled from here on."""
    import cosim.master.engines.compiled as compiled

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    monkeypatch.setattr(compiled, "_PARTS", {})
    names: list[str] = []
    real = compiled.compile_library

    def counting(name, *args, **kwargs):
        names.append(name)
        return real(name, *args, **kwargs)

    monkeypatch.setattr(compiled, "compile_library", counting)
    return names


@pytest.fixture(autouse=True, scope="session")
def _fmus_outside_the_checkout(tmp_path_factory):
    old = os.environ.get("COSIM_FMU_DIR")
    os.environ["COSIM_FMU_DIR"] = str(tmp_path_factory.mktemp("fmus"))
    yield
    if old is None:
        os.environ.pop("COSIM_FMU_DIR", None)
    else:
        os.environ["COSIM_FMU_DIR"] = old


@pytest.fixture(scope="session")
def catalog_fmu(tmp_path_factory):
    """``catalog_fmu(name, fmi_version="2.0") -> Path``: the FMU of catalog component
    ``name`` built without options, compiled once per session into a folder of its own
    (the default FMU folder's files are overwritten by builds with options). The
    catalog-wide tests (tests/fmu: test_fmi3, test_call_sequences, test_cli_build) and
    the block families' FMU tests all use it: compiling the catalog's ~35 components is
    most of what they cost."""
    from cosim.build import build_fmu
    from cosim.components import load

    out = tmp_path_factory.mktemp("catalog_fmus")
    built = {}

    def get(name: str, fmi_version: str = "2.0"):
        if (name, fmi_version) not in built:
            built[name, fmi_version] = build_fmu(load(name), out, fmi_version=fmi_version)
        return built[name, fmi_version]

    return get


FOREIGN_FMUS = ("stairs", "label", "gear", "decay", "pulse")


def build_foreign_fmu(name: str, out_dir):
    """tests/master/foreign_fmu/NAME.c + NAME.xml compiled and zipped into out_dir/NAME.fmu:
    small hand-written FMI 2.0 CS FMUs, independent of cosim's wrapper."""
    import subprocess
    import zipfile
    from pathlib import Path

    import fmpy

    from cosim.toolchain import find_c_compiler

    here = Path(__file__).resolve().parent / "master" / "foreign_fmu"
    out_dir = Path(out_dir)
    so = out_dir / f"{name}.so"
    subprocess.run([find_c_compiler(), "-std=c99", "-O2", "-fPIC", "-ffp-contract=off", "-shared",
                    f"-I{Path(fmpy.__file__).parent / 'c-code'}", f"-I{here}", str(here / f"{name}.c"),
                    "-o", str(so), "-lm"], check=True)
    path = out_dir / f"{name}.fmu"
    with zipfile.ZipFile(path, "w") as z:
        z.writestr("modelDescription.xml", (here / f"{name}.xml").read_text())
        z.writestr(f"binaries/{fmpy.platform}/{name}.so", so.read_bytes())
    so.unlink()
    return path


@pytest.fixture(scope="session")
def foreign_fmus(tmp_path_factory):
    """{name: path} of the hand-written test FMUs (see :func:`build_foreign_fmu`)."""
    out = tmp_path_factory.mktemp("foreign_fmus")
    return {name: build_foreign_fmu(name, out) for name in FOREIGN_FMUS}
