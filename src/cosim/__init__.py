"""cosim: FMI co-simulation components for model-based design."""

__version__ = "0.1.0"
__all__ = ["__version__"]
