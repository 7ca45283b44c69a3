"""Where the build finds the generic wrapper and writes FMUs: the checkout's fmus/ in an
editable install, the shipped package data in a regular install (simulated here by
pointing the module at an installed-looking folder), the user cache without a checkout."""

import shutil
import tomllib
from pathlib import Path

import cosim.build.builder as build
from cosim.build import FmuBuildError, default_fmu_dir, user_cache_fmu_dir

ROOT = Path(__file__).resolve().parents[2]


def test_package_data_ships_exactly_the_wrapper_files():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert config["tool"]["setuptools"]["package-dir"][build.WRAPPER_PACKAGE] == "fmus"
    setup_py = (ROOT / "setup.py").read_text()
    assert f'"{build.WRAPPER_PACKAGE}": ["*.c", "*.h"]' in setup_py
    shipped = sorted(p.name for p in (ROOT / "fmus").iterdir() if p.suffix in (".c", ".h"))
    assert shipped == sorted(build.WRAPPER_FILES)


def test_checkout_wrapper_is_used_from_a_source_tree():
    assert build.wrapper_dir() == ROOT / "fmus"


def test_installed_layout_uses_the_package_data(tmp_path, monkeypatch):
    package = tmp_path / "site-packages" / "cosim" / "fmu"
    data = package / "wrapper_sources"
    data.mkdir(parents=True)
    for name in build.WRAPPER_FILES:
        shutil.copy(ROOT / "fmus" / name, data / name)
    monkeypatch.setattr(build, "__file__", str(package / "build.py"))
    assert build.wrapper_dir() == data
    (data / "cosim_instance.h").unlink()  # incomplete, and no checkout around: an error
    try:
        build.wrapper_dir()
    except FmuBuildError as exc:
        assert "cosim_instance.h" in str(exc) and str(data) in str(exc)
    else:
        raise AssertionError("an incomplete wrapper folder was accepted")


def test_without_a_checkout_fmus_go_to_the_user_cache(tmp_path, monkeypatch):
    monkeypatch.setenv("COSIM_FMU_DIR", str(tmp_path / "env"))
    assert default_fmu_dir() == tmp_path / "env"  # the variable wins (the suite sets it)
    monkeypatch.setenv("COSIM_FMU_DIR", "relative/ignored")
    assert default_fmu_dir(ROOT / "src") == ROOT / "fmus"
    monkeypatch.delenv("COSIM_FMU_DIR")
    outside = tmp_path / "empty"
    outside.mkdir()
    monkeypatch.chdir(outside)
    monkeypatch.setattr(build, "__file__", str(tmp_path / "site" / "cosim" / "fmu" / "build.py"))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert default_fmu_dir() == tmp_path / "xdg" / "cosim" / "fmus"
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/ignored")  # the XDG spec: absolute only
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert user_cache_fmu_dir() == tmp_path / "home" / ".cache" / "cosim" / "fmus"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert default_fmu_dir() == tmp_path / "home" / ".cache" / "cosim" / "fmus"
    # inside a checkout the checkout wins
    assert default_fmu_dir(ROOT / "src") == ROOT / "fmus"
