"""Model wrappers: physical parameter arrays in, ride index (one batched simulation) out."""

from __future__ import annotations

from typing import Any, Callable, Mapping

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


def open_loop(road: str = "C", speed_kmh: float = 60.0, seat: str = "rigid", duration_s: float = 50.0,
              window_s=(5.0, 50.0), seed: int = 0, human: str = "nonlinear", coupling: str = "full",
              output: str = "ride_index", **kwargs: Any) -> Callable[[Mapping[str, np.ndarray]], np.ndarray]:
    """Rigid or passive seat: the whole set of nodes in one call of :func:`ridegym.simulate`.

    Every node sees the same road (``seed``): the spread is the human's alone.
    ``output``: ``ride_index``, ``max_travel_m`` or ``force_rms_n``.
    """
    if output not in ("ride_index", "max_travel_m", "force_rms_n"):
        raise ValueError(f"output={output!r}: choose ride_index, max_travel_m or force_rms_n")

    def model(params: Mapping[str, np.ndarray]) -> np.ndarray:
        r = ridegym.simulate(road=road, speed_kmh=speed_kmh, duration_s=duration_s, seat=seat, human=human,
                             coupling=coupling, seed=seed, params=dict(params), window_s=window_s,
                             record=False, **kwargs)
        if r.diverged.any():
            raise RuntimeError("; ".join(r.messages))
        return np.asarray(getattr(r, output), float)

    return model


def closed_loop(controller, env_id: str = "ridegym/ActiveSeat-v0", road: str = "C", speed_kmh: float = 60.0,
                duration_s: float = 50.0, window_start_s: float = 5.0, seed: int = 0,
                env_kwargs: Mapping[str, Any] | None = None, output: str = "ride_index"):
    """A controlled seat (classic controller or SB3 policy) run in closed loop at every node.

    All nodes run as one batch of the vector environment, each with its human fixed
    (``reset(options={"human": ...})``) and the same road seed.
    """
    from agents.evaluation import rollout

    def model(params: Mapping[str, np.ndarray]) -> np.ndarray:
        names = list(params)
        n = len(np.atleast_1d(params[names[0]]))
        member_options = [{"human": {k: float(np.atleast_1d(params[k])[i]) for k in names}, "road_seed": seed,
                           "road": road, "speed_kmh": speed_kmh} for i in range(n)]
        res = rollout(env_id, controller, episodes=n, seed=seed, window_s=(window_start_s, None),
                      env_kwargs=dict(duration_s=duration_s, randomize=False, road=road, speed_kmh=speed_kmh,
                                      **dict(env_kwargs or {})),
                      member_options=member_options)
        return np.asarray(res[output], float)

    return model
