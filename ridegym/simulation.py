"""Batched simulation of the coupled vehicle-seat-occupant model.

:func:`simulate` is the one-call API; :class:`Simulator` is the stateful,
steppable batch underneath it, which the Gymnasium environments drive one
control step at a time. Both integrate with classic RK4 at a fixed step
(1 ms by default) and weight the five comfort components with streaming
filters while integrating, so a large batch holds no time histories unless
``record=True``.

Window rule, the same for every metric and every seat: the ride values,
travel, end-stop hits and contact time, force and power are accumulated over
the output samples of the analysis window ``[start, end)``;
:meth:`Simulator.restart_window` starts it anew at the current step
(rollouts of controllers use it at their window start).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np

from . import comfort, kernel, threads
from . import human as human_mod
from . import road as road_mod
from . import seat as seat_mod
from . import vehicle as vehicle_mod
from .checks import integer, number, numeric_array, short_repr
from .human import HumanParams
from .plant import COUPLINGS, integration_rate, pack_member, stiffness_culprit
from .rig import FloorMotion
from .road import RoadProfile
from .seat import SeatParams
from .vehicle import VehicleParams

HUMAN_MODELS = ("nonlinear", "linear")
STEP_METHOD = "etdrk4-1"
"""The integrator's name and version (exponential RK4 since 0.7): part of the key of every cached result that a
change of the step moves in its last digits (the clairvoyant bounds' tables)."""
RK4_STABLE_HL = 2.5  # |lambda| h of the explicit part kept below this (RK4's real-axis limit is 2.785)
MAX_SUBSTEPS = 256
"""The most steps per output step a member may take (a power of two). A member whose fastest mode left to the
explicit stages (:func:`ridegym.plant.integration_rate`) needs more (|lambda| dt > 640 at dt = 1 ms, e.g. a
thigh damper c1 of 1e7 N s/m, a seat spring of 1e14 N/m) is refused with an error naming the parameter: it
would take minutes per simulated second. A fast real mode (an actuator lag of 1 ns) is an exponential mode
and costs nothing."""
MAX_WORK_STEPS = 2e10
"""The most member-RK4-steps one run may take (about 2-3 hours on 2 cores); more is refused before any compute,
e.g. ``dt_s=1e-9`` (5e10 steps for 50 s): the same rule for ``simulate``, the bound's replays and the CLI."""
WORK_PER_CALL = 1_000_000
"""Member-RK4-steps per call of the compiled kernel (about 0.2-0.5 s on one core): longer runs are
integrated in chunks, so that Ctrl-C and SIGTERM reach Python within a second."""

_HUMAN_FIELDS = {f.name for f in fields(HumanParams)} | {"body_mass", "stature"}
"""HumanParams' fields and the occupant's size: ``body_mass`` (kg) and ``stature`` (m) scale the human
(:func:`ridegym.human.scaled`) before its other fields are set."""
_SEAT_FIELDS = {f.name for f in fields(SeatParams)}
_VEHICLE_FIELDS = {f.name for f in fields(VehicleParams) if not isinstance(f.default, bool)}  # rigid_axles: a preset's

CHANNELS: dict[str, tuple[int, int]] = {
    "accelerations": (kernel.REC_ACC, 5), "weighted": (kernel.REC_WACC, 5), "q": (kernel.REC_Q, 5),
    "qd": (kernel.REC_QD, 5), "floor_z": (kernel.REC_ZF, 1), "floor_x": (kernel.REC_XF, 1),
    "seat_z": (kernel.REC_ZSEAT, 1), "travel": (kernel.REC_TRAVEL, 1),
    "actuator_force": (kernel.REC_FA, 1), "seat_load": (kernel.REC_LOAD, 1),
    "seat_fx": (kernel.REC_FXSEAT, 1), "body_z": (kernel.REC_ZC, 1), "body_pitch": (kernel.REC_THC, 1),
    "wheel_front_z": (kernel.REC_ZUF, 1), "wheel_rear_z": (kernel.REC_ZUR, 1),
    "floor_acceleration": (kernel.REC_FACC, 2), "floor_pitch_acceleration": (kernel.REC_FACC + 2, 1),
    "floor_weighted": (kernel.REC_FWACC, 3),
}
"""Recorded channels: name -> (first row in the kernel's record array, number of rows).
Units SI: accelerations and weighted (the five components, m/s^2 or rad/s^2), q and qd
(human coordinates and rates), floor_z/x, seat_z, travel, body_z, wheel_*_z (m),
body_pitch (rad), actuator_force, seat_load (occupant's downward force on the seat), seat_fx (N);
floor_acceleration (vertical, fore-aft; m/s^2) and floor_pitch_acceleration (rad/s^2) of the floor
under the seat (zero on a rig, which prescribes displacement), floor_weighted (the same three
weighted Wb, Wd, We, no factor; :data:`ridegym.comfort.FLOOR_CHANNELS`)."""


def parameter_names() -> list[str]:
    """Names accepted in ``params``: human fields bare (``k1``; ``body_mass`` kg and ``stature`` m scale the
    whole human, :func:`ridegym.human.scaled`), ``seat.<field>``, ``vehicle.<field>``."""
    return (sorted(_HUMAN_FIELDS) + [f"seat.{n}" for n in sorted(_SEAT_FIELDS)]
            + [f"vehicle.{n}" for n in sorted(_VEHICLE_FIELDS)])


def nominal_value(name: str, vehicle: str | VehicleParams | None = None) -> float:
    """Default value (SI) of a parameter named as in ``params``: ``k1``, ``seat.damping``, ``vehicle.k_front``
    (of ``vehicle``: a preset name or VehicleParams; default the sedan)."""
    if name.startswith("seat.") and name[5:] in _SEAT_FIELDS:
        return float(getattr(SeatParams(), name[5:]))
    if name.startswith("vehicle.") and name[8:] in _VEHICLE_FIELDS:
        return float(getattr(vehicle_mod.as_vehicle(vehicle), name[8:]))
    key = name[6:] if name.startswith("human.") else name
    if key not in _HUMAN_FIELDS:
        raise ValueError(f"unknown parameter {name!r}; valid: {', '.join(parameter_names())}")
    h = HumanParams()
    if key in ("body_mass", "stature"):
        return float(getattr(human_mod, key)(h))
    if key == "backrest_angle" and h.backrest_angle is None:  # None: the backrest follows the trunk
        return float(h.theta2_ref)
    return float(getattr(h, key))


def _split_params(params: Mapping[str, Any] | None) -> tuple[dict, dict, dict, int]:
    """Validate ``params`` and split it by owner; return the batch size it implies."""
    hum, seat, veh = {}, {}, {}
    sizes = {}
    if params is not None and not isinstance(params, Mapping):
        raise ValueError(f"params={params!r} must be a mapping of parameter names to values or arrays")
    for name, value in (params or {}).items():
        if not isinstance(name, str):
            raise ValueError(f"parameter name {name!r} must be a string; valid names: {', '.join(parameter_names())}")
        arr = numeric_array(f"parameter {name}", value)
        if arr.ndim == 1 and arr.size == 0:
            raise ValueError(f"parameter {name} is an empty array: give a value or one per batch member")
        if arr.ndim > 1:
            raise ValueError(f"parameter {name} must be a scalar or a 1-D array, got shape {arr.shape}")
        if arr.ndim == 1:
            sizes[name] = arr.size
        key = name[6:] if name.startswith("human.") else name
        if key in _HUMAN_FIELDS:
            hum[key] = arr
        elif key.startswith("seat.") and key[5:] in _SEAT_FIELDS:
            seat[key[5:]] = arr
        elif key.startswith("vehicle.") and key[8:] in _VEHICLE_FIELDS:
            veh[key[8:]] = arr
        else:
            raise ValueError(f"unknown parameter {name!r}; valid names: {', '.join(parameter_names())}")
    distinct = set(sizes.values())
    if len(distinct) > 1:
        raise ValueError("parameter arrays must share one batch length, got "
                         + ", ".join(f"{k}: {v}" for k, v in sizes.items()))
    return hum, seat, veh, (distinct.pop() if distinct else 0)


def _member(values: dict, b: int) -> dict:
    return {k: float(v if v.ndim == 0 else v[b]) for k, v in values.items()}


@dataclass
class Roads:
    """Road profiles stacked on one grid for the compiled loop."""

    z: np.ndarray  # (R, Nx)
    x0: float
    dx: float
    index: np.ndarray  # (B,) row of each member
    names: list[str]


MAX_ROAD_POINTS = 50_000_000  # 400 MB of road heights: a run longer than this is refused
USER_ROAD_SHIFT_WARN_M = 1e-3


def _seeds(seed) -> np.ndarray:
    """Road seeds as an int64 array; ValueError for anything but integers (1.5 is not a seed)."""
    arr = np.atleast_1d(np.asarray(0 if seed is None else seed, dtype=object))
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"seed={seed!r} must be an integer or a non-empty 1-D sequence of integers")
    return np.array([integer("seed", s, 0, 2 ** 63 - 1) for s in arr], dtype=np.int64)


