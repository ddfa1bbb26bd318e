"""The benchmark's model-mismatch conditions: where a seat's model is wrong, and a learned seat might beat it.

A model-based seat (the LQG, the MPCs) is designed on a linear model of a nominal occupant, of its actuator and
of its sensors. Each mismatch below makes one of these wrong, for every seat alike (the passive seat, the classic
and model-based seats, a learned seat and its base controller), on conditions otherwise built as the held-out
ones (:func:`agents.studies.benchmark.held_out_conditions`: every road class at several speeds, body masses
rotated over them, own road seeds):

============  ========================================================================================
mismatch      what differs from the controllers' models
============  ========================================================================================
``occupant``  the seat does not weigh its occupant: every design bank drives the design for the seed
              paper's occupant (66 kg, ``ridegym.human.body_mass``; the reset option ``weighed_kg``), and the 12 stiffness and damping values are drawn at
              10 % instead of 5 %
``actuator``  the actuator's first-order lag is :data:`SLOW_ACTUATOR_TAU_S` (25 ms, a bandwidth of 6.4 Hz)
              where every model has the seat's 8 ms (the reset option ``seat``: the plant changes, the
              designs do not)
``noise``     sensor noise :data:`NOISY_SENSORS` (2) times the production sensors' (the reset option
              ``sensor_noise``): every filter keeps its assumption (the MPCs' the production level, the
              LQG's a fifth of it in a noise-free environment), and a learned seat meets noise it did not
              train with
============  ========================================================================================

Every condition of every set drives the nonlinear human (the environments' default), which no model-based seat
plans on. A condition carries its mismatch as ``"plant"``: ``{"weighed_kg": kg}``, ``{"actuator_tau_s": s}``
or ``{"sensor_noise": multiple}``; the benchmark applies it to every seat and solves the clairvoyant bound on
the plant as it is (the slow actuator included). Units: SI; speeds km/h; masses kg.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from ridegym.human import HumanParams, body_mass
from ridegym.road import check_classes

MISMATCHES = ("occupant", "actuator", "noise")
"""The mismatch kinds, in the order :func:`mismatch_conditions` builds them."""
SLOW_ACTUATOR_TAU_S = 0.025
"""s: the ``actuator`` mismatch's lag (the models keep the seat's 0.008 s)."""
NOISY_SENSORS = 2.0
"""The ``noise`` mismatch's sensor noise, in units of the production sensors' (``SENSOR_NOISE_STD``)."""
UNTOLD_COV = 0.10
"""The ``occupant`` mismatch's spread of the 12 stiffness and damping values (sigma / mean)."""
MISMATCH_SPEEDS_KMH = (50.0, 100.0)
"""km/h: the speeds of every mismatch's conditions (apart from the held-out set's 40 / 80 / 110)."""
MISMATCH_ROAD_SEED0 = 4001
"""The first road seed of the mismatch conditions (held-out conditions start at 3001, validation at 1001)."""


def mismatch_conditions(kinds: Sequence[str] = MISMATCHES, roads: str | Sequence[str] = "ABCDE",
                        speeds_kmh: Sequence[float] = MISMATCH_SPEEDS_KMH,
                        body_mass_kg: Sequence[float] = (55.0, 77.5, 100.0), seed: int = 0) -> list[dict[str, Any]]:
    """The model-mismatch conditions (module docstring): for each of ``kinds``, every road class at every speed,
    each condition with its own road seed (from :data:`MISMATCH_ROAD_SEED0`, a block per kind) and occupant (drawn
    with the kind's own seed: a kind's conditions do not depend on which others are asked for); the dicts of
    :func:`agents.studies.benchmark.held_out_conditions` with ``"mismatch"`` (the kind) and ``"plant"`` (what
    the benchmark changes in the plant) added."""
    from agents.studies.benchmark import held_out_conditions

    bad = [k for k in kinds if k not in MISMATCHES]
    if bad or not kinds:
        raise ValueError(f"mismatch kinds {list(kinds)}: choose from {', '.join(MISMATCHES)}")
    nominal = body_mass(HumanParams())
    out: list[dict[str, Any]] = []
    for kind in kinds:  # each kind its own occupants and road seeds, whichever kinds are asked for
        i = MISMATCHES.index(kind)
        cov = UNTOLD_COV if kind == "occupant" else 0.05
        per_kind = len(check_classes(roads)) * len(speeds_kmh)
        conds = held_out_conditions(roads, speeds_kmh, body_mass_kg, cov=cov, seed=seed + i,
                                    road_seed0=MISMATCH_ROAD_SEED0 + i * per_kind)
        plant = {"occupant": {"weighed_kg": nominal}, "actuator": {"actuator_tau_s": SLOW_ACTUATOR_TAU_S},
                 "noise": {"sensor_noise": NOISY_SENSORS}}[kind]
        out += [dict(c, mismatch=kind, plant=dict(plant)) for c in conds]
    return out


__all__ = ["MISMATCHES", "SLOW_ACTUATOR_TAU_S", "NOISY_SENSORS", "UNTOLD_COV", "MISMATCH_SPEEDS_KMH",
           "MISMATCH_ROAD_SEED0", "mismatch_conditions"]
