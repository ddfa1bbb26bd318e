"""Shared validation: one error style everywhere (the bad value, its name, the valid range).

Numbers are Python or numpy numbers alike (``np.float32(1e-3)`` is as good as ``0.001``);
booleans are not numbers here.
"""

from __future__ import annotations

import math
import numbers
import reprlib
from collections.abc import Collection
from dataclasses import fields
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from _typeshed import DataclassInstance


def is_number(v: object) -> bool:
    """A real number (Python or numpy), not a bool."""
    return isinstance(v, numbers.Real) and not isinstance(v, bool)


def number(name: str, v: Any, low: float = -math.inf, high: float = math.inf, *, low_open: bool = False,
           unit: str = "") -> float:
    """``v`` as a float if it is a finite number in [low, high] ((low, high] with ``low_open``);
    otherwise ValueError naming ``name``, the value and the range."""
    ok = is_number(v) and math.isfinite(float(v))
    x = float(v) if ok else math.nan
    if not (ok and (x > low if low_open else x >= low) and x <= high):
        lo = "(" if low_open else "["
        rng = f"in {lo}{low:g}, {high:g}]" if math.isfinite(high) or math.isfinite(low) else "finite"
        if low == 0 and not math.isfinite(high):
            rng = "> 0" if low_open else ">= 0"
        raise ValueError(f"{name}={v!r} must be a number {rng}{' ' + unit if unit else ''}")
    return x


def short_repr(v: object) -> str:
    """``repr(v)`` cut to a line (large arrays in error messages)."""
    if isinstance(v, np.ndarray):
        return f"array of shape {v.shape}, dtype {v.dtype}" if v.size > 8 else repr(v.tolist())
    return reprlib.repr(v)


def numeric_array(name: str, v: object, shape: tuple[int, ...] | None = None, *, finite: bool = True) -> np.ndarray:
    """``v`` as a float64 array if it holds real numbers (Python or numpy numbers, or arrays of them; not
    bool, bytes, str or None) of ``shape`` (None: any; a -1 entry: any length there); otherwise ValueError
    naming ``name``, the value and what is expected. ``finite``: NaN and inf refused too.

    The one check between a user's numbers and the compiled code: a wrong shape or dtype stops here,
    before it can reach a kernel that indexes without bounds checks."""
    what = "a number or an array of numbers"
    if isinstance(v, (bool, np.bool_, bytes, str, np.str_, np.bytes_)) or v is None:
        raise ValueError(f"{name}={short_repr(v)} must be {what}")
    try:
        a = np.asarray(v)
    except (TypeError, ValueError):
        raise ValueError(f"{name}={short_repr(v)} must be {what}") from None
    if a.dtype.kind not in "iuf":
        raise ValueError(f"{name}={short_repr(v)} must be {what}, not {a.dtype.name} values")
    a = a.astype(np.float64, copy=False)
    if shape is not None and (a.ndim != len(shape) or any(s != -1 and s != n for s, n in zip(shape, a.shape))):
        want = "(" + ", ".join("any" if s == -1 else str(s) for s in shape) + ("," if len(shape) == 1 else "") + ")"
        raise ValueError(f"{name} must have shape {want}, got {a.shape}")
    if finite and not np.all(np.isfinite(a)):
        raise ValueError(f"{name}={short_repr(v)} must be finite")
    return a


def integer(name: str, v: object, low: int | None = None, high: int | None = None) -> int:
    """``v`` as an int if it is an integer (Python or numpy, not bool, not 1.5) within the bounds."""
    if not (isinstance(v, numbers.Integral) and not isinstance(v, bool)):
        raise ValueError(f"{name}={v!r} must be an integer")
    v = int(v)
    if (low is not None and v < low) or (high is not None and v > high):
        bounds = (f">= {low}" if high is None else f"in [{low}, {high}]") if low is not None else f"<= {high}"
        raise ValueError(f"{name}={v!r} must be an integer {bounds}")
    return v


def check_fields(obj: DataclassInstance, label: str, positive: Collection[str] = (), signed: Collection[str] = (),
                 upper: dict | None = None, lower: dict | None = None) -> None:
    """Every number field finite (Python or numpy numbers; not bool, bytes or str); those in ``positive`` > 0,
    those in ``signed`` any sign, others >= 0; ``upper``: field -> the largest physically meaningful magnitude,
    ``lower``: field -> the smallest. Integer values are stored as floats (one compiled specialisation).

    Fields whose default is a bool or None are switches or options: their owners check them. Raises
    ValueError naming the field, its value and the allowed range.
    """
    upper, lower = upper or {}, lower or {}
    for f in fields(obj):
        v = getattr(obj, f.name)
        if isinstance(f.default, bool) or (v is None and f.default is None):
            continue
        if not is_number(v) or not math.isfinite(v):
            raise ValueError(f"{label} parameter {f.name}={v!r} must be a finite number")
        if type(v) is not float:
            object.__setattr__(obj, f.name, float(v))
            v = float(v)
        if f.name in positive and v <= 0:
            raise ValueError(f"{label} parameter {f.name}={v!r} must be > 0")
        if f.name not in positive and f.name not in signed and v < 0:
            raise ValueError(f"{label} parameter {f.name}={v!r} must be >= 0")
        if f.name in upper and abs(v) > upper[f.name]:
            raise ValueError(f"{label} parameter {f.name}={v!r} is outside its physical range "
                             f"(|{f.name}| <= {upper[f.name]:g})")
        if f.name in lower and abs(v) < lower[f.name]:
            raise ValueError(f"{label} parameter {f.name}={v!r} is outside its physical range "
                             f"(|{f.name}| >= {lower[f.name]:g})")


def seed_value(v: object, name: str = "seed") -> int | None:
    """A random seed: None, or a whole number >= 0 (Python or numpy integer, not bool) as a Python int."""
    if v is None:
        return None
    return integer(name, v, 0)


__all__ = ["is_number", "number", "short_repr", "numeric_array", "integer", "check_fields", "seed_value"]
