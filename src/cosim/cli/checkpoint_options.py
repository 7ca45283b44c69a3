"""``--checkpoint-every S`` and ``--resume DIR`` of ``cosim run``: a long run that a kill,
a reboot or a Ctrl-C does not lose.

A run with checkpoints works in ``OUT.running/`` beside its results folder ``OUT``: its
data file streams there, ``checkpoints/`` holds the newest checkpoint files
(:mod:`cosim.master.checkpoint`) and ``resume.json`` the command line. ``cosim run
--resume OUT`` (or ``--resume OUT.running``) reads that command line back, reopens the
file, restores every unit, sink and accumulator from the latest checkpoint and goes on;
the recording and metrics are those of an uninterrupted run, bit for bit. Once written,
``OUT`` is swapped in as by any run and ``OUT.running`` is gone. Checkpoints are of one
run: one variant per command (``--variant``), so long variants run side by side.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
from pathlib import Path

from cosim.errors import CosimError

__all__ = ["add_checkpoint_options", "CheckpointOptionError", "work_folder", "start_work", "resume_argv",
           "run_identity_of", "RESUME_FILE"]

RESUME_FILE = "resume.json"
_RESUME_FORMAT = 1


class CheckpointOptionError(CosimError, ValueError):
    """``--checkpoint-every``/``--resume`` that cannot be used (names the option or folder)."""


def add_checkpoint_options(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--checkpoint-every", type=float, metavar="S",
                        help="save every unit's state every S simulated seconds into OUT.running/, so a run "
                             "that is killed can go on with --resume (one variant: --variant)")
    parser.add_argument("--resume", metavar="DIR",
                        help="continue the killed run whose results folder (or OUT.running folder) is DIR, "
                             "with the command line it was started with")


def work_folder(out: Path) -> Path:
    """Where a run with checkpoints into results folder ``out`` works."""
    return out.parent / f"{out.name}.running"


def start_work(out: Path, argv: list[str], every_s: float) -> Path:
    """The work folder of a new run with checkpoints (``argv``: its ``cosim run``
    arguments, kept for ``--resume``); refuses one that holds another run's checkpoints."""
    if isinstance(every_s, bool) or not (math.isfinite(every_s) and every_s > 0):
        raise CheckpointOptionError(f"--checkpoint-every {every_s!r}: a number of seconds > 0")
    work = work_folder(out)
    if (work / RESUME_FILE).exists():
        raise CheckpointOptionError(f"{work}: a run with checkpoints was left here; continue it with "
                                    f"cosim run --resume {out}, or remove {work} to start anew")
    work.mkdir(parents=True, exist_ok=True)
    doc = {"format": _RESUME_FORMAT, "cwd": str(Path.cwd()), "argv": list(argv)}
    (work / RESUME_FILE).write_text(json.dumps(doc, indent=2) + "\n", encoding="utf-8")
    return work


def resume_argv(folder: str | Path) -> tuple[Path, list[str], str | None]:
    """The work folder of ``folder`` (a results folder or its ``.running`` folder), the
    ``cosim run`` arguments its run was started with, and the folder it was started in."""
    folder = Path(folder)
    candidates = [folder, work_folder(folder)] if not folder.name.endswith(".running") else [folder]
    work = next((c for c in candidates if (c / RESUME_FILE).is_file()), None)
    if work is None:
        raise CheckpointOptionError(f"--resume {folder}: no run with checkpoints to continue there "
                                    f"(looked for {' and '.join(str(c / RESUME_FILE) for c in candidates)})")
    try:
        doc = json.loads((work / RESUME_FILE).read_text(encoding="utf-8"))
        if doc.get("format") != _RESUME_FORMAT:
            raise ValueError(f"format {doc.get('format')!r}, this cosim reads {_RESUME_FORMAT}")
        argv, cwd = [str(a) for a in doc["argv"]], doc.get("cwd")
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise CheckpointOptionError(f"--resume {folder}: {work / RESUME_FILE} unreadable: {exc}") from None
    return work, argv, cwd


def run_identity_of(scenario_path, variant: str, argv: list[str]) -> tuple[tuple[str, str], ...]:
    """What a run with checkpoints is (a resume against anything else is refused): the
    scenario file's sha256, the variant and the command line."""
    try:
        digest = hashlib.sha256(Path(scenario_path).read_bytes()).hexdigest()
    except OSError:
        digest = "(unreadable)"
    return (("scenario sha256", digest), ("variant", variant), ("command line", json.dumps(argv)))
