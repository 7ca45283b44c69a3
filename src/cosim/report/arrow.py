"""Arrow columns of doubles straight from numpy buffers.

``pyarrow.array(ndarray)`` imports pandas (about 0.6 s) when pandas is installed, to
check for its types; a column built from the buffer itself does not, and holds the same
values (no nulls), so the CSV text and Parquet bytes written from it are the same.
"""

from __future__ import annotations

import numpy as np

__all__ = ["float64_column"]


def float64_column(values):
    """A ``pyarrow.float64`` Array of ``values`` (copied only where not contiguous)."""
    import pyarrow as pa

    data = np.ascontiguousarray(values, dtype=np.float64)
    return pa.Array.from_buffers(pa.float64(), len(data), [None, pa.py_buffer(data)])
