"""Each FMU archive is opened and parsed once per `cosim run`: the loader's
DefaultExperiment, the engine choice, the assembly and every unit of every variant ask
:class:`~cosim.master.units.fmi.archive.FmuArchive`, which parses each content once and
extracts it once; fmpy's reader of modelDescription.xml runs once per FMU."""

from __future__ import annotations

import zipfile

import fmpy
import pytest

from cosim.cli import main
from cosim.master.units.fmi import archive

pytestmark = pytest.mark.needs_cc

SCENARIO = """\
stop_time: 0.5
step_size: 0.1
components:
  g:
    fmu: {gear}
    inputs: {{gear: drive, throttle: 40}}
  s:
    fmu: {stairs}
record: [g.v, s.level]
variants:
  slow:
    components: {{g: {{fmu: {gear}, parameters: {{gain: 1.0}}, inputs: {{gear: drive, throttle: 40}}}}}}
  fast:
    components: {{g: {{fmu: {gear}, parameters: {{gain: 2.0}}, inputs: {{gear: drive, throttle: 40}}}}}}
"""


@pytest.fixture
def counted(monkeypatch):
    """Fresh archive caches and counters: {"parsed": fmpy reads, "zips": {path: openings}}."""
    monkeypatch.setattr(archive, "_CACHE", {})
    monkeypatch.setattr(archive, "_DIGESTS", {})
    monkeypatch.setattr(archive, "_EXTRACTED", {})
    seen = {"parsed": 0, "zips": {}, "extracted": 0}
    read = fmpy.read_model_description

    def reading(*args, **kwargs):
        seen["parsed"] += 1
        return read(*args, **kwargs)
    monkeypatch.setattr(fmpy, "read_model_description", reading)
    monkeypatch.setattr(fmpy.model_description, "read_model_description", reading)
    init = zipfile.ZipFile.__init__

    def opening(self, file, *args, **kwargs):
        if isinstance(file, (str, bytes)) or hasattr(file, "__fspath__"):
            name = str(file)
            if name.endswith(".fmu"):
                seen["zips"][name] = seen["zips"].get(name, 0) + 1
        return init(self, file, *args, **kwargs)
    monkeypatch.setattr(zipfile.ZipFile, "__init__", opening)
    extract = archive.extract_fmu

    def extracting(*args, **kwargs):
        seen["extracted"] += 1
        return extract(*args, **kwargs)
    monkeypatch.setattr(archive, "extract_fmu", extracting)
    return seen


@pytest.mark.parametrize("engine", ["python", "c"])
def test_each_archive_is_parsed_once_per_run(foreign_fmus, tmp_path, counted, engine):
    path = tmp_path / "two.yaml"
    path.write_text(SCENARIO.format(gear=foreign_fmus["gear"], stairs=foreign_fmus["stairs"]))
    before = archive.open_count()
    assert main(["run", str(path), "--engine", engine, "--no-figures", "--quiet", "--out", str(tmp_path / "out")]) == 0
    assert archive.open_count() - before == 2  # gear and stairs, whatever asked and how often
    assert counted["parsed"] == 2
    assert counted["extracted"] == 2
    # the file is read for its digest and checks once; extracted once (each a zip opening)
    assert counted["zips"] == {str(foreign_fmus["gear"]): 1, str(foreign_fmus["stairs"]): 1}
    assert (tmp_path / "out" / "slow.csv").is_file() and (tmp_path / "out" / "fast.csv").is_file()
