"""Exception bases. The CLI prints a ``CosimError`` as one line and exits non-zero.

Concrete errors subclass both ``CosimError`` and the builtin that fits
(``ValueError``, ``FileNotFoundError``, ``RuntimeError``), so callers can catch either.
"""

__all__ = ["CosimError"]


class CosimError(Exception):
    """An error with a message a user can act on (names the file, key or variable)."""
