"""Open-loop replay of optimised torques (:class:`ReplayController`) and the sample-and-hold rule of the controllers.

Both are sampled-data controllers: τ is computed at the sampling instants t_j = j·P
from the plant state there and held constant (zero-order hold) until t_{j+1}, as
the optimiser assumed. :func:`mm_dyn.simulate` calls a controller at every
Runge-Kutta stage; a call at a sampling instant that ends an integration step (the
last stage, whose state is a prediction) still returns the held τ, and the next
call at the same instant (the next step's first stage, the actual state) samples.
"""

from __future__ import annotations

import math

import numpy as np


class _SampleAndHold:
    """Decides, call by call, whether a controller samples a new τ (see the module docstring)."""

    def __init__(self, period: float) -> None:
        self.period = float(period)
        self.index = -1
        self.last_t = -math.inf

    def new_sample(self, t: float) -> bool:
        j = math.floor(t / self.period + 1e-9)
        at_instant = abs(t - j * self.period) <= 1e-9 * max(1.0, self.period)
        last, self.last_t = self.last_t, t
        if j <= self.index:
            return False
        if at_instant and t > last + 1e-12 and self.index >= 0 and j == self.index + 1:
            return False  # last stage of the step ending at t_j: hold, sample on the next call
        self.index = j
        return True


class ReplayController:
    """τ(t) = τ_k for t ∈ [t_k, t_{k+1}): an optimised control sequence replayed open loop.

    Args:
        result: An :class:`~mm_dyn.optimal_control.OptimizationResult` (or any object with
            ``us`` of shape (N, nu) and ``trajectory.t``).
    """

    def __init__(self, result) -> None:
        self.us = np.asarray(result.us, dtype=float)
        t = np.asarray(result.trajectory.t, dtype=float)
        self.t0 = float(t[0])
        self._hold = _SampleAndHold(float(t[1] - t[0]))
        self._u = self.us[0]

    def __call__(self, t: float, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        if self._hold.new_sample(t - self.t0):
            self._u = self.us[min(max(self._hold.index, 0), len(self.us) - 1)]
        return self._u


__all__ = ["ReplayController"]
