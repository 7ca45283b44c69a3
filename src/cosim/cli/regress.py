"""`cosim regress` (under construction: registers nothing yet)."""

__all__ = ["register"]


def register(subparsers) -> None:
    return None
