"""Structural properties of a linearisation: poles, controllability, observability.

Ranks are the dimensions of the controllable subspace span{B, AB, A^2 B, ...} (and of
the observable one, from (A^T, C^T)), computed with orthogonalised Krylov blocks: the
raw controllability matrix [B, AB, ..., A^(n-1) B] is useless for a stiff plant
(damping over a small inertia puts poles decades apart), its columns all turn towards
the fastest eigenvector.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import numpy as np

__all__ = ["LinearProperties", "properties", "controllability_rank", "observability_rank"]

RANK_TOLERANCE = 1e-10  # relative to the norms of A and B: below this counts as zero


def _krylov_dimension(A: np.ndarray, B: np.ndarray) -> int:
    """Dimension of span{B, AB, A^2 B, ...} by orthogonal block Krylov (staircase) steps.

    Each new block A V is orthogonalised against the basis found so far (twice, for
    rounding) before its rank is taken, so the directions of a stiff A do not collapse
    onto the dominant eigenvector as the raw powers A^k B do.
    """
    n = A.shape[0]
    if n == 0 or B.size == 0:
        return 0
    tol = RANK_TOLERANCE * max(np.linalg.norm(A, 2), np.linalg.norm(B, 2), 1e-300)
    basis = np.zeros((n, 0))
    block = B
    while basis.shape[1] < n:
        for _ in range(2):
            block = block - basis @ (basis.T @ block)
        if block.size == 0:
            break
        u, s, _ = np.linalg.svd(block, full_matrices=False)
        keep = s > tol
        if not np.any(keep):
            break
        new = u[:, keep]
        basis = np.hstack([basis, new])
        block = A @ new
    return basis.shape[1]


def controllability_rank(A: np.ndarray, B: np.ndarray) -> int:
    """Dimension of the controllable subspace of (A, B)."""
    return _krylov_dimension(np.asarray(A, float), np.asarray(B, float))


def observability_rank(A: np.ndarray, C: np.ndarray) -> int:
    """Dimension of the observable subspace of (A, C)."""
    return _krylov_dimension(np.asarray(A, float).T, np.asarray(C, float).T)


@dataclass(frozen=True)
class LinearProperties:
    """Poles (sorted by real part, then imaginary) and the two ranks."""

    poles: tuple[complex, ...]
    controllability_rank: int
    observability_rank: int
    n_states: int

    @property
    def stable(self) -> bool:
        return all(p.real < 0 for p in self.poles)

    def as_dict(self) -> dict:
        return {
            "poles": [[p.real, p.imag] for p in self.poles],
            "controllability_rank": self.controllability_rank,
            "observability_rank": self.observability_rank,
            "n_states": self.n_states,
            "stable": self.stable,
        }


def properties(sys: control.StateSpace) -> LinearProperties:
    """Poles and ranks of ``sys``."""
    A, B, C = (np.asarray(m, float) for m in (sys.A, sys.B, sys.C))
    poles = np.linalg.eigvals(A) if A.size else np.zeros(0, complex)
    ordered = sorted((complex(p) for p in poles), key=lambda p: (p.real, p.imag))
    return LinearProperties(
        poles=tuple(ordered),
        controllability_rank=controllability_rank(A, B),
        observability_rank=observability_rank(A, C),
        n_states=A.shape[0],
    )
