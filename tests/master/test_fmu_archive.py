"""FMU archives from elsewhere (issue 14): entries escaping the extraction folder (``..``,
absolute paths, symbolic links), an archive unpacking past the size limit, a missing or
malformed modelDescription.xml, a binary for another platform, a library that does not
load: each refused with one line naming the file, and nothing written anywhere but one
temporary folder, removed again."""

import os
import stat
import tempfile
import zipfile
from pathlib import Path

import fmpy
import pytest

from cosim.master import FmuLoadError, FmuUnit
from cosim.master.units.fmi import fmi2 as fmu_module

pytestmark = pytest.mark.needs_cc


@pytest.fixture
def sandbox(tmp_path, monkeypatch):
    """A private temporary folder (tempfile's) and working folder, checked empty after."""
    tmp = tmp_path / "tmp"
    work = tmp_path / "work"
    tmp.mkdir()
    work.mkdir()
    monkeypatch.setattr(tempfile, "tempdir", str(tmp))
    monkeypatch.chdir(work)
    yield tmp_path
    assert list(tmp.iterdir()) == [], "an extraction folder was left behind"
    assert list(work.iterdir()) == [], "something was written into the working folder"


def _good_entries(foreign_fmus, name="decay"):
    with zipfile.ZipFile(foreign_fmus[name]) as z:
        return {n: z.read(n) for n in z.namelist()}


def _zip(path: Path, entries, extra=()):
    with zipfile.ZipFile(path, "w") as z:
        for name, data in entries.items():
            z.writestr(name, data)
        for info, data in extra:
            z.writestr(info, data)
    return path


def _refused(path, text):
    with pytest.raises(FmuLoadError) as exc:
        FmuUnit(path, "u")
    msg = str(exc.value)
    assert msg.startswith(f"u: {path}: ") and text in msg and "\n" not in msg, msg
    return msg


@pytest.mark.parametrize("entry, why", [
    ("../escaped.txt", "escapes the extraction folder (..)"),
    ("binaries/../../escaped.txt", "escapes the extraction folder (..)"),
    ("/tmp/escaped.txt", "has an absolute path"),
    ("C:/escaped.txt", "has an absolute path"),
    ("..\\escaped.txt", "escapes the extraction folder (..)"),
])
def test_entries_escaping_the_folder_are_refused_unextracted(foreign_fmus, sandbox, entry, why):
    path = _zip(sandbox / "evil.fmu", {**_good_entries(foreign_fmus), entry: b"x"})
    _refused(path, f"archive entry {entry!r} {why}; refused")
    assert sorted(p.name for p in sandbox.iterdir()) == ["evil.fmu", "tmp", "work"]


def test_a_symbolic_link_is_refused(foreign_fmus, sandbox):
    link = zipfile.ZipInfo("resources/link")
    link.external_attr = (stat.S_IFLNK | 0o777) << 16
    path = _zip(sandbox / "link.fmu", _good_entries(foreign_fmus), [(link, "/etc/passwd")])
    _refused(path, "archive entry 'resources/link' is a symbolic link; refused")


def test_an_archive_past_the_size_limit(foreign_fmus, sandbox, monkeypatch):
    entries = _good_entries(foreign_fmus)
    total = sum(len(v) for v in entries.values()) + 4096
    path = _zip(sandbox / "big.fmu", {**entries, "resources/zeros.bin": bytes(4096)})
    monkeypatch.setattr(fmu_module, "MAX_EXTRACTED_BYTES", total - 1)
    _refused(path, f"the archive unpacks to {total} bytes, more than the limit of {total - 1} bytes; refused")
    # the limit also holds while unpacking (an entry may declare less than it holds)
    with pytest.raises(FmuLoadError, match="unpacks to more than the limit of 100 bytes; refused"):
        fmu_module.extract_fmu(path, limit=100)


@pytest.mark.parametrize("md, text", [
    (None, "no modelDescription.xml in the archive"),
    (b"<fmiModelDescription fmiVersion='2.0'", "cannot read modelDescription.xml: "),
    (b"not xml at all", "cannot read modelDescription.xml: "),
])
def test_missing_or_malformed_model_description(foreign_fmus, sandbox, md, text):
    entries = {k: v for k, v in _good_entries(foreign_fmus).items() if k != "modelDescription.xml"}
    if md is not None:
        entries["modelDescription.xml"] = md
    _refused(_zip(sandbox / "md.fmu", entries), text)


def test_a_binary_for_another_platform_and_one_that_does_not_load(foreign_fmus, sandbox):
    entries = _good_entries(foreign_fmus)
    lib = entries.pop(f"binaries/{fmpy.platform}/decay.so")
    _refused(_zip(sandbox / "win.fmu", {**entries, "binaries/win64/decay.dll": lib}),
             f"no binary for {fmpy.platform}; it has: win64")
    msg = _refused(_zip(sandbox / "bad.fmu", {**entries, f"binaries/{fmpy.platform}/decay.so": b"\x7fELF junk"}),
                   f"cannot load binaries/{fmpy.platform}/decay.so: ")
    assert os.getcwd() == str(sandbox / "work"), msg


def test_a_good_archive_extracts_into_one_temporary_folder_removed_on_close(foreign_fmus, sandbox):
    unit = FmuUnit(foreign_fmus["decay"], "u")
    (folder,) = (sandbox / "tmp").iterdir()
    assert (folder / "modelDescription.xml").is_file()
    unit.close()
    assert not folder.exists()