def _at_rest_height(prof: RoadProfile, wheelbase: float) -> RoadProfile:
    """A user profile shifted so that the road under the rear wheel at the start is at height 0 (the
    vehicle's rest height): a CSV of absolute elevations or a profile that does not start at 0 would
    otherwise be a step at t = 0. Warns when the shift exceeds 1 mm, or when the front wheel starts
    more than 1 mm off the rear's height (a step the vehicle takes at t = 0)."""
    z0 = float(np.interp(prof.x0, prof.x, prof.z))
    zf = float(np.interp(prof.x0 + wheelbase, prof.x, prof.z))
    if abs(z0) > USER_ROAD_SHIFT_WARN_M:
        warnings.warn(f"road {prof.name!r} starts at {z0:.4g} m: shifted by {-z0:.4g} m so that the vehicle starts "
                      f"at rest height", stacklevel=4)
    if abs(zf - z0) > USER_ROAD_SHIFT_WARN_M:
        warnings.warn(f"road {prof.name!r}: the front wheel starts {zf - z0:.4g} m above the rear wheel: a step at "
                      f"t = 0", stacklevel=4)
    return prof if z0 == 0.0 else RoadProfile(prof.z - z0, prof.dx, prof.x0, prof.name)


def _build_roads(road, seed, B: int, length_needed: float, wheelbase: float) -> Roads:
    """Resolve ``road``/``seed`` into R profiles on a common grid and a member -> row map."""
    seeds = _seeds(seed)
    items = list(road) if isinstance(road, (list, tuple)) else [road]
    if not items:
        raise ValueError("road=[]: give a road, or one per batch member")
    if length_needed / 0.02 > MAX_ROAD_POINTS:
        raise ValueError(f"the run needs {length_needed / 1e3:.3g} km of road ({length_needed / 0.02:.3g} heights), "
                         f"more than the limit of {MAX_ROAD_POINTS:.0e}: shorten duration_s or lower speed_kmh")
    if len(items) > 1 and len(seeds) > 1 and len(items) != len(seeds):
        raise ValueError(f"{len(items)} roads and {len(seeds)} seeds: give one, or equal numbers")
    n_roads = max(len(items), len(seeds))
    if n_roads > 1 and B > 1 and n_roads != B:
        raise ValueError(f"{n_roads} roads for a batch of {B}: give one road or one per member")
    profiles: list[RoadProfile] = []
    cache: dict = {}
    for r in range(n_roads):
        item = items[r if len(items) > 1 else 0]
        s = seeds[r if len(seeds) > 1 else 0]
        if isinstance(item, RoadProfile):
            prof = _at_rest_height(item, wheelbase)
        elif isinstance(item, str) and item.lower() == "flat":
            prof = road_mod.flat(length_needed, 0.02)
        elif isinstance(item, str):
            key = (item.upper(), int(s))
            if key not in cache:
                prof = road_mod.random_profile(item, length_needed, seed=int(s))
                # faded in after the front wheel so the run starts from static equilibrium
                cache[key] = RoadProfile(road_mod.fade_in(prof.z, prof.dx, wheelbase), prof.dx,
                                         name=f"ISO 8608 {key[0]} seed {key[1]}")
            prof = cache[key]
        else:
            raise ValueError(f"road={item!r}: give an ISO 8608 class A-H, 'flat', or a RoadProfile")
        profiles.append(prof)
    dx = min(p.dx for p in profiles)
    x0 = min(p.x0 for p in profiles)
    x_end = max(p.x0 + p.length for p in profiles)
    if len({(p.dx, p.x0, p.z.size) for p in profiles}) == 1:
        z = np.stack([p.z for p in profiles])
    else:
        grid = x0 + dx * np.arange(int(math.floor((x_end - x0) / dx)) + 1)
        z = np.stack([np.interp(grid, p.x, p.z) for p in profiles])
    index = np.zeros(B, dtype=np.int64) if n_roads == 1 else np.arange(B, dtype=np.int64)
    return Roads(z=z, x0=x0, dx=dx, index=index, names=[p.name for p in profiles])


MAX_SPEED_KMH = 500.0  # refused above: no road vehicle; a warning above 250 km/h
MAX_DURATION_S = 24 * 3600.0


def _speeds(speed_kmh) -> np.ndarray:
    """Speeds (km/h) as a 1-D array in (0, MAX_SPEED_KMH]; warns above 250 km/h."""
    speeds = np.atleast_1d(numeric_array("speed_kmh", speed_kmh, finite=False))
    if speeds.ndim != 1 or speeds.size == 0 or not np.all(np.isfinite(speeds)) or np.any(speeds <= 0) \
            or np.any(speeds > MAX_SPEED_KMH):
        raise ValueError(f"speed_kmh={speed_kmh!r} must be in (0, {MAX_SPEED_KMH:g}] km/h")
    if np.any(speeds > 250.0):
        warnings.warn(f"speed_kmh up to {speeds.max():g} km/h is beyond the documented range (0, 250] km/h",
                      stacklevel=3)
    return speeds


