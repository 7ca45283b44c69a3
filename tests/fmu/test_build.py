"""Building: reproducible bytes, skip when unchanged, archive layout, exported symbols,
and the sources rebuilding with ``fmpy compile`` (CMake)."""

import ctypes
import shutil
import subprocess
import zipfile

import pytest
from fmpy import extract
from fmpy.validation import validate_fmu

from cosim.build import FmuBuildError, build_fmu
from cosim.build.zipped import read_guid

from fmu_toys import accumulator, oscillator

pytestmark = pytest.mark.needs_cc


def test_fmus_validate(toy_fmus):
    for path in toy_fmus.values():
        assert validate_fmu(str(path)) == []


def test_same_input_gives_byte_identical_fmu(tmp_path, toy_fmus):
    again = build_fmu(accumulator(), tmp_path / "elsewhere", force=True)
    assert again.read_bytes() == toy_fmus["accumulator"].read_bytes()


def test_unchanged_component_is_not_rebuilt(tmp_path):
    path = build_fmu(accumulator(), tmp_path)
    stamp = path.stat().st_mtime_ns
    assert build_fmu(accumulator(), tmp_path) == path
    assert path.stat().st_mtime_ns == stamp
    old = read_guid(path)
    build_fmu(accumulator(max_step=0.02), tmp_path)  # a change rebuilds
    assert read_guid(path) != old



def test_another_compiler_changes_the_guid(monkeypatch):
    """A stale FMU is not reused after CC or the compiler's version changed."""
    from cosim.build import builder as build
    import cosim.toolchain as toolchain

    def guid():
        return build.generate_sources(accumulator()).guid

    here = guid()
    monkeypatch.setattr(toolchain, "find_c_compiler", lambda: "/opt/a/bin/cc")
    monkeypatch.setattr(toolchain, "_version_line", lambda path: "cc (A) 12.2.0")
    a = guid()
    assert guid() == a  # the same identity, the same token
    monkeypatch.setattr(toolchain, "_version_line", lambda path: "cc (A) 13.1.0")
    a_newer = guid()
    monkeypatch.setattr(toolchain, "find_c_compiler", lambda: "/opt/b/bin/cc")
    b_newer = guid()
    assert len({here, a, a_newer, b_newer}) == 4

def test_archive_layout(toy_fmus):
    with zipfile.ZipFile(toy_fmus["oscillator"]) as zf:
        names = zf.namelist()
        infos = zf.infolist()
    assert names[0] == "modelDescription.xml"
    assert "binaries/linux64/oscillator.so" in names
    for f in ("cosim_core.c", "fmi2_functions.c", "cosim_component.h", "oscillator_config.c",
              "oscillator_casadi.c", "fmi2Functions.h", "fmi2FunctionTypes.h",
              "fmi2TypesPlatform.h"):
        assert f"sources/{f}" in names
    assert {i.date_time for i in infos} == {(1980, 1, 1, 0, 0, 0)}


def test_only_fmi2_symbols_are_exported(tmp_path, toy_fmus):
    nm = shutil.which("nm")
    if nm is None:
        pytest.skip("nm not available")
    folder = extract(str(toy_fmus["oscillator"]), str(tmp_path / "x"))
    lib = f"{folder}/binaries/linux64/oscillator.so"
    out = subprocess.run([nm, "-D", "--defined-only", lib], capture_output=True, text=True,
                         check=True).stdout
    names = [line.split()[-1] for line in out.splitlines() if line.strip()]
    assert names and all(n.startswith("fmi2") for n in names), names
    assert len(names) == 44  # every FMI 2.0 function, ME and CS
    dll = ctypes.CDLL(lib)
    dll.fmi2GetVersion.restype = ctypes.c_char_p
    assert dll.fmi2GetVersion() == b"2.0"


def test_fmpy_compile_rebuilds_from_sources(tmp_path, toy_fmus):
    if shutil.which("cmake") is None:
        pytest.skip("cmake not available")
    from fmpy import simulate_fmu
    from fmpy.build import build_platform_binary

    folder = extract(str(toy_fmus["accumulator"]), str(tmp_path / "unzipped"))
    so = tmp_path / "unzipped/binaries/linux64/accumulator.so"
    so.unlink()
    (tmp_path / "cmake").mkdir()
    build_platform_binary(folder, build_dir=tmp_path / "cmake", all_warnings=True)
    assert so.is_file()
    rebuilt = simulate_fmu(folder, stop_time=0.5, output_interval=0.05,
                           start_values={"s_0": 0.5})
    original = simulate_fmu(str(toy_fmus["accumulator"]), stop_time=0.5, output_interval=0.05,
                            start_values={"s_0": 0.5})
    assert (rebuilt["y"] == original["y"]).all()


def test_compile_error_names_the_component(tmp_path, monkeypatch):
    monkeypatch.setenv("CC", "/bin/false")
    with pytest.raises(FmuBuildError, match="FMU oscillator: .* failed"):
        build_fmu(oscillator(), tmp_path, force=True)
