"""Shared test configuration: the ``needs_cc`` marker skips where no C compiler exists
(the same rule as building: :func:`cosim.fmu.build.have_c_compiler`)."""

import pytest

from cosim.fmu.build import have_c_compiler


def pytest_collection_modifyitems(config, items):
    if have_c_compiler():
        return
    skip = pytest.mark.skip(reason="no C compiler on this machine")
    for item in items:
        if "needs_cc" in item.keywords:
            item.add_marker(skip)