def _batch_size(B: int, speeds: np.ndarray, road, seed, batch_size: int | None) -> int:
    """The batch size implied by params (B), speeds, roads and seeds, all of which must agree."""
    if speeds.size > 1:
        if B and speeds.size != B:
            raise ValueError(f"speed_kmh has {speeds.size} values for a batch of {B}")
        B = speeds.size
    nseeds = np.atleast_1d(np.asarray(seed if seed is not None else 0)).size
    nroads = len(road) if isinstance(road, (list, tuple)) else 1
    n_in = max(nseeds, nroads)
    if n_in > 1:
        if B and n_in != B:
            raise ValueError(f"{n_in} roads/seeds for a batch of {B}")
        B = n_in
    if batch_size is not None:
        if B and B != batch_size:
            raise ValueError(f"batch_size={batch_size} but the inputs imply {B}")
        B = batch_size
    return max(B, 1)


@dataclass
class Members:
    """The parameter dataclasses of each batch member and their packed rows."""

    P: np.ndarray  # (B, NP)
    human: list[HumanParams]
    seat: list[SeatParams]
    vehicle: list[VehicleParams]
    substeps: np.ndarray  # (B,) RK4 steps per output step of each member


def _members(B: int, split: tuple, h0: HumanParams, s0: SeatParams, v0: VehicleParams, seat: str,
             coupling: str, dt_s: float) -> Members:
    """One (human, seat, vehicle) per member from the defaults and the split ``params``, packed (identical
    ones once)."""
    hum, sea, veh, _ = split
    out = Members(np.zeros((B, kernel.NP)), [], [], [], np.ones(B, np.int64))
    cache: dict = {}
    for b in range(B):
        hv, sv, vv = _member(hum, b), _member(sea, b), _member(veh, b)
        try:
            key = (member_human(h0, hv), replace(s0, **sv) if sv else s0, replace(v0, **vv) if vv else v0)
        except ValueError as e:
            raise ValueError(f"batch member {b}: {e}") from None
        if key not in cache:
            row = pack_member(*key, seat, coupling)
            cache[key] = (row, member_substeps(*key, seat, dt_s, f"batch member {b}", coupling, row))
        out.P[b], out.substeps[b] = cache[key]
        out.human.append(key[0])
        out.seat.append(key[1])
        out.vehicle.append(key[2])
    return out


def member_human(h0: HumanParams, values: Mapping[str, float]) -> HumanParams:
    """``h0`` scaled to ``values``' ``body_mass`` (kg) / ``stature`` (m) if given, then its other fields set
    (the rule of ``params``; the environments' reset option ``human`` follows it too)."""
    if not values:
        return h0
    values = dict(values)
    size = {k: values.pop(k) for k in ("body_mass", "stature") if k in values}
    h = human_mod.scaled(size.get("body_mass"), size.get("stature"), h0) if size else h0
    return replace(h, **values) if values else h


def substeps_for(rate: float, dt_s: float) -> int:
    """RK4 steps per output step of ``dt_s`` that keep ``rate * h <= RK4_STABLE_HL``: the smallest
    power of two that does (so that every member's step divides the batch's finest one)."""
    need = rate * dt_s / RK4_STABLE_HL
    if not need <= MAX_SUBSTEPS:  # also NaN and inf
        return MAX_SUBSTEPS + 1
    return 1 << max(0, math.ceil(math.log2(max(need, 1.0)) - 1e-12))


def member_substeps(human: HumanParams, seat: SeatParams, vehicle: VehicleParams, seat_kind: str, dt_s: float,
                    who: str = "the member", coupling: str = "full", row: np.ndarray | None = None) -> int:
    """The RK4 steps per output step of one member (the step-size rule over the whole coupled plant,
    :func:`ridegym.plant.integration_rate`, which also writes the member's exponential modes into ``row``, its
    packed parameters, when the caller has them).

    Raises ValueError naming the parameter that makes the member too stiff to
    integrate within :data:`MAX_SUBSTEPS`.
    """
    if row is None:
        row = pack_member(human, seat, vehicle, seat_kind, coupling)
    rate = integration_rate(human, seat, seat_kind, vehicle, coupling, row, dt_s)
    n = substeps_for(rate, dt_s)
    if n > MAX_SUBSTEPS:
        culprit = stiffness_culprit(human, seat, seat_kind, vehicle, coupling, dt_s)
        raise ValueError(f"{who} is too stiff to integrate: its fastest mode ({rate:.3g} 1/s) needs "
                         f"{rate * dt_s / RK4_STABLE_HL:.3g} RK4 steps per {dt_s * 1e3:g} ms output step, the "
                         f"limit is {MAX_SUBSTEPS}; the cause: {culprit}")
    return n


