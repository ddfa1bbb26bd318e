"""The members of a simulation batch: parameter names and overrides, roads, speeds, step sizes.

What :meth:`ridegym.simulator.Simulator.build` assembles a batch from: the override rule of ``params`` (a
human scaled to ``body_mass`` / ``stature`` first, then its fields set: :func:`member_human`), the road of each
member (:class:`Roads`), the speeds, the analysis window in steps, and the step-size rule
(:func:`member_substeps`).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from . import comfort, kernel
from . import human as human_mod
from . import road as road_mod
from . import vehicle as vehicle_mod
from .checks import integer, number, numeric_array
from .human import HumanParams
from .plant import integration_rate, pack_member, stiffness_culprit
from .rig import FloorMotion
from .road import RoadProfile
from .seat import SeatParams
from .vehicle import VehicleParams

HUMAN_MODELS = ("nonlinear", "linear")
RK4_STABLE_HL = 2.5  # |lambda| h of the explicit part kept below this (RK4's real-axis limit is 2.785)
MAX_SUBSTEPS = 256
"""The most steps per output step a member may take (a power of two). A member whose fastest mode left to the
explicit stages (:func:`ridegym.plant.integration_rate`) needs more (|lambda| dt > 640 at dt = 1 ms, e.g. a
thigh damper c1 of 1e7 N s/m, a seat spring of 1e14 N/m) is refused with an error naming the parameter: it
would take minutes per simulated second. A fast real mode (an actuator lag of 1 ns) is an exponential mode
and costs nothing."""

HUMAN_OVERRIDES: frozenset[str] = frozenset({f.name for f in fields(HumanParams)} | {"body_mass", "stature"})
"""The names a human override takes (``params``, the environments' reset option ``human``,
:func:`member_human`): HumanParams' fields and the occupant's size, ``body_mass`` (kg) and ``stature`` (m), which
scale the human (:func:`ridegym.human.scaled`) before its other fields are set."""
_SEAT_FIELDS = {f.name for f in fields(SeatParams)}
_VEHICLE_FIELDS = {f.name for f in fields(VehicleParams) if not isinstance(f.default, bool)}  # rigid_axles: a preset's


def parameter_names() -> list[str]:
    """Names accepted in ``params``: human fields bare (``k1``; ``body_mass`` kg and ``stature`` m scale the
    whole human, :func:`ridegym.human.scaled`), ``seat.<field>``, ``vehicle.<field>``."""
    return (sorted(HUMAN_OVERRIDES) + [f"seat.{n}" for n in sorted(_SEAT_FIELDS)]
            + [f"vehicle.{n}" for n in sorted(_VEHICLE_FIELDS)])


def nominal_value(name: str, vehicle: str | VehicleParams | None = None) -> float:
    """Default value (SI) of a parameter named as in ``params``: ``k1``, ``seat.damping``, ``vehicle.k_front``
    (of ``vehicle``: a preset name or VehicleParams; default the sedan)."""
    if name.startswith("seat.") and name[5:] in _SEAT_FIELDS:
        return float(getattr(SeatParams(), name[5:]))
    if name.startswith("vehicle.") and name[8:] in _VEHICLE_FIELDS:
        return float(getattr(vehicle_mod.as_vehicle(vehicle), name[8:]))
    key = name[6:] if name.startswith("human.") else name
    if key not in HUMAN_OVERRIDES:
        raise ValueError(f"unknown parameter {name!r}; valid: {', '.join(parameter_names())}")
    h = HumanParams()
    if key in ("body_mass", "stature"):
        return float(getattr(human_mod, key)(h))
    if key == "backrest_angle" and h.backrest_angle is None:  # None: the backrest follows the trunk
        return float(h.theta2_ref)
    return float(getattr(h, key))


def split_params(params: Mapping[str, Any] | None) -> tuple[dict, dict, dict, int]:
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
        if key in HUMAN_OVERRIDES:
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


def build_roads(road: str | RoadProfile | Sequence[str | RoadProfile], seed: int | Sequence[int] | np.ndarray | None,
                B: int, length_needed: float, wheelbase: float) -> Roads:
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


def speeds_of(speed_kmh: ArrayLike) -> np.ndarray:
    """Speeds (km/h) as a 1-D array in (0, MAX_SPEED_KMH]; warns above 250 km/h."""
    speeds = np.atleast_1d(numeric_array("speed_kmh", speed_kmh, finite=False))
    if speeds.ndim != 1 or speeds.size == 0 or not np.all(np.isfinite(speeds)) or np.any(speeds <= 0) \
            or np.any(speeds > MAX_SPEED_KMH):
        raise ValueError(f"speed_kmh={speed_kmh!r} must be in (0, {MAX_SPEED_KMH:g}] km/h")
    if np.any(speeds > 250.0):
        warnings.warn(f"speed_kmh up to {speeds.max():g} km/h is beyond the documented range (0, 250] km/h",
                      stacklevel=3)
    return speeds


def batch_size_of(B: int, speeds: np.ndarray, road: str | RoadProfile | Sequence[str | RoadProfile],
                  seed: int | Sequence[int] | np.ndarray | None, batch_size: int | None) -> int:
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


def pack_members(B: int, split: tuple, h0: HumanParams, s0: SeatParams, v0: VehicleParams, seat: str,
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


def window_steps(window_s: tuple[float, float | None] | None | str, duration_s: float,
                 dt_s: float) -> tuple[int, int]:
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


def floor_motion(rig: FloorMotion, dt_s: float, substeps: int, nsteps: int) -> np.ndarray:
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


__all__ = ["HUMAN_OVERRIDES", "HUMAN_MODELS", "RK4_STABLE_HL", "MAX_SUBSTEPS", "parameter_names", "nominal_value",
           "split_params", "Roads", "MAX_ROAD_POINTS", "USER_ROAD_SHIFT_WARN_M", "build_roads",
           "MAX_SPEED_KMH", "MAX_DURATION_S", "speeds_of", "batch_size_of", "Members", "pack_members",
           "member_human", "substeps_for", "member_substeps", "window_steps", "floor_motion"]
