"""The seat catalogue: every seat the studies know by name, what family it is of, what it knows and on what
hardware it runs. The one home of the seat names: the tuning, the benchmark, the report and the command line
take their lists from here.

======================  ==========  =======  ====================================================================
seat                    family      preview  hardware
======================  ==========  =======  ====================================================================
``rigid``               reference   no       no suspension
``passive``             reference   no       the tuned passive seat (its damper, ``agents/configs/classic_seats.toml``)
``skyhook``             classic     no       the default active seat (500 N s/m)
``lqg``, ``lqr``        classic     no       the default active seat
``adaptive_lqg``        classic     no       the tuned passive seat (its fallback *is* that seat)
``lqg_road``            model       no       the default active seat
``mpc``                 model       no       the default active seat
``mpc_preview``         model       yes      the default active seat, 0.5 s of road ahead
``rl``                  learned     no       the policy's own (the shipped one: the tuned passive seat)
======================  ==========  =======  ====================================================================

A policy folder is a learned seat too; its card (``TRAINED.json``, ``config.toml``) says what it observes.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Seat:
    """One seat of the catalogue: ``name`` (the controller's name in rollouts), ``family`` (``"reference"``,
    ``"classic"``, ``"model"``, ``"learned"``), ``preview`` (it sees the road ahead), ``hardware``
    (``"none"``, ``"tuned_passive"``, ``"default_active"``, ``"policy"``)."""

    name: str
    family: str
    preview: bool = False
    hardware: str = "default_active"


CATALOGUE: tuple[Seat, ...] = (
    Seat("rigid", "reference", hardware="none"),
    Seat("passive", "reference", hardware="tuned_passive"),
    Seat("skyhook", "classic"),
    Seat("lqg", "classic"),
    Seat("lqr", "classic"),
    Seat("adaptive_lqg", "classic", hardware="tuned_passive"),
    Seat("lqg_road", "model"),
    Seat("mpc", "model"),
    Seat("mpc_preview", "model", preview=True),
    Seat("rl", "learned", hardware="policy"),
)
"""Every named seat, in the order the tables list them."""

FAMILIES = ("reference", "classic", "model", "learned")


def seat_names(*families: str) -> tuple[str, ...]:
    """The names of the catalogue's seats of ``families`` (all when none is given), in catalogue order."""
    bad = [f for f in families if f not in FAMILIES]
    if bad:
        raise ValueError(f"seat families {bad}: choose from {', '.join(FAMILIES)}")
    return tuple(s.name for s in CATALOGUE if not families or s.family in families)


CLASSIC_SEATS = seat_names("reference", "classic")
"""The classic seats, with the references, that :func:`agents.seats.tuning.seat_setup` builds from tuned gains."""
MODEL_SEATS = seat_names("model")
"""The model-based seats (they know the plant), with their own designs."""
ACTIVE_REFERENCES = seat_names("classic", "model")
"""The seats a benchmark compares a policy with (the passive seat is always there)."""
PREVIEW_SEATS = tuple(s.name for s in CATALOGUE if s.preview)
"""Seats that see the road ahead: not the reference of a policy that does not."""

__all__ = ["Seat", "CATALOGUE", "FAMILIES", "seat_names", "CLASSIC_SEATS", "MODEL_SEATS", "ACTIVE_REFERENCES",
           "PREVIEW_SEATS"]
