"""Where the CMAC's adaptive parameters sit in a controller's state vector.

The state is ``[W, m, sigma]`` flattened with readable names: ``W_k_j`` (weight of field
k to output j), then ``m_i_k`` and ``sigma_i_k`` (centre and width of field k along
input i), all 1-based and row-major, so ``W_1_1, W_1_2, W_2_1, ...``.
"""

from __future__ import annotations

from dataclasses import dataclass

import casadi as ca

from cosim.component import Variable
from cosim.components.tracking.interface import clip

__all__ = ["CmacLayout", "ProjectionBounds", "euler_projected", "evenly_spaced"]


def evenly_spaced(low, high, n: int) -> list:
    """n centres from low to high, both ends included (n = 1: the midpoint); numbers or
    CasADi expressions. The CMAC's initial centres and the RBF network's fixed ones."""
    return [low + (k / (n - 1) if n > 1 else 0.5) * (high - low) for k in range(n)]


@dataclass(frozen=True)
class CmacLayout:
    """Sizes of one CMAC: n_inputs (i), n_fields (k), n_outputs (j)."""

    n_inputs: int
    n_fields: int
    n_outputs: int

    @property
    def n_weights(self) -> int:
        return self.n_fields * self.n_outputs

    @property
    def n_field_params(self) -> int:
        return self.n_inputs * self.n_fields

    @property
    def size(self) -> int:
        return self.n_weights + 2 * self.n_field_params

    def state_variables(self, weight_unit: str = "N.m", input_unit: str = "") -> tuple[Variable, ...]:
        """The named state entries in state-vector order."""
        ws = [
            Variable(f"W_{k}_{j}", 0.0, weight_unit, f"weight of receptive field {k} to output {j}")
            for k in range(1, self.n_fields + 1)
            for j in range(1, self.n_outputs + 1)
        ]
        ms = [
            Variable(f"m_{i}_{k}", 0.0, input_unit, f"centre of receptive field {k} along input {i}")
            for i in range(1, self.n_inputs + 1)
            for k in range(1, self.n_fields + 1)
        ]
        ss = [
            Variable(f"sigma_{i}_{k}", 1.0, input_unit, f"width of receptive field {k} along input {i}")
            for i in range(1, self.n_inputs + 1)
            for k in range(1, self.n_fields + 1)
        ]
        return tuple(ws + ms + ss)

    def split(self, x: ca.SX) -> tuple[ca.SX, ca.SX, ca.SX]:
        """(W n_k x n_j, m n_i x n_k, sigma n_i x n_k) from the state column x."""
        a, b = self.n_weights, self.n_weights + self.n_field_params
        W = ca.reshape(x[:a], self.n_outputs, self.n_fields).T
        m = ca.reshape(x[a:b], self.n_fields, self.n_inputs).T
        sigma = ca.reshape(x[b:], self.n_fields, self.n_inputs).T
        return W, m, sigma

    def join(self, W: ca.SX, m: ca.SX, sigma: ca.SX) -> ca.SX:
        """The state column from (W, m, sigma); inverse of :meth:`split`."""
        return ca.vertcat(ca.vec(W.T), ca.vec(m.T), ca.vec(sigma.T))

    def initial(self, w0: ca.SX, m_low: ca.SX, m_high: ca.SX, sigma0: ca.SX) -> ca.SX:
        """All weights w0; centres evenly from m_low to m_high (same along every input,
        Table II's "m = (-1 1)"); all widths sigma0."""
        row = ca.horzcat(*evenly_spaced(m_low, m_high, self.n_fields))
        W = w0 * ca.SX.ones(self.n_fields, self.n_outputs)
        m = ca.repmat(row, self.n_inputs, 1)
        sigma = sigma0 * ca.SX.ones(self.n_inputs, self.n_fields)
        return self.join(W, m, sigma)


@dataclass(frozen=True)
class ProjectionBounds:
    """Box the parameters are projected onto after each Euler step."""

    w_max: ca.SX
    m_max: ca.SX
    sigma_min: ca.SX
    sigma_max: ca.SX


def euler_projected(W, m, sigma, rates, h, bounds: ProjectionBounds):
    """One explicit Euler step of length h of the laws, then projection onto the box:
    |w| <= w_max, |m| <= m_max, sigma_min <= sigma <= sigma_max (widths stay positive)."""
    return (
        clip(W + h * rates.W, -bounds.w_max, bounds.w_max),
        clip(m + h * rates.m, -bounds.m_max, bounds.m_max),
        clip(sigma + h * rates.sigma, bounds.sigma_min, bounds.sigma_max),
    )
