"""Shared test configuration: the ``needs_cc`` marker skips where no C compiler exists."""

import shutil

import pytest


def _have_cc() -> bool:
    return any(shutil.which(cc) for cc in ("cc", "gcc", "clang"))


def pytest_collection_modifyitems(config, items):
    if _have_cc():
        return
    skip = pytest.mark.skip(reason="no C compiler on this machine")
    for item in items:
        if "needs_cc" in item.keywords:
            item.add_marker(skip)
