"""The adaptive LQG: a bank of LQGs scheduled on the road's roughness, with the end-stop assist.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from ridegym.envs.core import SeatControlCore
from ridegym.simulation import member_human

from .base import Controller, rows_times
from .lq import LQG, OCCUPANT_MASSES_KG, nearest_design, occupant_masses

Threshold = float | np.ndarray
"""A schedule threshold: one value, or one per environment copy (batched tuning, :func:`agents.tune_over_roads`)."""


@dataclass(frozen=True, eq=False)
class AdaptiveLQGGains:
    """The adaptive LQG's design (:class:`AdaptiveLQG` explains each part); SI units. The defaults are the range
    tuning's (``examples/tune_adaptive_lqg.py``; docs/DESIGN_NOTES.md has the measurements). A threshold pair
    ``*_soft`` < ``*_stiff`` ramps its indicator from 0 to 1; ``math.inf`` as ``*_soft`` switches it off.

    ==========================  ========================================================================
    ``r_force``                 LQ force weight (per ``force_max`` squared)
    ``q_travel``                LQ travel weight (per m squared), the soft design's
    ``q_travel_stiff``          the stiff design's travel weight (>= ``q_travel``; None: no gain schedule)
    ``stiffen_soft/_stiff``     stroke demand (floor displacement r.m.s. / stroke) over which the gain stiffens
    ``damping``                 the fallback damper on the travel rate, N s/m (0: the seat's own)
    ``rms_soft/_stiff``         floor acceleration r.m.s., m/s^2 (off by default)
    ``disp_soft/_stiff``        floor displacement r.m.s. above ``highpass_hz`` / stroke
    ``travel_soft/_stiff``      peak travel / stroke, held ``travel_hold_s``
    ``hold_s``                  the r.m.s. windows' time constant, s
    ``highpass_hz``             the floor displacement's high-pass, Hz
    ``travel_hold_s``           the travel peak's decay time, s
    ``member``                  whose plant the design uses (without a bank)
    ``road_class``              the Kalman filter's road model (ISO 8608 class; None: the environment's)
    ``sensor_std``              the filter's sensor noise (4,) (None: the environment's)
    ``endstop_guard``           fraction of the stroke from which force into a stop fades (None: off)
    ``innovation_gate``         the innovation clip, sigmas (None: off)
    ``occupant_masses_kg``      the design bank's body masses, kg (None: one design, ``member``'s occupant)
    ``fade_residual``           a residual policy fades with the fallback (1 - w)
    ``stop_assist``             fraction of the stroke beyond which the actuator pushes back (None: off)
    ``assist_damping``          the stop assist's damping on outward travel, N s/m
    ==========================  ========================================================================
    """

    r_force: float = 0.001
    q_travel: float = 50.0
    damping: float = 0.0
    rms_soft: Threshold = math.inf
    rms_stiff: Threshold = math.inf
    hold_s: float = 2.0
    disp_soft: Threshold = 0.3
    disp_stiff: Threshold = 0.6
    highpass_hz: float = 0.3
    travel_soft: Threshold = 0.7
    travel_stiff: Threshold = 0.95
    travel_hold_s: float = 3.0
    member: int = 0
    road_class: str | None = "C"
    sensor_std: Sequence[float] | np.ndarray | None = None
    endstop_guard: float | None = 0.85
    innovation_gate: float | None = 3.0
    occupant_masses_kg: Sequence[float] | None = OCCUPANT_MASSES_KG
    fade_residual: bool = True
    q_travel_stiff: float | None = None
    stiffen_soft: Threshold = 0.1
    stiffen_stiff: Threshold = 0.3
    stop_assist: float | None = None
    assist_damping: float = 0.0

    def __post_init__(self) -> None:
        if self.stop_assist is not None and not (0.0 <= self.stop_assist < 1.0):
            raise ValueError(f"stop_assist={self.stop_assist!r} must be a fraction of the stroke in [0, 1) or None")
        for name in ("assist_damping", "damping"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{name}={v!r} must be >= 0 N s/m")
        for name, unit in (("rms", "floor acceleration r.m.s., m/s^2"), ("disp", "floor displacement r.m.s. / stroke"),
                           ("travel", "peak travel / stroke")):
            lo, hi = getattr(self, f"{name}_soft"), getattr(self, f"{name}_stiff")
            lo_a, hi_a = np.asarray(lo, float), np.asarray(hi, float)
            on = np.isfinite(lo_a)
            if np.any(np.isnan(lo_a)) or np.any(lo_a < 0) or np.any(on & ~(hi_a > lo_a)) or np.any(np.isnan(hi_a)):
                raise ValueError(f"need 0 <= {name}_soft < {name}_stiff ({unit}; soft = inf: off), got "
                                 f"{lo!r}, {hi!r}")
        for name in ("hold_s", "travel_hold_s", "highpass_hz"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name}={v!r} must be > 0")
        if self.q_travel_stiff is not None and not (math.isfinite(self.q_travel_stiff)
                                                    and self.q_travel_stiff >= self.q_travel):
            raise ValueError(f"q_travel_stiff={self.q_travel_stiff!r} must be >= q_travel={self.q_travel!r} (or None)")
        lo_a, hi_a = np.asarray(self.stiffen_soft, float), np.asarray(self.stiffen_stiff, float)
        if np.any(~np.isfinite(lo_a)) or np.any(lo_a < 0) or np.any(~(hi_a > lo_a)):
            raise ValueError(f"need 0 <= stiffen_soft < stiffen_stiff (floor displacement r.m.s. / stroke), got "
                             f"{self.stiffen_soft!r}, {self.stiffen_stiff!r}")


class AdaptiveLQG(Controller):
    """A constraint-aware LQG: the comfort LQG where the stroke allows, the passive seat where it does not.

    The force is the blend ``(1 - w) F_lqg + w F_damper`` of the LQG's (travel weight
    ``q_travel``) and a damper's on the measured travel rate, ``F_damper = -damping *
    travel_rate`` (N s/m, on top of the seat's own damper; default 0: the fallback is the seat's
    own passive suspension). The schedule ``w`` in [0, 1] is the largest of three indicators,
    each 0 below its ``*_soft`` and 1 above its ``*_stiff`` threshold, linear in between:

    * **road roughness**: the r.m.s. of the floor's vertical acceleration over the last ``hold_s``
      (an exponential window; ``rms_soft``, ``rms_stiff`` in m/s^2; off by default: the range tuning
      found it adds nothing to the other two);
    * **stroke demand**: the r.m.s. of the floor's vertical displacement above ``highpass_hz``
      (twice leaky-integrated floor accelerometer, same window) as a fraction of the stroke
      (``disp_soft``, ``disp_stiff``): an isolating seat needs about that much travel, and at low
      speed a rough road asks for stroke long before the floor accelerates much;
    * **stroke used**: the peak travel as a fraction of the stroke, held with a decay time
      ``travel_hold_s`` (``travel_soft``, ``travel_stiff``): the safety net when a rough stretch
      arrives faster than the windows see it.

    With ``q_travel_stiff``, the LQG's gain is also scheduled, before any fallback: interpolated from the
    soft design's (``q_travel``) to a stiffer one's (``q_travel_stiff``) as the stroke-demand indicator
    rises from ``stiffen_soft`` to ``stiffen_stiff`` (fractions of the stroke), so that a moderately
    rough road meets a stiffer LQG rather than the passive seat.

    ``math.inf`` as a soft threshold switches that indicator off. Thresholds may be arrays with
    one value per environment copy (batched tuning, :func:`agents.tune_over_roads`). A residual
    policy's action fades with ``1 - w`` (``act_with_residual``; ``fade_residual=False``: it does not):
    where the schedule has fallen back to the passive seat, so has the residual. The Kalman estimate sees the blended force;
    the end-stop guard and the innovation gate stay on.

    **Stop assist** (``stop_assist``, a fraction of the stroke; off by default): beyond it the actuator pushes
    back, ramping to its full force at the stop, plus ``assist_damping`` (N s/m) on outward travel: a virtual
    bump stop. It removes the contacts at a price in the ride index (docs/DESIGN_NOTES.md): the r.m.s. ride
    index counts an elastomer impact for less than the push that avoids it.

    **Occupant-aware**: the LQG is designed for the occupant's body mass, as a seat's weight adjustment
    measures it (``core.occupant_mass_kg``): one design per mass of ``occupant_masses_kg`` (kg, the
    occupant scaled from the environment's nominal one, :func:`ridegym.simulation.member_human`), each
    copy driven by the design nearest its occupant (``None``: one design, for ``member``'s occupant).
    One LQG for the seed occupant drives light and heavy occupants into the end-stops; the bank removes that
    (docs/DESIGN_NOTES.md).

    Meant to run on the tuned passive seat's hardware (``SeatParams(damping=<tuned>)``), so that
    ``w = 1`` *is* that passive seat: the actuator then applies no force. (A damper emulated
    through the actuator, ``damping > 0`` on a softer seat, acts with the zero-order hold and the
    actuator lag, and loses to the real damper.) The defaults are tuned over the whole operating range by
    ``examples/tune_adaptive_lqg.py``; docs/DESIGN_NOTES.md has the measurements.
    """

    may_be_infinite = ("rms_soft", "rms_stiff", "disp_soft", "disp_stiff", "travel_soft", "travel_stiff")
    OCCUPANT_MASSES_KG = OCCUPANT_MASSES_KG

    def __init__(self, core: SeatControlCore, gains: AdaptiveLQGGains | None = None, **changes: Any):
        """``gains``: the design (default :class:`AdaptiveLQGGains`'s, the shipped range tuning's defaults);
        ``changes``: gains to change in it by name (``AdaptiveLQG(core, q_travel=80.0)``)."""
        super().__init__(core)
        if gains is not None and not isinstance(gains, AdaptiveLQGGains):
            raise TypeError(f"gains={gains!r} must be an AdaptiveLQGGains (or give the gains by name)")
        bad = sorted(set(changes) - {f.name for f in fields(AdaptiveLQGGains)})
        if bad:
            raise ValueError(f"AdaptiveLQG has no gain {', '.join(map(repr, bad))}; its gains: "
                             f"{', '.join(f.name for f in fields(AdaptiveLQGGains))}")
        g = self.gains = replace(gains or AdaptiveLQGGains(), **changes)
        self.thresholds = {}
        for name in ("rms", "disp", "travel"):
            lo_a, hi_a = np.asarray(getattr(g, f"{name}_soft"), float), np.asarray(getattr(g, f"{name}_stiff"), float)
            with np.errstate(invalid="ignore"):
                self.thresholds[name] = (lo_a, np.where(np.isfinite(lo_a), hi_a - lo_a, 1.0))
        lo_a, hi_a = np.asarray(g.stiffen_soft, float), np.asarray(g.stiffen_stiff, float)
        self.thresholds["stiffen"] = (lo_a, hi_a - lo_a)
        lqg: dict[str, Any] = dict(r_force=g.r_force, q_travel=g.q_travel, member=g.member, road_class=g.road_class,
                   sensor_std=g.sensor_std, endstop_guard=g.endstop_guard, innovation_gate=g.innovation_gate,
                   q_travel_stiff=g.q_travel_stiff)
        if g.occupant_masses_kg is None:
            self.masses = None
            self.bank = [_BlendedLQG(core, **lqg)]
        else:
            self.masses = occupant_masses(g.occupant_masses_kg)
            self.bank = [_BlendedLQG(core, human=member_human(core.nominal, {"body_mass": float(mk)}), **lqg)
                         for mk in self.masses]
        for design in self.bank:
            design.assist = None if g.stop_assist is None else (float(g.stop_assist), float(g.assist_damping))
        first = self.bank[0]
        self.stroke, self.nx, self.model = first.stroke, first.nx, first.model
        self.damping = float(g.damping)
        self.decay = math.exp(-self.dt / float(g.hold_s))
        self.travel_decay = math.exp(-self.dt / float(g.travel_hold_s))
        self.leak = math.exp(-2 * math.pi * float(g.highpass_hz) * self.dt)
        self.fade_residual = bool(g.fade_residual)
        self.rows: np.ndarray | None = None  # which members of the core the rows of a call are (None: all)
        self.occupant_mass: np.ndarray | None = None  # the rows' occupants (kg), overriding the core's and rows

    @classmethod
    def gain_defaults(cls) -> dict[str, Any]:
        return {f.name: f.default for f in fields(AdaptiveLQGGains)}

    def supported_seats(self) -> tuple[str, ...]:
        return ("active",)

    def design_index(self, n: int) -> np.ndarray:
        """For each of the ``n`` rows of a call, the bank design nearest its occupant's body mass."""
        if self.masses is None:
            return np.zeros(n, int)
        return nearest_design(self.core, self.masses, n, self.rows, self.occupant_mass)

    N_SCHEDULE = 6  # floor mean square acceleration, velocity, displacement, its mean square, travel peak, fill

    def state_size(self) -> int:
        return self.bank[0].state_size() + self.N_SCHEDULE

    def _ramp(self, name: str, value: np.ndarray) -> np.ndarray:
        lo, span = self.thresholds[name]
        with np.errstate(invalid="ignore"):
            return np.nan_to_num(np.clip((value - lo) / span, 0.0, 1.0), nan=0.0)

    def schedule(self, obs: np.ndarray, s: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance the schedule's states ``s`` (N, 6) with the observations; the fallback blend ``w`` (N,) and
        the gain schedule's stiffening ``stiff`` (N,), both in [0, 1].

        The exponential windows are bias-corrected (divided by their fill, ``1 - decay^n`` after ``n`` steps),
        so the r.m.s. values are right from the first step of an episode, not ramping up from 0."""
        a = obs[:, 1]
        s[:, 5] = self.decay * s[:, 5] + (1.0 - self.decay)  # 1 - decay^n: the windows' fill
        s[:, 0] = self.decay * s[:, 0] + (1.0 - self.decay) * a ** 2
        s[:, 1] = self.leak * s[:, 1] + a * self.dt
        s[:, 2] = self.leak * s[:, 2] + s[:, 1] * self.dt
        s[:, 3] = self.decay * s[:, 3] + (1.0 - self.decay) * s[:, 2] ** 2
        s[:, 4] = np.maximum(np.abs(obs[:, 2]) / self.stroke, self.travel_decay * s[:, 4])
        fill = s[:, 5]
        disp = np.sqrt(s[:, 3] / fill) / self.stroke
        w = np.maximum(self._ramp("rms", np.sqrt(s[:, 0] / fill)), self._ramp("disp", disp))
        return np.maximum(w, self._ramp("travel", s[:, 4])), self._ramp("stiffen", disp)

    def act_with_residual(self, obs: np.ndarray, state: np.ndarray, residual: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.act(obs, state, residual=np.asarray(residual, float))

    def act(self, obs: np.ndarray, state: np.ndarray, residual: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        return self.residual_end(self.residual_begin(obs, state, action=False)[1], state, residual)

    def residual_begin(self, obs: np.ndarray, state: np.ndarray, action: bool = True) -> tuple[np.ndarray | None, Any]:
        """The schedule's update and each bank design's first half of the step (``state`` is not changed; see
        :meth:`Controller.residual_begin`); ``action=False``: without the residual-free action (None)."""
        with_action = action
        k = self.N_SCHEDULE
        s = state[:, -k:].copy()
        w, stiff = self.schedule(obs, s)
        f_damper = -self.damping * obs[:, 3]
        out = np.zeros(obs.shape[0]) if with_action else None
        parts = []
        idx = self.design_index(obs.shape[0])
        for j in np.unique(idx):
            rows = np.flatnonzero(idx == j)
            lqg = self.bank[j]
            lqg.blend = (w[rows], f_damper[rows], stiff[rows])  # read by its law, in its _begin
            a, pending = lqg.residual_begin(obs[rows], state[rows, :-k], action=with_action)
            if out is not None:
                out[rows] = a
            parts.append((lqg, rows, pending))
        return out, (s, w, parts)

    def residual_end(self, pending: Any, state: np.ndarray, residual: np.ndarray | None) -> tuple[np.ndarray, np.ndarray]:
        s, w, parts = pending
        k = self.N_SCHEDULE
        state[:, -k:] = s
        if residual is not None and self.fade_residual:
            residual = residual * (1.0 - w)
        action = np.zeros(len(s))
        for lqg, rows, p in parts:
            inner = state[rows, :-k]
            action[rows], state[rows, :-k] = lqg.residual_end(p, inner, None if residual is None else residual[rows])
        return action, state


class _BlendedLQG(LQG):
    """The LQG whose force is blended with a damper's, ``(1 - w) F_lqg + w F_damper`` (``blend = (w, F_damper,
    s)``, set by :class:`AdaptiveLQG` before each step), its gain interpolated from the soft design's to the
    stiff one's (``q_travel_stiff``) by ``s`` in [0, 1]."""

    blend: tuple = (0.0, 0.0, 0.0)
    assist: tuple | None = None  # (start, damping): the stop assist, set by AdaptiveLQG

    def __init__(self, core, *, q_travel_stiff: float | None = None, **kwargs):
        super().__init__(core, **kwargs)
        self.K_stiff = None if q_travel_stiff is None else self._gain(float(q_travel_stiff))

    def _limited(self, f, obs, residual):
        f = super()._limited(f, obs, residual)
        if self.assist is None:
            return f
        start, c = self.assist
        u = obs[:, 2] / self.stroke
        v = obs[:, 3]
        over = np.clip((np.abs(u) - start) / (1.0 - start), 0.0, 1.0)
        outward = (u * v) > 0
        push = -np.sign(u) * over * self.fmax - np.where(outward & (over > 0), c * v, 0.0)
        return np.clip(f + push, -self.fmax, self.fmax)

    def _force(self, x, xf):
        w, f_damper, stiff = self.blend
        f = super()._force(x, xf)
        if self.K_stiff is not None:
            f = f + stiff * (-rows_times(np.hstack([x, xf]), self.K_stiff.T)[:, 0] - f)
        return (1.0 - w) * f + w * f_damper


__all__ = ["AdaptiveLQG", "AdaptiveLQGGains", "Threshold"]
