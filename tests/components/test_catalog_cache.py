"""The catalog's component cache: built once, kept as a pickle keyed by the sources, the
same functions when loaded back (bit for bit), and a broken cache file is rebuilt."""

import numpy as np

from cosim import components


def test_cached_component_is_the_same_and_a_broken_file_is_rebuilt(tmp_path, monkeypatch):
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    components._cached.cache_clear()
    built = components.load("pd")
    files = list((tmp_path / "cosim" / "components").glob("pd-*.pickle"))
    assert len(files) == 1
    components._cached.cache_clear()
    loaded = components.load("pd")  # from the pickle
    assert loaded is not built
    x, u, p = [], [0.1, -0.2, 0.3, 0.0, 0.12, -0.18, 0.0, 0.0, 0.0, 0.0], built.default_parameters()
    assert np.array_equal(np.array(built.output(0.0, x, u, p)), np.array(loaded.output(0.0, x, u, p)))
    files[0].write_bytes(b"not a pickle")
    components._cached.cache_clear()
    again = components.load("pd")
    assert np.array_equal(np.array(again.output(0.0, x, u, p)), np.array(built.output(0.0, x, u, p)))
    assert files[0].read_bytes() != b"not a pickle"  # rewritten
    components._cached.cache_clear()
