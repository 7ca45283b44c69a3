"""The project's models, importable as ``cosim.components.<name>``."""
