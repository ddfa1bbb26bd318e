"""0.7's ``agents.design``, now :mod:`agents.studies.design` (issue 24): its public names, re-exported."""

from agents.studies.design import (
    DESIGN_BOX,
    DESIGN_FILE,
    DESIGN_ROADS,
    GAIN_BOX,
    TRAVEL_MARGIN,
    load_design,
    merge_design,
    robust_gain_design,
    robust_passive_design,
    write_design,
)

__all__ = ["DESIGN_FILE", "TRAVEL_MARGIN", "DESIGN_BOX", "robust_passive_design", "GAIN_BOX", "DESIGN_ROADS",
           "robust_gain_design", "write_design", "load_design", "merge_design"]
