"""Where cosim keeps what it can rebuild: ``$XDG_CACHE_HOME/cosim/<kind>`` (an absolute
XDG_CACHE_HOME only, as the XDG spec says), else ``~/.cache/cosim/<kind>``.

Kinds in use: ``fmus`` (FMUs built outside a checkout), ``compiled`` (the engines'
compiled C), ``components`` (catalog components between processes), ``archives`` (FMU
archives extracted once per content), ``ssp`` (FMUs unpacked from SSP files), ``figures`` (drawn figures, by plot data). Every
entry is keyed by content, so a stale entry is never used and any folder may be deleted.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["cache_dir"]


def cache_dir(kind: str) -> Path:
    """The cache folder for ``kind`` (not created here)."""
    xdg = os.environ.get("XDG_CACHE_HOME", "")
    base = Path(xdg) if xdg and Path(xdg).is_absolute() else Path.home() / ".cache"
    return base / "cosim" / kind
