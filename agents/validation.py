"""0.7's ``agents.validation``, now :mod:`agents.training.validation` (issue 24): its public names, re-exported."""

from agents.training.validation import (
    CURVE_FIELDS,
    RESUME_ACTIONS,
    RESUME_RNG,
    ValidationCallback,
    passive_reference,
    plot_curve,
    qualifies,
    read_curve,
    restore_rng,
    save_resume_state,
    validate_policy,
    validation_members,
    write_curve,
)

__all__ = ["validation_members", "passive_reference", "validate_policy", "qualifies", "ValidationCallback",
           "RESUME_ACTIONS", "RESUME_RNG", "save_resume_state", "restore_rng", "CURVE_FIELDS", "read_curve",
           "write_curve", "plot_curve"]
