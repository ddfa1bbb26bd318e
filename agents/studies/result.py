"""One seat on one road under uncertainty: the result type that :func:`agents.score` returns and
:func:`agents.service_study` holds for each road (``ServiceResult.stats``), so that a field means the same in
both (before 0.8.1, ``max_travel_m`` was the mean of the runs' peak travel in one and the largest in the other).

It is typed (attributes) and also reads as a mapping (``res["mean"]``, ``dict(res)``: what the two functions
returned before), with the method's own details (``per_road``, Sobol indices, intervals, ...) as further keys.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field, fields
from typing import Any


@dataclass(frozen=True, eq=False)  # eq: a Mapping's (equal to the dict it reads as)
class SeatUnderUncertainty(Mapping[str, Any]):
    """The ride index of one seat on one road under uncertainty, and its seat statistics over the runs.

    =====================  ==================================================================================
    field                  meaning (SI)
    =====================  ==================================================================================
    ``seat``, ``road``     the seat's name, the ISO 8608 class
    ``mean``, ``std``      the ride index's mean and standard deviation (m/s^2) over the uncertain inputs
    ``n_runs``             the simulated runs behind the statistics
    ``max_travel_m``       the largest peak suspension travel of any run (m)
    ``mean_max_travel_m``  the mean of each run's peak travel (m) under the uncertain inputs
    ``force_rms_n``        the mean of the actuator force's r.m.s. (N)
    ``force_max_n``        the largest actuator force of any run (N)
    ``power_mean_w``       the mean of the mean actuator power (W; + delivered)
    ``end_stop_hits``      end-stop contacts, all runs together
    ``loo_error``          the gPC's leave-one-out error relative to the variance, the worst surrogate's
                           (None: Monte Carlo, no surrogate)
    ``details``            what the study adds (per-road statistics, Sobol indices, intervals, ...)
    =====================  ==================================================================================

    "The mean" is the study's estimate of the expectation: the gPC surrogate's mean in :func:`agents.score`
    (``method="gpc"``), the runs' average in the service study and in Monte Carlo. It compares equal to the dict
    it reads as; :func:`ridegym.files.finite_json` and ``write_json`` write it as that dict.
    """

    seat: str
    road: str
    mean: float
    std: float
    n_runs: int
    max_travel_m: float
    mean_max_travel_m: float
    force_rms_n: float
    force_max_n: float
    power_mean_w: float
    end_stop_hits: int
    loo_error: float | None = None
    details: Mapping[str, Any] = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        clash = {f.name for f in fields(self)} & set(self.details) | ({"mean_plus_3std"} & set(self.details))
        if clash:
            raise ValueError(f"details repeat the fields {sorted(clash)}")

    @property
    def mean_plus_3std(self) -> float:
        """mean + 3 sigma (m/s^2)."""
        return self.mean + 3.0 * self.std

    def to_dict(self) -> dict[str, Any]:
        """The fields, ``mean_plus_3std`` and the details as one JSON-ready dictionary (details last)."""
        out = {f.name: getattr(self, f.name) for f in fields(self) if f.name != "details"}
        out["mean_plus_3std"] = self.mean_plus_3std
        out.update(self.details)
        return out

    def __getitem__(self, key: str) -> Any:
        return self.to_dict()[key]

    def __iter__(self) -> Iterator[str]:
        return iter(self.to_dict())

    def __len__(self) -> int:
        return len(self.to_dict())


__all__ = ["SeatUnderUncertainty"]
