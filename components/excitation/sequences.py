"""The excitation's precomputed tables, in plain Python: maximum-length PRBS bits from a
Fibonacci LFSR, Schroeder phases, and the harmonics each channel of a multisine carries.

Kept apart from the CasADi component so that tests (and the fit engineer) can compute the
same sequences without building a Component.
"""

from __future__ import annotations

import math

__all__ = ["PRBS_TAPS", "prbs_bits", "schroeder_phases", "channel_harmonics"]

#: register length n -> feedback taps of a primitive polynomial x^n + ... + 1 (one per
#: order; each gives period 2^n - 1, checked in tests/components/excitation).
PRBS_TAPS: dict[int, tuple[int, ...]] = {
    2: (2, 1), 3: (3, 2), 4: (4, 3), 5: (5, 3), 6: (6, 5), 7: (7, 6), 8: (8, 6, 5, 4),
    9: (9, 5), 10: (10, 7), 11: (11, 9), 12: (12, 11, 10, 4), 13: (13, 12, 11, 8),
    14: (14, 13, 12, 2), 15: (15, 14), 16: (16, 15, 13, 4),
}


def prbs_bits(order: int, seed: int, shift: int = 0) -> list[int]:
    """One period (2^order - 1 bits, 0 or 1) of the maximum-length sequence whose register
    starts at ``seed`` (1 .. 2^order - 1), rotated left by ``shift`` bits.

    Every nonzero register lies on the one cycle of a primitive polynomial, so another
    seed gives the same sequence shifted: the seed picks the phase."""
    taps = PRBS_TAPS[order]
    if not 1 <= seed < 2**order:
        raise ValueError(f"seed must be in 1..{2**order - 1} for order {order}, got {seed}")
    n, reg, out = 2**order - 1, seed, []
    for _ in range(n):
        out.append(reg & 1)
        fb = 0
        for tap in taps:
            fb ^= (reg >> (order - tap)) & 1
        reg = (reg >> 1) | (fb << (order - 1))
    s = shift % n
    return out[s:] + out[:s]


def schroeder_phases(n: int) -> list[float]:
    """Schroeder's phases phi_j = -pi j (j - 1) / n, j = 1..n, for n equal-amplitude
    harmonics: a flat spectrum with a crest factor near sqrt(2) instead of sqrt(2 n)."""
    return [-math.pi * j * (j - 1) / n for j in range(1, n + 1)]


def channel_harmonics(first: int, last: int, channels: int) -> list[list[int]]:
    """The harmonics first..last dealt out in turn: channel c gets first + c, first + c +
    channels, ... so that no two channels share a frequency (uncorrelated over a period)."""
    return [list(range(first + c, last + 1, channels)) for c in range(channels)]
