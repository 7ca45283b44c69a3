"""Studies of the models, importable as ``cosim.analysis.<name>``."""
