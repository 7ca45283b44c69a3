"""The CMAC network as CasADi expressions: receptive fields, output, adaptation rates.

Shapes (n_i network inputs, n_k receptive fields, n_j outputs)::

    x      n_i x 1    network input (signed distances or sliding variables)
    m      n_i x n_k  centres m_ik          (eq. 21, "translation")
    sigma  n_i x n_k  widths sigma_ik > 0   (eq. 21, "dilation")
    W      n_k x n_j  weights w_kj          (eq. 23)
    Delta  n_k x 1    receptive fields b_k  (eq. 22)

The adaptation rates are the gradient laws written out in the package readme: the
weight law (25) with the sign that makes the Lyapunov derivative negative for a positive
input gain, and the centre/width laws (27)-(28) with the receptive-field gradient that the
print drops.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

__all__ = ["receptive_fields", "network_output", "AdaptationRates", "adaptation_rates"]


def receptive_fields(x: ca.SX, m: ca.SX, sigma: ca.SX) -> ca.SX:
    """Delta (n_k x 1): b_k = exp(-sum_i (x_i - m_ik)^2 / sigma_ik^2), eqs. (21)-(22)."""
    n_k = m.shape[1]
    z = (ca.repmat(x, 1, n_k) - m) / sigma
    return ca.exp(-ca.sum1(z * z)).T


def network_output(W: ca.SX, delta: ca.SX) -> ca.SX:
    """CMAC output O_j = sum_k w_kj b_k (n_j x 1), eq. (24)."""
    return W.T @ delta


@dataclass(frozen=True)
class AdaptationRates:
    """Time derivatives of the adaptive parameters, shaped like W, m and sigma."""

    W: ca.SX
    m: ca.SX
    sigma: ca.SX


def adaptation_rates(
    x: ca.SX,
    m: ca.SX,
    sigma: ca.SX,
    W: ca.SX,
    r: ca.SX,
    gain_w: ca.SX,
    gain_m: ca.SX,
    gain_sigma: ca.SX,
) -> AdaptationRates:
    """Gradient adaptation laws driven by the error signal r (n_j x 1).

    W_dot_kj     = gain_w r_j b_k
    m_dot_ik     = gain_m     sum_j r_j w_kj b_k 2 (x_i - m_ik)   / sigma_ik^2
    sigma_dot_ik = gain_sigma sum_j r_j w_kj b_k 2 (x_i - m_ik)^2 / sigma_ik^3

    i.e. theta_dot = gain * (d O / d theta)^T r: each law moves the output O along r.
    With a positive input gain and r = d_s this decreases 1/2 d_s^2 (package readme).
    """
    n_i, n_k = m.shape
    delta = receptive_fields(x, m, sigma)
    d = ca.repmat(x, 1, n_k) - m
    # p_k = b_k sum_j r_j w_kj, shared by every input i.
    p = ca.repmat((delta * (W @ r)).T, n_i, 1)
    return AdaptationRates(
        W=gain_w * (delta @ r.T),
        m=gain_m * 2.0 * d / (sigma * sigma) * p,
        sigma=gain_sigma * 2.0 * d * d / (sigma * sigma * sigma) * p,
    )
