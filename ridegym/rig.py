"""Seat test rig: prescribed floor motion without a vehicle.

A :class:`FloorMotion` gives the seat mounting point's vertical and fore-aft
displacement and velocity as functions of time (SI units). Use it with
``simulate(rig=...)`` for biodynamic checks (apparent mass, transmissibility)
or to replay measured seat-rail signals.

Sine and sweep motions fade in over ``ramp_s`` (a raised-cosine envelope) so
that the model starts from rest without a jolt.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike


@dataclass(frozen=True)
class FloorMotion:
    """Floor motion ``evaluate(t) -> (z, zd, x, xd)``, each shaped like ``t`` (m, m/s)."""

    evaluate: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]]
    name: str = "floor"


def still() -> FloorMotion:
    """A floor at rest (for free-vibration and equilibrium checks)."""

    def evaluate(t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        z = np.zeros_like(np.asarray(t, float))
        return z, z, z, z

    return FloorMotion(evaluate, name="still")


def _ramp(t, ramp_s):
    if ramp_s <= 0:
        return np.ones_like(t), np.zeros_like(t)
    u = np.clip(t / ramp_s, 0.0, 1.0)
    env = 0.5 * (1 - np.cos(np.pi * u))
    denv = np.where((t > 0) & (t < ramp_s), 0.5 * np.pi / ramp_s * np.sin(np.pi * u), 0.0)
    return env, denv


def _axis_pair(axis, s, sd, t):
    zero = np.zeros_like(t)
    if axis == "z":
        return s, sd, zero, zero
    if axis == "x":
        return zero, zero, s, sd
    raise ValueError(f"axis={axis!r}: choose 'z' (vertical) or 'x' (fore-aft)")


def sine(freq_hz: float, amplitude_m: float | None = None, *, accel_amplitude: float | None = None,
         axis: str = "z", ramp_s: float = 1.0) -> FloorMotion:
    """Harmonic floor motion of displacement amplitude ``amplitude_m`` (m) or
    acceleration amplitude ``accel_amplitude`` (m/s^2) at ``freq_hz``."""
    if not (math.isfinite(freq_hz) and freq_hz > 0):
        raise ValueError(f"freq_hz={freq_hz!r} must be > 0")
    if (amplitude_m is None) == (accel_amplitude is None):
        raise ValueError("give exactly one of amplitude_m or accel_amplitude")
    w = 2 * math.pi * freq_hz
    A = amplitude_m if amplitude_m is not None else float(accel_amplitude or 0.0) / (w * w)
    _axis_pair(axis, np.zeros(1), np.zeros(1), np.zeros(1))

    def evaluate(t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(t, float)
        env, denv = _ramp(t, ramp_s)
        s = A * env * np.sin(w * t)
        sd = A * (denv * np.sin(w * t) + env * w * np.cos(w * t))
        return _axis_pair(axis, s, sd, t)

    return FloorMotion(evaluate, name=f"sine {freq_hz:g} Hz")


def sweep(f0_hz: float, f1_hz: float, duration_s: float, amplitude_m: float, *, axis: str = "z",
          ramp_s: float = 1.0) -> FloorMotion:
    """Logarithmic sine sweep from ``f0_hz`` to ``f1_hz`` over ``duration_s``, constant displacement."""
    if not (0 < f0_hz and 0 < f1_hz and f0_hz != f1_hz and duration_s > 0):
        raise ValueError(f"sweep needs 0 < f0 != f1 and duration > 0, got {f0_hz}, {f1_hz}, {duration_s}")
    _axis_pair(axis, np.zeros(1), np.zeros(1), np.zeros(1))
    r = math.log(f1_hz / f0_hz) / duration_s

    def evaluate(t: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        t = np.asarray(t, float)
        tc = np.clip(t, 0, duration_s)
        phase = 2 * math.pi * f0_hz * (np.exp(r * tc) - 1) / r
        freq = f0_hz * np.exp(r * tc)
        env, denv = _ramp(t, ramp_s)
        s = amplitude_m * env * np.sin(phase)
        sd = amplitude_m * (denv * np.sin(phase) + env * 2 * math.pi * freq * np.cos(phase))
        return _axis_pair(axis, s, sd, t)

    return FloorMotion(evaluate, name=f"sweep {f0_hz:g}-{f1_hz:g} Hz")


def time_series(t: ArrayLike, z: ArrayLike | None = None, x: ArrayLike | None = None, *, kind: str = "displacement",
                highpass_hz: float = 0.2) -> FloorMotion:
    """Floor motion from sampled signals (e.g. measured seat-rail data).

    ``kind="displacement"``: ``z``, ``x`` in m, interpolated by cubic splines.
    ``kind="acceleration"``: ``z``, ``x`` in m/s^2, integrated twice with a
    zero-phase 4th-order Butterworth high-pass at ``highpass_hz`` after each
    integration (an accelerometer record has no usable DC or drift; the first
    and last few seconds carry the filter's edge effects). Outside the record the
    floor holds still at its end values.
    """
    from scipy.interpolate import CubicSpline

    t = np.asarray(t, float)
    if t.ndim != 1 or t.size < 4 or np.any(np.diff(t) <= 0) or not np.all(np.isfinite(t)):
        raise ValueError("t must be a strictly increasing 1-D array of >= 4 finite times (s)")
    if z is None and x is None:
        raise ValueError("give at least one of z (vertical) or x (fore-aft)")
    if kind not in ("displacement", "acceleration"):
        raise ValueError(f"kind={kind!r}: choose 'displacement' or 'acceleration'")
    sigs = []
    for name, s in (("z", z), ("x", x)):
        if s is None:
            sigs.append(np.zeros_like(t))
            continue
        s = np.asarray(s, float)
        if s.shape != t.shape or not np.all(np.isfinite(s)):
            raise ValueError(f"{name} must be finite and shaped like t {t.shape}, got {s.shape}")
        if kind == "acceleration":
            dt = float(np.mean(np.diff(t)))
            if np.max(np.abs(np.diff(t) - dt)) > 1e-6 * dt:
                raise ValueError("acceleration input must be uniformly sampled")
            # integrate twice, removing drift below highpass_hz after each integration
            from scipy.integrate import cumulative_trapezoid
            from scipy.signal import butter, sosfiltfilt

            hp = butter(4, highpass_hz, btype="highpass", fs=1.0 / dt, output="sos")
            v = sosfiltfilt(hp, cumulative_trapezoid(s - s.mean(), dx=dt, initial=0.0))
            s = sosfiltfilt(hp, cumulative_trapezoid(v, dx=dt, initial=0.0))
        sigs.append(s)
    splines = [CubicSpline(t, s) for s in sigs]

    def evaluate(tq: ArrayLike) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        tq = np.asarray(tq, float)
        tc = np.clip(tq, t[0], t[-1])
        inside = (tq >= t[0]) & (tq <= t[-1])
        z_, x_ = (sp(tc) for sp in splines)
        zd, xd = (np.where(inside, sp(tc, 1), 0.0) for sp in splines)
        return z_, zd, x_, xd

    return FloorMotion(evaluate, name="time series")


__all__ = ["FloorMotion", "still", "sine", "sweep", "time_series"]
