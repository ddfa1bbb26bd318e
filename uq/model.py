"""Model wrappers: physical parameter arrays in, ride index (one batched simulation) out."""

from __future__ import annotations

from typing import Any, Mapping

import numpy as np

import ridegym
from ridegym.human import HumanParams
from ridegym.seat import SeatParams


def nominal_value(name: str) -> float:
    """Default value of a ridegym parameter (human fields bare, ``seat.*``)."""
    if name.startswith("seat."):
        return float(getattr(SeatParams(), name[5:]))
    key = name[6:] if name.startswith("human.") else name
    if key not in ridegym.parameter_names():
        raise ValueError(f"unknown parameter {name!r}; valid: {', '.join(ridegym.parameter_names())}")
    return float(getattr(HumanParams(), key))


OUTPUTS = ("ride_index", "max_travel_m", "force_rms_n", "end_stop_hits", "force_max_n", "power_mean_w")
"""What a model can return per run: ride index (m/s^2), maximum suspension travel
(m), r.m.s. and peak actuator force (N), end-stop hits (count) and mean
actuator power (W, positive: the actuator delivers energy)."""


def _check_outputs(output) -> None:
    names = (output,) if isinstance(output, str) else tuple(output)
    bad = [n for n in names if n not in OUTPUTS]
    if bad or not names:
        raise ValueError(f"output={output!r}: choose from {', '.join(OUTPUTS)} (a name or a tuple)")


def _select(values, output) -> np.ndarray:
    """One output (n,) or several stacked (n, k)."""
    if isinstance(output, str):
        return np.asarray(values[output], float)
    return np.stack([np.asarray(values[n], float) for n in output], axis=1)


class OpenLoop:
    """Rigid or passive seat: a batch of nodes in one call of :func:`ridegym.simulate` (picklable).

    Every node sees the same road (``seed``): the spread is the human's alone.
    ``output``: one of :data:`OUTPUTS` or a tuple of them (then the call returns
    (n, k)). ``kwargs`` go to :func:`ridegym.simulate` (``seat_params``, ...).
    """

    def __init__(self, road: str = "C", speed_kmh: float = 60.0, seat: str = "rigid", duration_s: float = 50.0,
                 window_s=(5.0, 50.0), seed: int = 0, human: str = "nonlinear", coupling: str = "full",
                 output: str = "ride_index", **kwargs: Any):
        _check_outputs(output)
        self.kw = dict(road=road, speed_kmh=speed_kmh, duration_s=duration_s, seat=seat, human=human,
                       coupling=coupling, seed=seed, window_s=tuple(window_s) if window_s else None, **kwargs)
        self.output = output

    def describe(self) -> dict:
        return {"open_loop": self.kw, "output": self.output}

    def __call__(self, params: Mapping[str, np.ndarray]) -> np.ndarray:
        r = ridegym.simulate(params=dict(params), record=False, **self.kw)
        if r.diverged.any():
            raise RuntimeError("; ".join(r.messages))
        return _select({n: getattr(r, n) for n in OUTPUTS}, self.output)


def open_loop(**kwargs: Any) -> OpenLoop:
    """:class:`OpenLoop` with the given settings."""
    return OpenLoop(**kwargs)


class ClosedLoop:
    """A controlled seat (controller name or SB3 policy file) in closed loop at every node (picklable).

    All nodes of a batch run as one batch of the vector environment, each with its
    human fixed (``reset(options={"human": ...})``) and the same road seed.
    """

    def __init__(self, controller: str, env_id: str = "ridegym/ActiveSeat-v0", road: str = "C",
                 speed_kmh: float = 60.0, duration_s: float = 50.0, window_start_s: float = 5.0, seed: int = 0,
                 env_kwargs: Mapping[str, Any] | None = None, controller_kwargs: Mapping[str, Any] | None = None,
                 output: str = "ride_index"):
        _check_outputs(output)
        self.controller, self.env_id, self.road, self.speed = controller, env_id, road, speed_kmh
        self.duration, self.w0, self.seed, self.output = duration_s, window_start_s, seed, output
        self.env_kwargs = dict(env_kwargs or {})
        self.controller_kwargs = dict(controller_kwargs or {})

    def describe(self) -> dict:
        return {k: (v if isinstance(v, (str, int, float, dict)) else repr(v)) for k, v in vars(self).items()}

    def __call__(self, params: Mapping[str, np.ndarray]) -> np.ndarray:
        from agents.evaluation import rollout

        names = list(params)
        n = len(np.atleast_1d(params[names[0]]))
        member_options = [{"human": {k: float(np.atleast_1d(params[k])[i]) for k in names},
                           "road_seed": self.seed, "road": self.road, "speed_kmh": self.speed} for i in range(n)]
        res = rollout(self.env_id, self.controller, episodes=n, seed=self.seed, window_s=(self.w0, None),
                      env_kwargs=dict(duration_s=self.duration, randomize=False, road=self.road,
                                      speed_kmh=self.speed, **self.env_kwargs),
                      controller_kwargs=self.controller_kwargs, member_options=member_options)
        return _select(res, self.output)


def closed_loop(controller, **kwargs: Any) -> ClosedLoop:
    """:class:`ClosedLoop` for ``controller``."""
    return ClosedLoop(controller, **kwargs)
