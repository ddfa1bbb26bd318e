"""The uncertain inputs of a study: :class:`Uncertain` (a name, its nominal value and spread, its distribution
on a standard variable of the Askey scheme), their standard variables and samples of them. Shared by the gPC
(:mod:`uq.gpc`) and Monte Carlo (:mod:`uq.montecarlo`); importable from either, as before.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike
from scipy import stats

if TYPE_CHECKING:
    import chaospy

DISTRIBUTIONS = ("normal", "uniform", "gamma", "beta")


@dataclass(frozen=True)
class Uncertain:
    """One uncertain input: ``name`` (a ridegym parameter), its nominal value and spread."""

    name: str
    nominal: float
    cov: float = 0.05
    dist: str = "normal"
    shape: tuple[float, ...] = ()  # gamma: (k,); beta: (a, b)
    scale: str = "linear"  # "log": physical = nominal exp(cov z), cov the spread of the logarithm

    def __post_init__(self) -> None:
        if self.dist not in DISTRIBUTIONS:
            raise ValueError(f"{self.name}: unknown distribution {self.dist!r}; choose one of "
                             f"{', '.join(DISTRIBUTIONS)}")
        if not (math.isfinite(self.cov) and self.cov > 0):
            raise ValueError(f"{self.name}: cov={self.cov!r} must be > 0")
        if not math.isfinite(self.nominal):
            raise ValueError(f"{self.name}: nominal={self.nominal!r} must be finite")
        if self.nominal == 0:  # cov x 0 would be no spread at all, silently
            raise ValueError(f"{self.name}: nominal=0: the spread is cov x nominal, so a zero nominal has none; "
                             f"shift the parameter to a non-zero reference")
        if self.scale not in ("linear", "log"):
            raise ValueError(f"{self.name}: scale={self.scale!r}: choose 'linear' or 'log'")
        if self.dist == "gamma" and not (len(self.shape) == 1 and self.shape[0] > 0):
            raise ValueError(f"{self.name}: gamma needs shape=(k,) with k > 0")
        if self.dist == "beta" and not (len(self.shape) == 2 and min(self.shape) > 0):
            raise ValueError(f"{self.name}: beta needs shape=(a, b) with a, b > 0")

    def standard(self) -> chaospy.Distribution:
        """The chaospy standard variable."""
        return standard_variable(self.dist, self.shape)

    def to_physical(self, xi: ArrayLike) -> np.ndarray:
        xi = np.asarray(xi, float)
        if self.dist == "normal":
            z = xi
        elif self.dist == "uniform":
            z = math.sqrt(3.0) * xi
        elif self.dist == "gamma":
            k = self.shape[0]
            z = (xi - k) / math.sqrt(k)
        else:
            a, b = self.shape
            m = a / (a + b)
            s = math.sqrt(a * b / ((a + b) ** 2 * (a + b + 1)))
            z = (xi - m) / s
        if self.scale == "log":
            return self.nominal * np.exp(self.cov * z)
        return self.nominal * (1.0 + self.cov * z)


def draw_standard(unc: Sequence[Uncertain], n: int, seed: int | np.random.Generator | None = None,
                  qmc: bool = False) -> np.ndarray:
    """Standard-variable samples (d, n): pseudo-random from ``seed`` or scrambled Sobol (qmc)."""
    if not (isinstance(n, int) and n >= 2):
        raise ValueError(f"samples={n!r} must be an integer >= 2")
    rng = np.random.default_rng(seed)
    d = len(unc)
    u = stats.qmc.Sobol(d, scramble=True, seed=rng).random(n) if qmc else rng.random((n, d))
    u = np.clip(u, 1e-12, 1 - 1e-12)
    out = np.empty((d, n))
    for i, v in enumerate(unc):
        if v.dist == "normal":
            out[i] = stats.norm.ppf(u[:, i])
        elif v.dist == "uniform":
            out[i] = 2 * u[:, i] - 1
        elif v.dist == "gamma":
            out[i] = stats.gamma.ppf(u[:, i], v.shape[0])
        else:
            out[i] = stats.beta.ppf(u[:, i], *v.shape)
    return out


def standard_variable(dist: str, shape: tuple[float, ...]) -> chaospy.Distribution:
    """The chaospy standard variable of a distribution (a fresh object each time: chaospy.J of one object twice is
    a dependent joint)."""
    import chaospy

    if dist == "normal":
        return chaospy.Normal(0.0, 1.0)
    if dist == "uniform":
        return chaospy.Uniform(-1.0, 1.0)
    if dist == "gamma":
        return chaospy.Gamma(shape[0])
    return chaospy.Beta(shape[0], shape[1])


__all__ = ["DISTRIBUTIONS", "Uncertain", "draw_standard", "standard_variable"]
