"""The seat catalogue is the one list of seat names: every name runs, and the studies' lists come from it."""

import pytest

from agents import CATALOGUE, seat_names
from agents.control.registry import CONTROLLERS


def test_every_catalogued_seat_is_a_controller_and_the_studies_take_their_lists_from_the_catalogue():
    import inspect

    from agents.seats.catalogue import ACTIVE_REFERENCES, PREVIEW_SEATS
    from agents.studies.benchmark import benchmark
    from ridegym.apps import report

    for seat in CATALOGUE:
        assert seat.name in CONTROLLERS or seat.name in ("rigid", "rl"), seat.name
    assert report.KNOWN_SEATS == seat_names() and set(report.DEFAULT_SEATS) | set(report.MODEL_SEATS) == set(
        seat_names())
    assert inspect.signature(benchmark).parameters["classic"].default == ACTIVE_REFERENCES
    assert PREVIEW_SEATS == ("mpc_preview",) and "passive" not in ACTIVE_REFERENCES
    with pytest.raises(ValueError, match="families"):
        seat_names("magic")
