"""Friction coefficient as a function of sliding velocity: falling and constant laws.

Both laws share one small interface (:class:`FrictionLaw`): ``mu(v)`` and ``dmu(v)`` for a
sliding speed ``v >= 0`` [m/s], vectorised with numpy.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np


class FrictionLaw(Protocol):
    """mu(v) for a sliding speed v [m/s] (v >= 0) and its derivative [s/m]."""

    static_coefficient: float

    def mu(self, v: np.ndarray) -> np.ndarray:
        """Friction coefficient [-] at sliding speed ``v`` [m/s]."""

    def dmu(self, v: np.ndarray) -> np.ndarray:
        """Derivative d mu / d v [s/m] at sliding speed ``v`` [m/s]."""


@dataclass(frozen=True)
class FallingFriction:
    """Exponential decay to a kinetic level (Huang 2007; Ding et al. 2018).

    mu(v) = mu_s [lambda + (1 - lambda) exp(-kappa |v|)].
    """

    static_coefficient: float
    dynamic_ratio: float
    decay: float  # kappa [s/m]

    def mu(self, v):
        e = np.exp(-self.decay * np.abs(v))
        return self.static_coefficient * (self.dynamic_ratio + (1.0 - self.dynamic_ratio) * e)

    def dmu(self, v):
        return (-self.static_coefficient * (1.0 - self.dynamic_ratio) * self.decay
                * np.exp(-self.decay * np.abs(v)))


@dataclass(frozen=True)
class ConstantFriction:
    """Constant friction mu = mu_s (the falling law with lambda = 1 or kappa = 0)."""

    static_coefficient: float

    def mu(self, v):
        return np.full_like(np.asarray(v, dtype=float), self.static_coefficient)

    def dmu(self, v):
        return np.zeros_like(np.asarray(v, dtype=float))


def make_friction_law(law: str, static_coefficient: float, dynamic_ratio: float,
                      decay: float) -> FrictionLaw:
    """Build the law named ``law`` ('falling' or 'constant')."""
    if law == 'falling':
        return FallingFriction(static_coefficient, dynamic_ratio, decay)
    if law == 'constant':
        return ConstantFriction(static_coefficient)
    raise ValueError(f"unknown friction law {law!r}; use 'falling' or 'constant'")
