"""The atomic-write pieces: the deferred-interrupt guard every results writer uses, the
whole-file writer and the recovery of a folder left aside by the two-rename fallback.
(The writer stopped at each of its steps: tests/cli/test_run_signals.py.)"""

import os
import signal

import pytest

from cosim.errors import CosimError
from cosim.report.atomic import (
    ResultsFolderError, WriteInterrupted, deferred_interrupts, recover, staging_folder, swap_in, write_text,
)


@pytest.mark.parametrize("signum, status", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_in_the_guard_is_raised_after_the_block(signum, status):
    done, before = [], signal.getsignal(signal.SIGINT)
    with pytest.raises(WriteInterrupted) as caught:
        with deferred_interrupts():
            os.kill(os.getpid(), signum)
            done.append("after the signal")  # the block goes on
    assert done == ["after the signal"] and caught.value.exit_status == status
    assert isinstance(caught.value, KeyboardInterrupt)
    assert signal.getsignal(signal.SIGINT) is before  # handlers restored


def test_nested_guards_raise_once_at_the_outermost_and_the_blocks_error_wins():
    order = []
    with pytest.raises(WriteInterrupted):
        with deferred_interrupts():
            with deferred_interrupts():
                os.kill(os.getpid(), signal.SIGINT)
            order.append("inner ended quietly")
    assert order == ["inner ended quietly"]
    with pytest.raises(ValueError, match="disk"):
        with deferred_interrupts():
            os.kill(os.getpid(), signal.SIGINT)
            raise ValueError("disk full")


def test_write_text_replaces_the_file_whole(tmp_path):
    path = tmp_path / "sub" / "b.json"
    write_text(path, "old\n")
    write_text(path, "new\n")
    assert path.read_text() == "new\n"
    assert sorted(p.name for p in path.parent.iterdir()) == ["b.json"]  # no temporary left


def test_a_folder_left_aside_by_a_killed_two_rename_swap_is_put_back(tmp_path):
    out = tmp_path / "res"
    dead = 2 ** 22 + 17  # no such process
    aside = tmp_path / f".res.old-{dead}"
    aside.mkdir()
    (aside / "pd.csv").write_text("old")
    stage = staging_folder(out)  # the next write puts it back first
    assert (out / "pd.csv").read_text() == "old" and not aside.exists()
    (stage / "pd.csv").write_text("new")
    swap_in(stage, out)
    assert (out / "pd.csv").read_text() == "new" and not stage.exists()
    assert not recover(out)  # nothing to put back


def test_the_two_rename_fallback_swaps_too(tmp_path, monkeypatch):
    monkeypatch.setenv("COSIM_TEST_NO_EXCHANGE", "1")
    out = tmp_path / "res"
    for text in ("one", "two"):
        stage = staging_folder(out)
        (stage / "pd.csv").write_text(text)
        swap_in(stage, out)
    assert (out / "pd.csv").read_text() == "two"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["res"]


def test_errors_are_cosim_errors():
    assert issubclass(ResultsFolderError, CosimError) and issubclass(ResultsFolderError, OSError)
