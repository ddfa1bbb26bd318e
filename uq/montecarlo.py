"""Monte Carlo and quasi-Monte Carlo on the same batched model, with 95 % confidence intervals."""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import stats

from .inputs import Uncertain, draw_standard  # noqa: F401 (draw_standard is part of this module's API)
from .study import evaluate


@dataclass
class MCResult:
    """Sample mean and standard deviation with 95 % confidence intervals."""

    names: list[str]
    values: np.ndarray
    xi: np.ndarray
    qmc: bool

    @property
    def n_runs(self) -> int:
        return int(self.values.size)

    @property
    def mean(self) -> float:
        return float(np.mean(self.values))

    @property
    def std(self) -> float:
        return float(np.std(self.values, ddof=1))

    @property
    def ci_mean(self) -> tuple[float, float]:
        n = self.n_runs
        h = stats.t.ppf(0.975, n - 1) * self.std / math.sqrt(n)
        return float(self.mean - h), float(self.mean + h)

    @property
    def ci_std(self) -> tuple[float, float]:
        """Chi-square interval (exact for Gaussian outputs)."""
        n = self.n_runs
        s = self.std
        return (float(s * math.sqrt((n - 1) / stats.chi2.ppf(0.975, n - 1))),
                float(s * math.sqrt((n - 1) / stats.chi2.ppf(0.025, n - 1))))


def mcs(model: Callable[[Mapping[str, np.ndarray]], np.ndarray], unc: Sequence[Uncertain], samples: int = 500,
        seed: int | np.random.Generator | None = 0, qmc: bool = False, **run: Any) -> MCResult:
    """Monte Carlo (or QMC) estimate of the output's mean and standard deviation.

    ``run``: ``batch_size``, ``executor``, ``checkpoint``, ``progress`` for :func:`uq.study.evaluate`.
    """
    if not unc:
        raise ValueError("give at least one uncertain parameter")
    xi = draw_standard(unc, samples, seed, qmc)
    phys = {u.name: u.to_physical(xi[d]) for d, u in enumerate(unc)}
    values = evaluate(model, phys, desc="Monte Carlo", **run)
    return MCResult([u.name for u in unc], values, xi, qmc)


__all__ = ["MCResult", "mcs"]