class Simulator:
    """A batch of B coupled models that can be stepped, reset and read.

    Build it with :meth:`Simulator.build` (the same arguments as
    :func:`simulate`); ``step(n, force=..., damping=...)`` integrates n steps of
    ``dt`` with a held actuator force command (N, (B,)) and seat damping
    (N s/m, (B,), semi-active seats); ``ride()`` and ``statistics()`` read what
    the accumulators hold; ``observe()`` gives the sensor quantities and
    ``road_ahead()`` the road heights ahead of the front wheels.

    Public state (read it, do not reassign it): ``P`` (B, NP) packed parameters,
    ``Y`` (B, NY) states, ``ACC`` (B, NACC) accumulators, ``status``, ``fail_t``;
    layouts in :mod:`ridegym.kernel`. ``n`` is the batch clock in steps.
    ``window`` is the analysis window in steps ``[start, end)``; ``end`` None:
    open-ended (the environments accumulate until a member is reset).
    """

    def __init__(self, P: np.ndarray, seat_kind: str, human_kind: str, coupling: str,
                 roads: Roads | None, floor: np.ndarray | None, dt: float, window: tuple[int, int | None],
                 human_params: list[HumanParams], seat_params: list[SeatParams],
                 vehicle_params: list[VehicleParams], speed: np.ndarray, combine: str = "rss",
                 substeps=1, n_steps: int = 0, ride_components: str = "paper", open_ended: bool = False):
        self.P = P
        self.B = P.shape[0]
        self.seat = seat_kind
        self.human = human_kind
        self.coupling = coupling
        self.dt = dt
        self.substeps = np.broadcast_to(np.asarray(substeps, np.int64), (self.B,)).copy()  # per member
        self.fs = 1.0 / dt
        self.window = (int(window[0]), None if window[1] is None else int(window[1]))
        self.n_steps = int(n_steps)  # the run's length in steps (simulate); 0: open-ended
        self.open_ended = bool(open_ended) or self.n_steps == 0  # environments step on past n_steps
        self.combine = comfort.check_combine(combine)
        comfort.check_ride_components(ride_components)
        self.ride_components = ride_components
        self._set_roads(roads)
        self.human_params = human_params
        self.seat_params = seat_params
        self.vehicle_params = vehicle_params
        self._wheelbase = np.array([v.wheelbase for v in vehicle_params], float)  # (B,) m, kept with them
        self.speed = speed
        self.sos = comfort.sos_bank(self.fs, [c.weighting for c in comfort.WEIGHTED_CHANNELS])
        self._floor = floor if floor is not None else np.zeros((1, 4, 1))
        self._floor_idx = np.zeros(self.B, np.int64)
        self._flags = (kernel.SEAT_RIGID if seat_kind == "rigid" else kernel.SEAT_SUSPENDED,
                       kernel.HUMAN_LINEAR if human_kind == "linear" else kernel.HUMAN_NONLINEAR,
                       int(coupling == "full"), kernel.EXCITE_RIG if floor is not None else kernel.EXCITE_VEHICLE)
        self.c_min = np.array([s.c_min for s in seat_params])
        self.c_max = np.array([s.c_max for s in seat_params])
        self.c_nominal = np.array([s.damping for s in seat_params])
        self._zeros = np.zeros(self.B)
        self._norec = np.zeros((self.B, kernel.NREC, 0))
        self._no_sensors = np.zeros((0, 6))
        self.Y = np.zeros((self.B, kernel.NY))
        self.FZ = np.zeros((self.B, kernel.NCH, self.sos.shape[1], 2))
        self.ACC = np.zeros((self.B, kernel.NACC))
        self.status = np.zeros(self.B, np.int64)
        self.fail_t = np.full(self.B, np.nan)
        self.n = 0
        self._floor_sub = int(self.substeps.max())  # the half-step grid the rig's floor was sampled on
        self.reset()

    # ------------------------------------------------------------ building
    @classmethod
    def build(cls, road="C", speed_kmh=60.0, duration_s=50.0, seat="rigid", human="nonlinear",
              coupling="full", seed=0, params=None, *, dt_s=1e-3, window_s=comfort.DEFAULT_WINDOW,
              combine="rss", rig: FloorMotion | None = None, human_params: HumanParams | None = None,
              seat_params: SeatParams | None = None, vehicle_params: VehicleParams | None = None,
              batch_size: int | None = None, open_ended: bool = False, vehicle: str | VehicleParams | None = None,
              ride_components: str = "paper") -> Simulator:
        """A batch built from :func:`simulate`'s arguments.

        ``open_ended``: the analysis window starts at 0 and never ends (the
        environments step on past ``duration_s`` while members reset one by one);
        ``window_s`` is then ignored.
        """
        seat_mod.check_kind(seat)
        if human not in HUMAN_MODELS:
            raise ValueError(f"unknown human model {human!r}; choose one of {', '.join(HUMAN_MODELS)}")
        if coupling not in COUPLINGS:
            raise ValueError(f"unknown coupling {coupling!r}; choose one of {', '.join(COUPLINGS)}")
        comfort.check_combine(combine)
        comfort.check_ride_components(ride_components)
        if rig is not None and ride_components != "paper":
            raise ValueError(f"ride_components={ride_components!r} needs the floor's pitch, which a rig does not "
                             f"track: use 'paper' with rig=")
        if vehicle is not None and vehicle_params is not None:
            raise ValueError("give vehicle= (a preset name or VehicleParams) or vehicle_params=, not both")
        if vehicle is not None:
            vehicle_params = vehicle_mod.as_vehicle(vehicle)
        dt_s = number("dt_s", dt_s, 0, 2e-3, low_open=True, unit="s (the weightings need fs >= 500 Hz)")
        duration_s = number("duration_s", duration_s, 0, MAX_DURATION_S, low_open=True, unit="s")
        if duration_s < dt_s:
            raise ValueError(f"duration_s={duration_s!r} is shorter than one output step dt_s={dt_s:g} s")
        window = (0, None) if open_ended else _window_steps(window_s, duration_s, dt_s)
        speeds = _speeds(speed_kmh)
        split = _split_params(params)
        B = _batch_size(split[3], speeds, road, seed, batch_size)
        for name, value, cls_ in (("human_params", human_params, HumanParams), ("seat_params", seat_params, SeatParams),
                                  ("vehicle_params", vehicle_params, VehicleParams)):
            if value is not None and not isinstance(value, cls_):
                raise ValueError(f"{name}={value!r} must be a ridegym {cls_.__name__} (or None for the defaults)")
        m = _members(B, split, human_params or HumanParams(), seat_params or SeatParams(),
                     vehicle_params or VehicleParams(), seat, coupling, dt_s)
        speed = np.broadcast_to(speeds / 3.6, (B,)).astype(float).copy()
        m.P[:, kernel.P_SPEED] = speed
        nsteps = int(round(duration_s / dt_s))
        floor, roads = None, None
        if rig is not None:
            floor = _floor_motion(rig, dt_s, int(m.substeps.max()), nsteps)
        else:
            wheelbase = max(v.wheelbase for v in m.vehicle)
            length = float(np.max(speed)) * duration_s + wheelbase + 5.0
            roads = _build_roads(road, seed, B, length, wheelbase)
            m.P[:, kernel.P_XSTART] = roads.x0
        work = float(nsteps) * float(m.substeps.sum())
        if not open_ended and work > MAX_WORK_STEPS:
            raise ValueError(f"{B} members x {duration_s:g} s at dt_s={dt_s:g} s is {work:.3g} RK4 steps, more than the "
                             f"limit of {MAX_WORK_STEPS:.0e} (hours of compute): use a shorter run, a larger dt_s "
                             f"(1e-3 s resolves the model) or several calls")
        return cls(m.P, seat, human, coupling, roads, floor, dt_s, window, m.human, m.seat, m.vehicle, speed,
                   combine, m.substeps, nsteps, ride_components, open_ended)

    # ------------------------------------------------------- per member
    def set_member(self, b: int, human_params: HumanParams | None = None,
                   seat_params: SeatParams | None = None, vehicle_params: VehicleParams | None = None,
                   speed_kmh: float | None = None) -> None:
        """Re-parameterise member ``b`` (domain randomisation); call :meth:`reset` on it afterwards.

        The member's RK4 steps follow from its own parameters (ValueError if it is too stiff);
        the rest of the batch is not touched.
        """
        hp = human_params or self.human_params[b]
        sp = seat_params or self.seat_params[b]
        vp = vehicle_params or self.vehicle_params[b]
        p = pack_member(hp, sp, vp, self.seat, self.coupling)
        substeps = member_substeps(hp, sp, vp, self.seat, self.dt, coupling=self.coupling, row=p)
        if self.floor_motion is not None and substeps > self._floor_sub:
            raise ValueError(f"a rig-driven batch cannot take a member stiffer than the rig was sampled for "
                             f"({substeps} > {self._floor_sub} RK4 steps per output step)")
        p[kernel.P_XSTART] = self.P[b, kernel.P_XSTART]
        p[kernel.P_N0] = self.P[b, kernel.P_N0]
        p[kernel.P_SPEED] = self.P[b, kernel.P_SPEED] if speed_kmh is None else speed_kmh / 3.6
        if not p[kernel.P_SPEED] > 0:
            raise ValueError(f"speed_kmh={speed_kmh!r} must be > 0")
        self.P[b] = p
        self.speed[b] = p[kernel.P_SPEED]
        self.human_params[b], self.seat_params[b], self.vehicle_params[b] = hp, sp, vp
        self._wheelbase[b] = vp.wheelbase
        self.c_min[b], self.c_max[b], self.c_nominal[b] = sp.c_min, sp.c_max, sp.damping
        self.substeps[b] = substeps

    def allocate_roads(self, n_points: int, dx: float) -> None:
        """One flat road row of ``n_points`` heights at spacing ``dx`` (m) per member, from x = 0."""
        if self.roads is None:
            raise ValueError("a rig-driven simulator has no road")
        self._set_roads(Roads(z=np.zeros((self.B, int(n_points))), x0=0.0, dx=float(dx),
                              index=np.arange(self.B, dtype=np.int64), names=["flat"] * self.B))

    def set_road(self, b: int, z: np.ndarray, x_start: float = 0.0) -> None:
        """Give member ``b`` its own road heights (after :meth:`allocate_roads`).

        The member's rear wheel is at ``x_start`` (m along the row) now, and its clock starts now
        (its time is 0 at the current batch step: a restarted member integrates exactly as a fresh one).
        """
        if self.roads is None or self.roads.z.shape[0] != self.B:
            raise ValueError("call allocate_roads() before set_road()")
        n = self.roads.z.shape[1]
        b = integer("b", b, 0, self.B - 1)
        z = numeric_array("z", z, (-1,))
        if z.size == 0:
            raise ValueError("z must hold at least one road height (m)")
        x_start = number("x_start", x_start, 0.0, (n - 1) * self.roads.dx, unit="m")
        self.roads.z[b, :] = z[-1] if z.size < n else 0.0  # a shorter road holds its last height
        self.roads.z[b, : min(n, z.size)] = z[:n]
        self.P[b, kernel.P_XSTART] = self.roads.x0 + x_start
        self.P[b, kernel.P_N0] = self.n

    @property
    def time(self) -> float:
        """The batch clock, s (members given a road later run on their own clocks, :meth:`member_time`)."""
        return self.n * self.dt

    def member_time(self) -> np.ndarray:
        """(B,) each member's own time, s (0 when it was last given a road by :meth:`set_road`)."""
        return (self.n - self.P[:, kernel.P_N0]) * self.dt

    @property
    def floor_motion(self) -> np.ndarray | None:
        """The rig's floor motion (1, 4, samples) on the half-step grid, or None (vehicle-driven)."""
        return self._floor if self._flags[3] == kernel.EXCITE_RIG else None

    # ------------------------------------------------------------- running
    def reset(self, mask=None) -> None:
        """Put members (all, or a boolean/index ``mask``) back at static equilibrium, t = 0."""
        idx = np.arange(self.B) if mask is None else np.arange(self.B)[np.asarray(mask)]
        self.Y[idx] = 0.0
        self.Y[idx, 5:10] = self.P[idx, kernel.P_Q0:kernel.P_Q0 + 5]
        self.FZ[idx] = 0.0
        self.ACC[idx] = 0.0
        self.status[idx] = kernel.STATUS_OK
        self.fail_t[idx] = np.nan
        if mask is None:
            self.n = 0
            self.P[:, kernel.P_N0] = 0.0  # every member's clock restarts with the batch's

    def restart_window(self) -> None:
        """Zero every member's accumulators: the analysis window starts at the current step."""
        self.ACC[:] = 0.0

    def _set_roads(self, roads: Roads | None) -> None:
        self.roads = roads
        # the kernel's road arguments: (heights, row of each member, x0, dx), rebuilt when the roads are replaced
        self._road_cache = ((np.zeros((1, 2)), np.zeros(self.B, np.int64), 0.0, 1.0) if roads is None
                            else (roads.z, roads.index, float(roads.x0), float(roads.dx)))

    def step(self, nsteps: int, force=None, damping=None, record: np.ndarray | None = None,
             rec_every: int = 1, record_from: int | None = None, observe_into: np.ndarray | None = None) -> None:
        """Integrate ``nsteps`` steps with held commands; ``record`` (B, NREC, m) receives samples, its
        index 0 being batch step ``record_from`` (default: now; give the same value over several calls
        to fill one record). ``observe_into``: a writeable C-contiguous float64 (B, 6) array that receives the
        sensor quantities at the end, what :meth:`observe` with the same commands gives, from the same kernel
        call (the environments' control step)."""
        u = self._zeros if force is None else self._per_member("force", force, finite=False)
        cs = self.c_nominal if damping is None else np.clip(self._per_member("damping", damping, finite=False),
                                                            self.c_min, self.c_max)
        if type(nsteps) is not int or nsteps < 0:
            nsteps = integer("nsteps", nsteps, 0)
        if observe_into is not None:
            self._check_sensor_buffer(observe_into)
        rig = self.floor_motion is not None
        if not self.open_ended and self.n + nsteps > self.n_steps and not rig:
            raise ValueError(f"nsteps={nsteps} would step to {self.n + nsteps}, beyond the run's {self.n_steps} steps "
                             f"({self.n_steps * self.dt:g} s at dt {self.dt:g} s)")
        if nsteps * self.dt > MAX_DURATION_S:  # open-ended batches (environments): one call at most a day
            raise ValueError(f"nsteps={nsteps} is {nsteps * self.dt:g} s in one call; at most {MAX_DURATION_S:g} s")
        if type(rec_every) is not int or rec_every < 1:
            rec_every = integer("rec_every", rec_every, 1)
        if record is not None and (record.shape[:2] != (self.B, kernel.NREC) or record.dtype != np.float64
                                   or not record.flags.c_contiguous or record.ndim != 3):
            raise ValueError(f"record must be a C-contiguous float64 array of shape ({self.B}, {kernel.NREC}, m), "
                             f"got {record.dtype} {record.shape}")
        if rig and self.n + nsteps > self.n_steps:
            raise ValueError(f"the rig's floor motion was sampled for {self.n_steps} steps; stepping to "
                             f"{self.n + nsteps} would run past it")
        rec = record if record is not None else self._norec
        w0, w1 = self.window
        w1 = 2 ** 62 if w1 is None else w1
        if damping is not None:
            cs = np.ascontiguousarray(cs)
        road = self._road_cache
        sub = self.substeps
        if self.B == 1:  # a single environment's step: no reductions
            sub_max = per_step = int(sub[0])
        else:
            sub_max, per_step = int(sub.max()), int(sub.sum())  # per_step: member-RK4-steps per output step
        if rig:
            sub_max = self._floor_sub
        chunk = max(1, WORK_PER_CALL // max(per_step, 1))  # output steps per kernel call
        done, rec_step0 = 0, self.n if record_from is None else integer("record_from", record_from, 0)
        last_floor = self._floor.shape[2] - 1
        if observe_into is not None and nsteps == 0:
            self.observe(u, cs, observe_into)
        while done < nsteps:
            k = min(chunk, nsteps - done)
            out = observe_into if observe_into is not None and done + k == nsteps else self._no_sensors
            threads.run(kernel.advance, kernel.advance_serial, self.B, per_step * k,
                        self.Y, self.FZ, self.ACC, self.status, self.fail_t, self.P, *road, self._floor,
                        self._floor_idx, u, cs, self.sos, *self._flags, self.n, k, self.dt, self.substeps,
                        sub_max, w0, w1, rec, rec_every, rec_step0, out,
                        min(2 * self._floor_sub * (self.n + k), last_floor))
            self.n += k
            done += k

    def _check_sensor_buffer(self, out) -> None:
        if not (isinstance(out, np.ndarray) and out.shape == (self.B, 6) and out.dtype == np.float64
                and out.flags.c_contiguous and out.flags.writeable):
            raise ValueError(f"out must be a writeable C-contiguous float64 array of shape ({self.B}, 6), got "
                             f"{short_repr(out)}")

    def _per_member(self, name: str, value, finite: bool) -> np.ndarray:
        """A command or input for every member as a C-contiguous float64 (B,) array: one number for all, or one
        per member; never NaN, and infinite only where not ``finite`` (a force beyond the limit saturates).
        A float64 (B,) array passes as it is: the environments' hot path, checked where they made it."""
        if isinstance(value, np.ndarray) and value.shape == (self.B,) and value.dtype == np.float64 \
                and value.flags.c_contiguous:
            return value
        a = numeric_array(name, value, finite=finite)
        if a.ndim > 1 or (a.ndim == 1 and a.shape[0] != self.B) or np.isnan(a).any():
            raise ValueError(f"{name} must be a number or one non-NaN number per member, shape ({self.B},); got "
                             f"{short_repr(value)}")
        return np.ascontiguousarray(np.broadcast_to(a, (self.B,)))

    def rhs_function(self, b: int, force: float = 0.0, damping: float | None = None):
        """``f(t, y) -> dy/dt`` (NY,) of member ``b``'s equations, with the actuator command ``force``
        (N) and seat damping (N s/m, default nominal) held: for reference integrators (solve_ivp)."""
        z, idx, x0, dx = self._road_cache
        p, row, frow, inv_dx = self.P[b], int(idx[b]), int(self._floor_idx[b]), 1.0 / dx
        cs = float(self.c_nominal[b] if damping is None else damping)
        force = float(force)
        flags = self._flags
        aux = np.empty(kernel.NAUX)
        rig = flags[3] == kernel.EXCITE_RIG
        half_steps = 2.0 * self._floor_sub / self.dt
        last = self._floor.shape[2] - 1

        def f(t, y):
            hidx = min(max(int(round(t * half_steps)), 0), last) if rig else 0  # the rig's floor sample
            dy = np.empty(kernel.NY)
            kernel.rhs(t, hidx, y, dy, p, z, row, x0, inv_dx, self._floor, frow, force, cs, *flags, aux)
            return dy

        return f

    def observe(self, force: np.ndarray, damping: np.ndarray, out: np.ndarray) -> np.ndarray:
        """Sensor quantities of every member now into ``out`` (B, 6) (see ``kernel.observe``): seat and
        floor vertical acceleration (m/s^2), travel (m), travel rate, seat and floor velocity (m/s)."""
        force, damping = self._per_member("force", force, False), self._per_member("damping", damping, True)
        self._check_sensor_buffer(out)
        # one rhs per member, a quarter of an RK4 step: parallel only for tens of thousands of members
        threads.run(kernel.observe, kernel.observe_serial, self.B, self.B // 4,
                    self.Y, self.P, *self._road_cache, self._floor, self._floor_idx, force, damping,
                    *self._flags, self.n, self.dt, min(2 * self._floor_sub * self.n, self._floor.shape[2] - 1), out)
        return out

    def road_ahead(self, distances_m: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
        """Road heights (B, k), m, at ``distances_m`` ahead of each member's front wheel now: (k,) the same for
        every member, or (B, k) one row per member (negative: behind the front wheel, e.g. -wheelbase is the
        rear wheel). ``rows``: only these members (then (len(rows), k), and ``distances_m`` (k,) or
        (len(rows), k))."""
        r = self.roads
        if r is None:
            raise ValueError("a rig-driven simulator has no road ahead")
        d = numeric_array("distances_m", distances_m)
        sel = np.arange(self.B) if rows is None else np.asarray(rows, np.int64)
        if sel.ndim != 1 or (sel.size and (sel.min() < 0 or sel.max() >= self.B)):
            raise ValueError(f"rows must be member indices in [0, {self.B}), got {rows!r}")
        if not (d.ndim == 1 or (d.ndim == 2 and d.shape[0] == sel.size)):
            raise ValueError(f"distances_m must have shape (k,) or ({sel.size}, k), got {d.shape}")
        d = np.broadcast_to(d, (sel.size, d.shape[-1]))
        x_front = self.P[sel, kernel.P_XSTART] + self.speed[sel] * self.member_time()[sel] + self._wheelbase[sel]
        last = r.z.shape[1] - 1.000001
        idx = np.clip((x_front[:, None] + d - r.x0) / r.dx, 0, last)
        i0 = idx.astype(np.int64)
        w = idx - i0
        road_rows = r.index[sel, None]
        return (1 - w) * r.z[road_rows, i0] + w * r.z[road_rows, i0 + 1]

    @property
    def diverged(self) -> np.ndarray:
        """(B,) members stopped: their state turned non-finite or left the physical envelope."""
        return self.status != kernel.STATUS_OK

    def failure_messages(self) -> list[str]:
        """One line per stopped member: when and why (``kernel.STATUS_*``)."""
        why = {kernel.STATUS_DIVERGED: "state became non-finite",
               kernel.STATUS_NONPHYSICAL: "state left the physical envelope (a numerical instability: travel, "
                                          "acceleration or posture beyond kernel.NONPHYSICAL_*)"}
        return [f"member {b}: {why.get(int(self.status[b]), 'stopped')} at t = {self.fail_t[b]:.4f} s; stopped there"
                for b in np.flatnonzero(self.diverged)]

    def ride(self) -> comfort.RideValues:
        """Ride values of the accumulated analysis window (NaN for diverged members)."""
        A = self.ACC
        n = np.maximum(A[:, kernel.A_N], 1.0)
        nch = kernel.NCH
        rv = comfort.ride_from_moments(A[:, kernel.A_SUM2:kernel.A_SUM2 + nch], A[:, kernel.A_SUM4:kernel.A_SUM4 + nch],
                                       A[:, kernel.A_MAX:kernel.A_MAX + nch], n, self.fs, self.combine,
                                       self.ride_components)
        bad = self.diverged | (A[:, kernel.A_N] == 0)
        if bad.any():
            for d in (rv.components, rv.vdv, rv.crest):
                for k in d:
                    d[k] = np.where(bad, np.nan, d[k])
            rv = replace(rv, overall=np.where(bad, np.nan, rv.overall),
                         vdv_overall=np.where(bad, np.nan, rv.vdv_overall))
        return rv

    def statistics(self) -> dict[str, np.ndarray]:
        """Seat statistics (B,) of the analysis window: ``max_travel_m``, ``end_stop_hits``,
        ``end_stop_time_s``, ``force_rms_n``, ``force_max_n`` (N), ``power_mean_w`` (W, positive:
        the actuator delivers energy); the floor under the seat: ``floor_wrms`` (B, 3), the
        weighted r.m.s. of its vertical (Wb), fore-aft (Wd, m/s^2) and pitch (We, rad/s^2)
        acceleration, no axis factor; ``seat_value_pct``: the SEAT value (ISO 10326-1), the seat
        surface's vertical Wb r.m.s. (at the occupant's hip, the ride index's first component)
        over the floor's, in % (NaN on a rig, whose floor acceleration is not tracked)."""
        A = self.ACC
        n = np.maximum(A[:, kernel.A_N], 1.0)
        f0 = kernel.A_SUM2 + kernel.NCOMP
        floor = np.sqrt(A[:, f0:f0 + kernel.NFLOOR] / n[:, None])
        with np.errstate(invalid="ignore", divide="ignore"):
            seat_value = np.where(floor[:, 0] > 0, 100.0 * np.sqrt(A[:, kernel.A_SUM2] / n) / floor[:, 0], np.nan)
        return {
            "floor_wrms": floor, "seat_value_pct": seat_value,
            "max_travel_m": A[:, kernel.A_TRAVEL_MAX].copy(),
            "end_stop_hits": A[:, kernel.A_HITS].astype(int),
            "end_stop_time_s": A[:, kernel.A_CONTACT] * self.dt,
            "force_rms_n": np.sqrt(A[:, kernel.A_F2] / n),
            "force_max_n": A[:, kernel.A_FMAX].copy(),
            "power_mean_w": A[:, kernel.A_POWER] / n,
        }


def _force_series(force, B: int, N: int) -> np.ndarray | None:
    """An actuator force time series (B, K) from ``simulate``'s argument, or None for a held command."""
    if force is None:
        return None
    F = np.asarray(force, float)
    if F.ndim == 1 and B == 1 and F.size > 1:
        F = F[None]
    if F.ndim != 2:
        return None
    if F.shape[0] != B or F.shape[1] < 1:
        raise ValueError(f"actuator_force time series must have shape ({B}, K), got {F.shape}")
    if N % F.shape[1]:
        raise ValueError(f"actuator_force has {F.shape[1]} samples for {N} output steps: the steps per sample "
                         f"must be whole (K must divide {N})")
    return F


def _vehicle_name(v: VehicleParams) -> str:
    """The preset a vehicle is, or ``"custom"``."""
    return next((name for name, p in vehicle_mod.PRESETS.items() if p == v), "custom")


def _window_steps(window_s, duration_s: float, dt_s: float) -> tuple[int, int]:
    window_s = comfort.resolve_window(window_s, duration_s)
    if window_s is None:
        window_s = (0.0, duration_s)
    try:
        w0, w1 = (number("window_s", v) for v in window_s)
    except (TypeError, ValueError) as e:
        if isinstance(e, ValueError) and "window_s=" in str(e) and "must be a number" in str(e):
            raise
        raise ValueError(f"window_s={window_s!r} must be (start, end) in s, or None") from None
    if not (0 <= w0 < w1):
        raise ValueError(f"analysis window {window_s} must satisfy 0 <= start < end (s)")
    if duration_s < w1 - 1e-12:
        raise ValueError(f"duration_s={duration_s} is shorter than the analysis window "
                         f"{w0:g}-{w1:g} s; lengthen it or pass window_s=(start, end)")
    k0, k1 = int(math.ceil(w0 / dt_s - 1e-9)), int(math.ceil(w1 / dt_s - 1e-9))
    if k1 <= k0:
        raise ValueError(f"analysis window {w0:g}-{w1:g} s holds no output sample at dt_s={dt_s:g} s: widen it")
    return k0, k1


def _floor_motion(rig: FloorMotion, dt_s: float, substeps: int, nsteps: int) -> np.ndarray:
    """The rig's floor motion sampled every half RK4 step, (1, 4, 2 nsteps substeps + 1)."""
    if not isinstance(rig, FloorMotion):
        raise ValueError(f"rig={rig!r} must be a ridegym.rig.FloorMotion")
    if 2 * nsteps * substeps + 1 > MAX_ROAD_POINTS:
        raise ValueError(f"the rig's floor motion would need {2 * nsteps * substeps + 1:.3g} samples (more than "
                         f"{MAX_ROAD_POINTS:.0e}): shorten duration_s")
    th = 0.5 * dt_s / substeps * np.arange(2 * nsteps * substeps + 1)
    floor = np.stack([np.asarray(v, float) for v in rig.evaluate(th)])[None]
    if not np.all(np.isfinite(floor)):
        raise ValueError("rig floor motion is not finite")
    return floor


@dataclass
class SimResult:
    """Result of :func:`simulate`; every array keeps the batch axis B first.

    ride_index (B,): overall ride value, m/s^2 (BS 6841, ``combine``);
    components: name -> (B,) component ride values, m/s^2;
    comfort: label per member; vdv, vdv_overall, crest: see
    :class:`ridegym.comfort.RideValues`; max_travel_m, end_stop_hits,
    end_stop_time_s, force_rms_n, force_max_n, power_mean_w: seat statistics
    over the analysis window; floor_wrms (B, 3): the weighted r.m.s. of the floor
    under the seat, vertical Wb and fore-aft Wd (m/s^2), pitch We (rad/s^2), no
    factor; seat_value_pct (B,): the SEAT value, %, of ISO 10326-1 (seat-surface
    vertical Wb r.m.s. over the floor's); diverged (B,) and messages for failed members.
    With ``record``: t (N,) and channels (B, ..., N): accelerations and
    weighted (5 components, SI), q and qd (human coordinates and rates),
    floor_z, floor_x, seat_z, travel, actuator_force, seat_load (occupant's
    downward force on the seat, N), body_z, body_pitch, wheel_front_z, wheel_rear_z,
    floor_acceleration (B, 2, N: vertical, fore-aft, m/s^2), floor_pitch_acceleration,
    floor_weighted (:data:`CHANNELS`).
    """

    ride: comfort.RideValues
    max_travel_m: np.ndarray
    end_stop_hits: np.ndarray
    end_stop_time_s: np.ndarray
    force_rms_n: np.ndarray
    force_max_n: np.ndarray
    power_mean_w: np.ndarray
    floor_wrms: np.ndarray
    seat_value_pct: np.ndarray
    diverged: np.ndarray
    messages: list[str]
    config: dict
    t: np.ndarray | None = None
    channels: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def ride_index(self) -> np.ndarray:
        return self.ride.overall

    @property
    def components(self) -> dict[str, np.ndarray]:
        return self.ride.components

    @property
    def comfort(self) -> list[str]:
        return comfort.comfort_label(self.ride.overall)

    @property
    def batch_size(self) -> int:
        return int(self.ride.overall.shape[0])

    def __getattr__(self, name):  # recorded channels as attributes
        ch = self.__dict__.get("channels", {})
        if name in ch:
            return ch[name]
        raise AttributeError(f"SimResult has no attribute {name!r}"
                             + (" (pass record=True to keep time histories)" if name in CHANNELS else ""))

    def summary(self) -> dict:
        """JSON-ready summary; scalars for a batch of one, lists otherwise."""
        def val(a):
            a = np.asarray(a, float)
            out = [None if not math.isfinite(x) else float(x) for x in a]
            return out[0] if self.batch_size == 1 else out

        labels = self.comfort
        return {
            "ride_index": val(self.ride_index),
            "components": {k: val(v) for k, v in self.components.items()},
            "comfort": labels[0] if self.batch_size == 1 else labels,
            "vdv": {k: val(v) for k, v in self.ride.vdv.items()},
            "vdv_overall": val(self.ride.vdv_overall),
            "crest_factor": {k: val(v) for k, v in self.ride.crest.items()},
            "max_travel_m": val(self.max_travel_m),
            "end_stop_hits": val(self.end_stop_hits),
            "force_rms_n": val(self.force_rms_n),
            "floor_wrms": {c.name: val(self.floor_wrms[:, i]) for i, c in enumerate(comfort.FLOOR_CHANNELS)},
            "seat_value_pct": val(self.seat_value_pct),
            "diverged": [bool(d) for d in self.diverged] if self.batch_size > 1 else bool(self.diverged[0]),
            "messages": self.messages,
            "units": {"ride_index": "m/s^2", "vdv": "m/s^1.75", "travel": "m", "force": "N",
                      "floor_wrms": "m/s^2 (vertical, fore-aft), rad/s^2 (seat_pitch)", "seat_value_pct": "%"},
            **self.config,
        }


RECORD_LIMIT_BYTES = 2 * 1024 ** 3


def simulate(road: str | RoadProfile | Sequence = "C", speed_kmh=60.0, duration_s: float = 50.0,
             seat: str = "rigid", human: str = "nonlinear", coupling: str = "full", seed=0,
             params: Mapping[str, Any] | None = None, *, dt_s: float = 1e-3,
             window_s: tuple[float, float] | None | str = comfort.DEFAULT_WINDOW, combine: str = "rss",
             record: bool | None = None, record_every: int = 1, rig: FloorMotion | None = None,
             human_params: HumanParams | None = None, seat_params: SeatParams | None = None,
             vehicle_params: VehicleParams | None = None, seat_damping=None,
             actuator_force=None, vehicle: str | VehicleParams | None = None,
             ride_components: str = "paper") -> SimResult:
    """Simulate the coupled vehicle-seat-occupant model and return its ride comfort.

    Parameters
    ----------
    road : ISO 8608 class ``"A"``..``"H"``, ``"flat"``, a :class:`~ridegym.road.RoadProfile`,
        or a list of these (one per batch member).
    speed_kmh : constant forward speed, km/h (scalar or (B,)).
    duration_s : simulated time, s (>= the end of ``window_s``).
    seat : ``"rigid"``, ``"passive"``, ``"active"`` or ``"semiactive"``.
    human : ``"nonlinear"`` or ``"linear"`` (Taylor expansion about the posture).
    coupling : ``"full"`` (occupant forces act back on the body) or ``"partial"``.
    seed : road seed (int), or a sequence of B seeds for B roads.
    params : parameter name -> value or (B,) array; human fields bare (``k1``, ``kT1``,
        SI units), seat and vehicle fields as ``"seat.damping"``, ``"vehicle.body_mass"``.
    dt_s : RK4 step and output interval, s (default 1 ms = 1 kHz).
    window_s : analysis window (start, end), s; None: the whole run; ``"auto"`` (the default): from 5 s (or a
        tenth of the run, if less) to the run's end (:func:`ridegym.comfort.default_window`).
    combine : ``"rss"`` (BS 6841) or ``"sum"`` (seed paper) for the overall value.
    record : keep time histories (default: only for a batch of one).
    rig : a :class:`~ridegym.rig.FloorMotion`: drive the seat directly, no vehicle.
    vehicle : a preset name (``"sedan"``, the default; ``"suv"``, ``"tractor"``, ``"textbook"``:
        :data:`ridegym.vehicle.PRESETS`) or a :class:`~ridegym.vehicle.VehicleParams`
        (``vehicle_params=`` is the older spelling of the same).
    ride_components : ``"paper"`` (the seed's five components) or ``"paper+seat_pitch"`` (adds
        BS 6841's seat pitch axis, the floor's pitch; :data:`ridegym.comfort.RIDE_COMPONENTS`).
    seat_damping : semi-active damping command (N s/m), held; actuator_force : active
        seat force command (N): a number or (B,) held for the whole run, or a time series
        (B, K), or (K,) for a batch of one, sample k held over [k T / K, (k + 1) T / K) of the run's
        T = ``duration_s`` (T / K a whole number of ``dt_s``): a force history to replay (a
        controller's, or a bound's).

    Returns
    -------
    SimResult, with ``ride_index`` of shape (B,).
    """
    comfort.check_combine(combine)
    record_every = integer("record_every", record_every, 1)
    for name, v, kind in (("seat_damping", seat_damping, "semiactive"), ("actuator_force", actuator_force, "active")):
        if v is not None and seat != kind:  # a command drives only the seat that has its actuator
            raise ValueError(f"{name} commands a {kind} seat; seat={seat!r} has no "
                             f"{'controllable damper' if kind == 'semiactive' else 'actuator'} (use seat={kind!r}, or "
                             f"seat_params=SeatParams(damping=...) for a passive seat's fixed damper)")
    for name, v in (("seat_damping", seat_damping), ("actuator_force", actuator_force)):
        if v is not None and not np.all(np.isfinite(np.asarray(v, float))):
            raise ValueError(f"{name} must be finite, got {np.asarray(v, float).ravel()[:5]}...")
    sim = Simulator.build(road, speed_kmh, duration_s, seat, human, coupling, seed, params,
                          dt_s=dt_s, window_s=window_s, combine=combine, rig=rig,
                          human_params=human_params, seat_params=seat_params,
                          vehicle_params=vehicle_params, vehicle=vehicle, ride_components=ride_components)
    B, N = sim.B, sim.n_steps
    if record is None:
        record = B == 1
    rec = None
    if record:
        m = (N + record_every - 1) // record_every
        nbytes = B * kernel.NREC * m * 8
        if nbytes > RECORD_LIMIT_BYTES:
            raise ValueError(f"recording {B} members x {m} samples needs {nbytes / 2**30:.1f} GiB; "
                             f"pass record=False (ride values are accumulated anyway) or record_every")
        rec = np.full((B, kernel.NREC, m), np.nan)
    series = _force_series(actuator_force, B, N)
    if series is None:
        sim.step(N, force=actuator_force, damping=seat_damping, record=rec, rec_every=record_every)
    else:
        per = N // series.shape[1]
        for k in range(series.shape[1]):
            sim.step(per, force=np.ascontiguousarray(series[:, k]), damping=seat_damping, record=rec,
                     rec_every=record_every, record_from=0)
    messages = sim.failure_messages()
    w0, w1 = sim.window
    config = {
        "road": sim.roads.names if sim.roads is not None else None,
        "rig": rig.name if rig is not None else None,
        "speed_kmh": [float(s * 3.6) for s in sim.speed] if B > 1 else float(sim.speed[0] * 3.6),
        "duration_s": float(duration_s), "seat": seat, "human": human, "coupling": coupling,
        "dt_s": dt_s, "window_s": [w0 * dt_s, float(duration_s) if w1 is None else w1 * dt_s], "combine": combine,
        "ride_components": ride_components,
        "vehicle": (_vehicle_name(sim.vehicle_params[0]) if all(v == sim.vehicle_params[0] for v in sim.vehicle_params)
                    else "custom"),
    }
    res = SimResult(ride=sim.ride(), **sim.statistics(),  # type: ignore[arg-type]  # the statistics' fields
                    diverged=sim.diverged.copy(), messages=messages, config=config)
    if rec is not None:
        res.t = dt_s * record_every * np.arange(rec.shape[2])
        for name, (i0, k) in CHANNELS.items():
            res.channels[name] = rec[:, i0:i0 + k] if k > 1 else rec[:, i0]
    return res
