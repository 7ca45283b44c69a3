"""FMU archives from elsewhere (issue 14): entries escaping the extraction folder (``..``,
absolute paths, symbolic links), an archive unpacking past the size limit, a missing or
malformed modelDescription.xml, a binary for another platform, a library that does not
load: each refused with one line naming the file, and nothing written anywhere but the
temporary folders: the extraction cache (one folder per content, removed at exit) and
one folder per instance (removed on close)."""

import os
import stat
import tempfile
import zipfile
from pathlib import Path

import fmpy
import pytest

from cosim.master import FmuLoadError, FmuUnit
from cosim.master.units.fmi import archive as fmu_module
from cosim.master.units.fmi.archive import clear_extractions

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
    clear_extractions()  # extractions made elsewhere: this test's go into tmp
    yield tmp_path
    clear_extractions()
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


def test_a_good_archive_is_extracted_once_and_each_instance_has_its_own_library(foreign_fmus, sandbox):
    path = foreign_fmus["decay"]
    a = FmuUnit(path, "a")
    (cache,) = (sandbox / "tmp").glob("cosim-fmu-cache-*")
    (extracted,) = cache.iterdir()  # one folder for the content
    assert (extracted / "modelDescription.xml").is_file()
    b = FmuUnit(path, "b")
    assert list(cache.iterdir()) == [extracted]  # not extracted again
    folders = sorted(set((sandbox / "tmp").iterdir()) - {cache})
    assert len(folders) == 2  # one per instance, each with a copy of the library
    libs = [f / "binaries" / fmpy.platform / "decay.so" for f in folders]
    assert all(lib.is_file() and not lib.is_symlink() for lib in libs)
    assert os.stat(libs[0]).st_ino != os.stat(libs[1]).st_ino  # dlopen would share one file's globals
    assert (folders[0] / "modelDescription.xml").resolve() == (extracted / "modelDescription.xml").resolve()
    a.close()
    b.close()
    assert list((sandbox / "tmp").iterdir()) == [cache]  # the instances' folders are gone


def test_the_root_attributes_are_read_by_one_function_for_the_builder_and_the_archive(foreign_fmus, tmp_path):
    from cosim.build.zipped import description_root, read_guid
    from cosim.master.units.fmi.archive import FmuArchive

    path = foreign_fmus["decay"]
    with zipfile.ZipFile(path) as z:
        root = description_root(z)
    archive = FmuArchive.open(path)
    assert root["fmiVersion"] == archive.fmi_version == "2.0"
    assert read_guid(path) == root["guid"] == archive.token
    three = _zip(tmp_path / "three.fmu", {"modelDescription.xml": b'<?xml version="1.0"?>\n<!-- c -->\n'
                                          b'<fmiModelDescription fmiVersion="3.0" instantiationToken="{t}">'})
    assert read_guid(three) == "{t}"  # the start tag alone: the rest is never read
    assert read_guid(_zip(tmp_path / "junk.fmu", {"modelDescription.xml": b"not xml"})) is None
    assert read_guid(tmp_path / "missing.fmu") is None


def test_a_child_process_removes_its_extractions_when_it_ends(foreign_fmus, sandbox, monkeypatch):
    """A multiprocessing child ends with os._exit (no atexit): its cache goes anyway."""
    import multiprocessing

    from cosim.master.units.fmi import open_fmu

    monkeypatch.setenv("TMPDIR", str(sandbox / "tmp"))  # the child's temporary folder
    child = multiprocessing.get_context("spawn").Process(target=open_fmu, args=(str(foreign_fmus["decay"]), "u"))
    child.start()
    child.join(60)
    assert child.exitcode == 0  # it loaded the unit (extracting the archive), then ended
    assert list((sandbox / "tmp").iterdir()) == []
