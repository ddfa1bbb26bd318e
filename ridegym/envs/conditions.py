"""The conditions of a seat-control episode: the road-preview sensor, the domain randomisation of occupant, road
and speed, and the :class:`CoreConfig` that fixes vehicle, seat, human, road and control for a
:class:`ridegym.envs.core.SeatControlCore`. Frozen, validated data; no simulation here.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from .. import comfort
from .. import human as human_mod
from .. import road as road_mod
from ..checks import is_number, number
from ..human import STIFFNESS_DAMPING, HumanParams
from ..plant import COUPLINGS
from ..seat import SeatParams, as_seat_params
from ..simulation import HUMAN_MODELS, MAX_DURATION_S, MAX_SPEED_KMH
from ..vehicle import VehicleParams

_HUMAN_FIELDS = {f.name for f in fields(HumanParams)}


@dataclass(frozen=True)
class PreviewSensor:
    """A look-ahead road sensor: what a preview observation (``preview_s``) and a preview controller
    (``agents.MPCPreview``) read of the road ahead.

    ============  ======  =================================================================================
    field         unit    meaning
    ============  ======  =================================================================================
    ``noise_m``   m       standard deviation of each height reading (white, drawn per reading from the
                          member's Generator)
    ``latency_s`` s       age of the frame the reading comes from: the sensor sees ``range_m`` ahead of
                          where the front wheel was ``latency_s`` ago, so it reaches ``range_m - v latency_s``
                          ahead of the wheel now
    ``range_m``   m       the farthest distance ahead of the front wheel the sensor sees (a reading beyond
                          its reach holds the farthest height it sees)
    ============  ======  =================================================================================

    The default is an ideal sensor (no noise, no latency, unlimited range). :meth:`production` is what the
    stereo camera of a production preview suspension achieves (it scans the road some 15 m ahead; noise of
    millimetres, latency of tens of ms; ``../shared/reference/FACTS.md`` section 9): 2 mm, 30 ms, 15 m.
    """

    noise_m: float = 0.0
    latency_s: float = 0.0
    range_m: float = math.inf

    def __post_init__(self):
        number("PreviewSensor.noise_m", self.noise_m, 0.0, 0.5, unit="m")
        number("PreviewSensor.latency_s", self.latency_s, 0.0, 1.0, unit="s")
        if not (is_number(self.range_m) and self.range_m > 0):
            raise ValueError(f"PreviewSensor.range_m={self.range_m!r} must be a number > 0 m (inf: unlimited)")

    @classmethod
    def production(cls) -> PreviewSensor:
        """A production stereo-camera preview: 2 mm noise, 30 ms latency, 15 m range."""
        return cls(noise_m=0.002, latency_s=0.03, range_m=15.0)


PREVIEW_MAX_S = 5.0
"""The longest preview time (s) the environments take."""
SENSOR_NOISE_STD = np.array([0.05, 0.05, 0.5e-3, 5e-3])
"""Standard deviations of the sensor noise at ``sensor_noise = 1`` (SI): seat and floor
acceleration (m/s^2), travel (m), travel rate (m/s)."""


@dataclass(frozen=True)
class DomainRandomization:
    """What is drawn at every reset, from the environment's ``np_random``.

    human: ``"gaussian"`` (relative sigma ``sigma``, truncated at ``truncate``
    sigmas; the paper's 5 %), ``"uniform"`` (+- ``width`` relative), ``None``
    (nominal), or a callable ``f(rng, nominal: HumanParams) -> dict`` of values.
    params: which human fields (default the 12 stiffness and damping values).
    mass_sigma: relative sigma of one factor scaling all segment masses and
    inertias; posture_sigma_deg: sigma of each reference angle (deg).
    body_mass_kg: (low, high) uniform range of the occupant's body mass (kg): the
    nominal human is scaled to it (:func:`ridegym.human.scaled`) before the rest is drawn.
    road_classes / road_probs: ISO 8608 classes drawn per episode;
    speed_kmh: (low, high) uniform speed range.
    actuator_tau_s: (low, high) uniform range of the actuator's lag (s) of the plant (None: the seat's own); the
    seat's other parameters and every controller's model stay as they are, so a controller meets actuators
    slower or faster than its design. weighed: the probability that the seat weighs its occupant (1: always;
    otherwise the body mass it reads is the nominal occupant's, the reset option ``weighed_kg``). Neither draws
    from ``rng`` when left at its default, so the other draws stay what they were.
    """

    human: str | Callable | None = "gaussian"
    sigma: float = 0.05
    width: float = 0.05
    truncate: float = 3.0
    params: tuple[str, ...] = STIFFNESS_DAMPING
    mass_sigma: float = 0.0
    posture_sigma_deg: float = 0.0
    road_classes: tuple[str, ...] = ("C",)
    road_probs: tuple[float, ...] | None = None
    speed_kmh: tuple[float, float] = (60.0, 60.0)
    body_mass_kg: tuple[float, float] | None = None
    actuator_tau_s: tuple[float, float] | None = None
    weighed: float = 1.0

    def __post_init__(self) -> None:
        if self.actuator_tau_s is not None:
            ok = isinstance(self.actuator_tau_s, (tuple, list)) and len(self.actuator_tau_s) == 2
            lo, hi = self.actuator_tau_s if ok else (math.nan, math.nan)
            if not (is_number(lo) and is_number(hi) and 1e-4 <= lo <= hi <= 0.2):
                raise ValueError(f"randomize actuator_tau_s={self.actuator_tau_s} must be (low, high) s with "
                                 f"1e-4 <= low <= high <= 0.2")
        if not (is_number(self.weighed) and 0 <= self.weighed <= 1):
            raise ValueError(f"randomize weighed={self.weighed!r} must be a probability in [0, 1]")
        if not (self.human is None or callable(self.human) or self.human in ("gaussian", "uniform")):
            raise ValueError(f"randomize human={self.human!r}: choose 'gaussian', 'uniform', None or a callable")
        for name in ("sigma", "width", "mass_sigma", "posture_sigma_deg"):
            v = getattr(self, name)
            if not (is_number(v) and math.isfinite(v) and v >= 0):
                raise ValueError(f"randomize {name}={v!r} must be a finite number >= 0")
        if self.width >= 1:
            raise ValueError(f"randomize width={self.width} must be < 1 (relative half-width)")
        if not self.truncate > 0:
            raise ValueError(f"randomize truncate={self.truncate!r} must be > 0 sigmas")
        bad = [p for p in self.params if p not in _HUMAN_FIELDS]
        if bad:
            raise ValueError(f"randomize params: unknown human parameter(s) {bad}; valid: {sorted(_HUMAN_FIELDS)}")
        for c in self.road_classes:
            road_mod.check_class(c, "randomize road class")
        if self.road_probs is not None:
            p = np.asarray(self.road_probs, float)
            if p.shape != (len(self.road_classes),) or np.any(p < 0) or not math.isclose(p.sum(), 1.0):
                raise ValueError(f"road_probs={self.road_probs} must be {len(self.road_classes)} "
                                 f"non-negative numbers summing to 1")
        ok = isinstance(self.speed_kmh, (tuple, list)) and len(self.speed_kmh) == 2 and all(
            is_number(v) for v in self.speed_kmh)
        lo, hi = self.speed_kmh if ok else (math.nan, math.nan)
        if not (0 < lo <= hi <= MAX_SPEED_KMH):
            raise ValueError(f"randomize speed_kmh={self.speed_kmh} must be (low, high) km/h with "
                             f"0 < low <= high <= {MAX_SPEED_KMH:g} (the simulator's limit)")
        if self.body_mass_kg is not None:
            ok = isinstance(self.body_mass_kg, (tuple, list)) and len(self.body_mass_kg) == 2
            lo, hi = self.body_mass_kg if ok else (math.nan, math.nan)
            if not (is_number(lo) and is_number(hi) and 20 <= lo <= hi <= 250):
                raise ValueError(f"randomize body_mass_kg={self.body_mass_kg} must be (low, high) kg with "
                                 f"20 <= low <= high <= 250")

    def draw_human(self, rng: np.random.Generator, nominal: HumanParams) -> HumanParams:
        if self.body_mass_kg is not None:
            lo, hi = self.body_mass_kg
            nominal = human_mod.scaled(float(lo if lo == hi else rng.uniform(lo, hi)), None, nominal)
        values: dict[str, float] = {}
        if callable(self.human):
            values = dict(self.human(rng, nominal))
        elif self.human == "gaussian" and self.sigma > 0:
            xi = rng.standard_normal(len(self.params))
            xi = np.clip(xi, -self.truncate, self.truncate)
            values = {n: getattr(nominal, n) * max(0.05, 1 + self.sigma * x) for n, x in zip(self.params, xi)}
        elif self.human == "uniform" and self.width > 0:
            u = rng.uniform(-self.width, self.width, len(self.params))
            values = {n: getattr(nominal, n) * (1 + x) for n, x in zip(self.params, u)}
        if self.mass_sigma > 0:
            f = max(0.3, 1 + self.mass_sigma * float(np.clip(rng.standard_normal(), -3, 3)))
            for n in ("m1", "m2", "m3", "J1", "J2", "J3"):
                values[n] = getattr(nominal, n) * f
        if self.posture_sigma_deg > 0:
            d = np.radians(self.posture_sigma_deg) * np.clip(rng.standard_normal(3), -3, 3)
            for n, x in zip(("theta1_ref", "theta2_ref", "theta3_ref"), d):
                values[n] = getattr(nominal, n) + float(x)
        return replace(nominal, **values) if values else nominal

    def draw_plant(self, rng: np.random.Generator, seat: SeatParams | None, nominal_mass_kg: float,
                   options: Mapping[str, Any]) -> tuple[SeatParams | None, float | None]:
        """The plant's seat (None: unchanged) and the mass the seat reads (None: the occupant's own), drawn as
        ``actuator_tau_s`` and ``weighed`` say unless the reset ``options`` give them (``seat``, ``weighed_kg``);
        ``seat``: the environment's seat (None: the default)."""
        out = options.get("seat")
        if out is None and self.actuator_tau_s is not None:
            lo, hi = self.actuator_tau_s
            out = replace(seat or SeatParams(), actuator_tau=float(lo if lo == hi else rng.uniform(lo, hi)))
        weighed = options.get("weighed_kg")
        if weighed is None and self.weighed < 1.0 and rng.uniform() >= self.weighed:
            weighed = float(nominal_mass_kg)
        return out, weighed

    def draw_road(self, rng: np.random.Generator) -> str:
        i = rng.choice(len(self.road_classes), p=self.road_probs) if len(self.road_classes) > 1 else 0
        return str(self.road_classes[int(i)])

    def draw_speed(self, rng: np.random.Generator) -> float:
        lo, hi = self.speed_kmh
        return float(lo if lo == hi else rng.uniform(lo, hi))


def as_randomization(randomize: bool | Mapping[str, Any] | DomainRandomization | None, road: str,
                     speed_kmh: float) -> DomainRandomization:
    """``True``: the paper's 5 % Gaussian; ``False``/None: nominal human; a dict or the dataclass."""
    base: dict[str, Any] = dict(road_classes=(road,), speed_kmh=(speed_kmh, speed_kmh))
    if randomize is True:
        return DomainRandomization(**base)
    if randomize is False or randomize is None:
        return DomainRandomization(human=None, **base)
    if isinstance(randomize, DomainRandomization):
        return randomize
    if isinstance(randomize, Mapping):
        known = {f.name for f in fields(DomainRandomization)}
        bad = [k for k in randomize if k not in known]
        if bad:
            raise ValueError(f"unknown randomize option(s) {bad}; valid: {sorted(known)}")
        return DomainRandomization(**{**base, **randomize})
    raise ValueError(f"randomize={randomize!r}: give True, False, a dict or a DomainRandomization")


RESET_OPTIONS = ("human", "road", "road_seed", "speed_kmh", "seat", "road_gd", "weighed_kg", "sensor_noise")
"""The options a member's reset takes (the environments' docstrings say what each is)."""


def check_reset_options(options: Mapping[str, Any] | None) -> dict[str, Any]:
    """A member's reset options checked (names, types, ranges; ValueError naming the bad one), as a new dict:
    ``human`` as ``{name: float}``, ``weighed_kg`` (the body mass the seat's weight adjustment reads, kg) and
    ``sensor_noise`` (this member's sensor noise, multiples of ``SENSOR_NOISE_STD``; the controllers' filters keep
    assuming the environment's ``sensor_noise``) floats."""
    from ..batch import HUMAN_OVERRIDES
    from ..checks import integer

    options = dict(options or {})
    bad = [k for k in options if k not in RESET_OPTIONS]
    if bad:
        raise ValueError(f"unknown reset option(s) {bad}; valid: {sorted(RESET_OPTIONS)}")
    if "human" in options and not isinstance(options["human"], Mapping):
        raise ValueError(f"reset option human={options['human']!r} must map parameter names to values")
    if options.get("seat") is not None and not isinstance(options["seat"], SeatParams):
        raise ValueError(f"reset option seat={options['seat']!r} must be a ridegym SeatParams")
    if options.get("road_seed") is not None:
        integer("reset option road_seed", options["road_seed"], 0)
    if options.get("weighed_kg") is not None:
        options["weighed_kg"] = number("reset option weighed_kg", options["weighed_kg"], 1.0, 300.0, unit="kg")
    if options.get("sensor_noise") is not None:  # the member's sensors; every controller keeps its assumption
        options["sensor_noise"] = number("reset option sensor_noise", options["sensor_noise"], 0.0, 100.0,
                                         unit="(multiples of the production sensors' noise)")
    else:
        options.pop("sensor_noise", None)
    if "human" in options:
        vals = dict(options["human"])
        unknown = [k for k in vals if k not in HUMAN_OVERRIDES]
        if unknown:
            raise ValueError(f"reset options human: unknown parameter(s) {unknown}")
        bad = [k for k, v in vals.items() if not is_number(v)]
        if bad:
            raise ValueError(f"reset options human: {', '.join(f'{k}={vals[k]!r}' for k in bad)} must be numbers")
        options["human"] = {k: float(v) for k, v in vals.items()}
    return options


@dataclass
class CoreConfig:
    """Configuration of the seat-control environments (see the environment docstrings)."""

    seat: str = "active"
    human: str = "nonlinear"
    coupling: str = "full"
    road: str = "C"
    speed_kmh: float = 60.0
    duration_s: float = 10.0
    control_hz: float = 100.0
    dt_s: float = 1e-3
    combine: str = "rss"
    obs: str = "sensors"
    sensor_noise: float = 0.0
    preview_m: tuple[float, ...] = ()
    preview_s: tuple[float, ...] = ()
    preview_sensor: PreviewSensor | None = None
    observe_mass: bool = False
    endstop_penalty: float = 1.0
    travel_penalty: float = 0.0
    travel_margin: float = 0.75
    terminate_on_endstop: bool = False
    endstop_terminal_penalty: float = 10.0
    force_penalty: float = 0.0
    power_penalty: float = 0.0
    divergence_penalty: float = 100.0
    randomize: Any = True
    human_params: HumanParams | None = None
    seat_params: SeatParams | None = None
    vehicle_params: VehicleParams | None = None
    vehicle: str | None = None

    def validate(self) -> None:
        self.seat_params = as_seat_params(self.seat_params)
        if self.seat not in ("active", "semiactive", "passive", "rigid"):
            raise ValueError(f"seat={self.seat!r}: choose 'active', 'semiactive', 'passive' or 'rigid'")
        if self.human not in HUMAN_MODELS:
            raise ValueError(f"human={self.human!r}: choose one of {', '.join(HUMAN_MODELS)}")
        if self.coupling not in COUPLINGS:
            raise ValueError(f"coupling={self.coupling!r}: choose one of {', '.join(COUPLINGS)}")
        comfort.check_combine(self.combine)
        if self.obs not in ("sensors", "full"):
            raise ValueError(f"obs={self.obs!r}: choose 'sensors' or 'full'")
        for name in ("speed_kmh", "duration_s", "control_hz", "dt_s"):
            v = getattr(self, name)
            if not (is_number(v) and math.isfinite(v) and v > 0):
                raise ValueError(f"{name}={v!r} must be a positive number")
        if self.speed_kmh > MAX_SPEED_KMH:
            raise ValueError(f"speed_kmh={self.speed_kmh!r} must be in (0, {MAX_SPEED_KMH:g}] km/h")
        if self.duration_s > MAX_DURATION_S:
            raise ValueError(f"duration_s={self.duration_s!r} must be at most {MAX_DURATION_S:g} s (an episode)")
        ratio = 1.0 / (self.control_hz * self.dt_s)
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError(f"control_hz={self.control_hz} must divide the physics rate {1 / self.dt_s:g} Hz")
        if not (is_number(self.travel_margin) and 0 <= self.travel_margin < 1):
            raise ValueError(f"travel_margin={self.travel_margin!r} must be a fraction of the stroke in [0, 1)")
        for name in ("sensor_noise", "endstop_penalty", "travel_penalty", "force_penalty", "power_penalty",
                     "divergence_penalty", "endstop_terminal_penalty"):
            v = getattr(self, name)
            if not (is_number(v) and math.isfinite(v) and v >= 0):
                raise ValueError(f"{name}={v!r} must be a finite number >= 0")
        if any(not (math.isfinite(d) and d >= 0) for d in self.preview_m):
            raise ValueError(f"preview_m={self.preview_m} must be distances >= 0 m ahead of the front wheel")
        try:
            self.preview_s = tuple(float(number("preview_s", t, 0.0, PREVIEW_MAX_S, unit="s ahead"))
                                   for t in self.preview_s)
        except TypeError:
            raise ValueError(f"preview_s={self.preview_s!r} must be a sequence of times in [0, "
                             f"{PREVIEW_MAX_S:g}] s ahead") from None
        if self.preview_s and self.preview_m:
            raise ValueError("give preview_s (times ahead, the preview a controller can use) or preview_m "
                             "(distances ahead, kept for the policies trained with it), not both")
        if self.preview_sensor is not None and not isinstance(self.preview_sensor, PreviewSensor):
            raise ValueError(f"preview_sensor={self.preview_sensor!r} must be a ridegym.envs.PreviewSensor or None")
        if not isinstance(self.observe_mass, (bool, np.bool_)):
            raise ValueError(f"observe_mass={self.observe_mass!r} must be True or False")
        road_mod.check_class(self.road, "road")


__all__ = ["PreviewSensor", "PREVIEW_MAX_S", "SENSOR_NOISE_STD", "DomainRandomization", "as_randomization",
           "CoreConfig"]
