"""Shared validation of parameter dataclasses: one error style everywhere."""

from __future__ import annotations

import math
from dataclasses import fields


def check_fields(obj, label: str, positive=(), signed=()) -> None:
    """Every float field finite; those in ``positive`` > 0, those in ``signed`` any sign, others >= 0.

    Raises ValueError naming the field, its value and the allowed range.
    """
    for f in fields(obj):
        v = getattr(obj, f.name)
        if v is None:
            continue
        if not isinstance(v, (int, float)) or not math.isfinite(v):
            raise ValueError(f"{label} parameter {f.name}={v!r} must be a finite number")
        if f.name in positive and v <= 0:
            raise ValueError(f"{label} parameter {f.name}={v!r} must be > 0")
        if f.name not in positive and f.name not in signed and v < 0:
            raise ValueError(f"{label} parameter {f.name}={v!r} must be >= 0")
