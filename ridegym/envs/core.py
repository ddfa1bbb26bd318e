"""The batched seat-control core shared by the single and the vector environments.

One :class:`SeatControlCore` holds N coupled models in one
:class:`ridegym.simulation.Simulator` and steps them together: the single
environment is a core of one, the Gymnasium vector environment and the
stable-baselines3 VecEnv are cores of N. Everything random comes from one
``numpy.random.Generator`` per member, so member i of a vector environment
seeded s + i follows the same trajectory as a single environment seeded s + i.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import fields
from typing import Any

import numpy as np
from numba import njit
from numpy.typing import ArrayLike

from .. import comfort, kernel
from .. import human as human_mod
from .. import road as road_mod
from ..checks import integer, number
from ..human import STIFFNESS_DAMPING, HumanParams
from ..seat import SeatParams
from ..simulation import MAX_SPEED_KMH, Simulator, member_human
from ..vehicle import VehicleParams
from .conditions import (
    PREVIEW_MAX_S,
    SENSOR_NOISE_STD,
    CoreConfig,
    DomainRandomization,
    PreviewSensor,
    as_randomization,
    check_reset_options,
)

_ACC_BOUND = 100.0  # m/s^2 (about 10 g): observations are clipped to the space
_RATE_BOUND = 5.0  # m/s

ROAD_MEMORY_LIMIT_BYTES = 2 * 1024 ** 3
"""The most memory the roads of one batch of environments may take (one row of heights per member, for its
whole episode); a larger batch is refused when it is made, with the estimate."""

class SeatControlCore:
    """N seat-control models stepped together at the control rate.

    What controllers, rollouts and training may use (the rest is the environments' own):

    ======================================  ===================================================================
    ``cfg``, ``n``, ``rand``, ``nominal``   the :class:`CoreConfig`, the member count, the domain randomisation,
                                            the nominal human
    ``fmax``, ``stroke``, ``c_min``,        each member's seat hardware: actuator force limit (N), stroke (m),
    ``c_max``, ``wheelbase``                damper range (N s/m); the vehicle's wheelbase (m)
    ``speed_ms``                            each member's speed this episode (m/s)
    ``human_values``, ``occupant_mass_kg``  each member's human stiffness/damping values and the body mass (kg) its
                                            seat reads (the occupant's own unless the reset option ``weighed_kg``)
    ``substeps_per_action``, ``max_steps``  physics steps per control step, control steps per episode
    ``seat_params(b)``, ``human_params(b)``, member ``b``'s :class:`ridegym.seat.SeatParams`, human and vehicle
    ``vehicle_params(b)``                   (the model-based seats' plant)
    ``seed_noise(seeds)``                   reseed the members' sensor-noise generators
    ``restart_window()``, ``ride()``,       the simulator's comfort accumulators: restart the window here, the
    ``statistics()``, ``diverged``          ride values, the seat statistics and the diverged members since
    ``step``, ``observations``,             the control step, the observations (``extra_obs_size`` entries between
    ``reset_member``, ``preview_reading``,  the previous action and the full state), a member's reset, the preview
    ``episode_options``, ``extra_obs_size`` sensor's reading, the reset options that replay each member's episode
    ======================================  ===================================================================

    The configuration ``cfg`` is read where it is used: the reward's weights on every step.
    """

    def __init__(self, n: int, config: CoreConfig):
        config.validate()
        self.cfg = config
        self.n = integer("num_envs", n, 1)
        self.rand = as_randomization(config.randomize, config.road, config.speed_kmh)
        self.nominal = config.human_params or HumanParams()
        sim_seat = {"active": "active", "semiactive": "semiactive", "passive": "passive",
                    "rigid": "rigid"}[config.seat]
        vmax = max(self.rand.speed_kmh[1], config.speed_kmh) / 3.6
        self.sim = Simulator.build(road="flat", speed_kmh=config.speed_kmh, duration_s=config.duration_s,
                                   seat=sim_seat, human=config.human, coupling=config.coupling,
                                   dt_s=config.dt_s, combine=config.combine, human_params=self.nominal,
                                   seat_params=config.seat_params, vehicle_params=config.vehicle_params,
                                   vehicle=config.vehicle, batch_size=self.n, open_ended=True)
        self.wheelbase = self.sim.vehicle_params[0].wheelbase
        self.preview = np.asarray(config.preview_m, float)
        self.preview_times = np.asarray(config.preview_s, float)  # (k,) s ahead of the front wheel
        self.preview_sensor = config.preview_sensor or PreviewSensor()
        # extra observation entries: preview_s's heights, the rear wheel's road and the speed; the occupant's mass
        self._n_timed = self.preview_times.size + 2 if self.preview_times.size else 0
        # observation entries between the previous action and the full state
        self.extra_obs_size = self.preview.size + self._n_timed + int(bool(config.observe_mass))
        self._allocate_roads(vmax)
        self.substeps_per_action = int(round(1.0 / (config.control_hz * config.dt_s)))
        self.max_steps = int(round(config.duration_s * config.control_hz))
        self.rngs = [np.random.default_rng() for _ in range(self.n)]
        self.steps = np.zeros(self.n, np.int64)
        self.reset_count = 0
        self.prev_action = np.zeros(self.n)
        self.force = np.zeros(self.n)
        self.damping = self.sim.c_nominal.copy()
        self.human_values = {k: np.array([getattr(self.nominal, k)] * self.n) for k in STIFFNESS_DAMPING}
        self.road_class = np.array([config.road] * self.n, dtype=object)
        self._human_floats = [{k: float(getattr(self.nominal, k)) for k in STIFFNESS_DAMPING}] * self.n
        self._human_stamp, self._human_copy = -1, {}  # type: tuple[int, dict[str, np.ndarray]]
        # reset options that replay each member's current episode (same human, road, speed, seat)
        self.episode_options: list[dict[str, Any]] = [{} for _ in range(self.n)]
        self.last_sensors = np.zeros((self.n, 6))  # the readings of the last sensors() call (see there)
        self._sensed = (-1, -1)  # (batch step, reset count) at which step() left last_sensors fresh
        self.fmax = np.array([s.force_max for s in self.sim.seat_params])
        self.stroke = np.array([s.stroke for s in self.sim.seat_params])
        self.c_min, self.c_max = self.sim.c_min, self.sim.c_max  # the simulator's, updated by a seat reset
        self._before = np.zeros_like(self.sim.ACC)
        self._lo: np.ndarray | None = None
        self._hi: np.ndarray | None = None
        self._terms = np.zeros((self.n, 13))  # columns: see _step_terms
        self._terminated, self._truncated = np.zeros(self.n, bool), np.zeros(self.n, bool)
        self._ride = np.zeros(self.n)  # each member's ride index so far, after the last step (_step_terms)
        self._episode = (self.steps, self._terminated, self._truncated, self._ride)  # what _step_terms updates
        self._action_kind = {"active": 0, "semiactive": 1}.get(config.seat, 2)
        T = self._terms
        self._term_views = {"reward": T[:, 0], "comfort_term": T[:, 1], "endstop_penalty": T[:, 2],
                            "force_penalty": T[:, 3], "power_penalty": T[:, 4], "power": T[:, 5],
                            "contact_fraction": T[:, 6], "weighted_rms": T[:, 7:12], "table": T}
        self._zeros = np.zeros((self.n, 13))
        self._speed_kmh = np.full(self.n, float(config.speed_kmh))
        # each member's occupant body mass (kg), as a seat's weight adjustment knows it (controllers may use it)
        self.occupant_mass_kg = np.full(self.n, human_mod.body_mass(self.nominal))
        self.noise_level = np.full(self.n, float(config.sensor_noise))  # each member's sensor noise (reset option)
        self._live_step_views, self._zero_step_views = _step_views(self._terms), _step_views(self._zeros)
        self._info_keys = ("ride_index", "travel", "actuator_force", "damping", "human", "road", "speed_kmh",
                           "diverged", *_step_views(self._zeros))
        self.obs_dim = 5 + self.extra_obs_size + (kernel.NY + kernel.NCOMP * self.sim.sos.shape[1] * 2
                                                if config.obs == "full" else 0)
        self._bounds_cache()
        # live views of the per-member state the info reports (the buffers are updated in place)
        self._state_views: dict[str, Any] = {"travel": self.last_sensors[:, 2], "actuator_force": self.sim.Y[:, 20],
                             "damping": self.damping, "human": self.human_values, "road": self.road_class,
                             "speed_kmh": self._speed_kmh}

    def _allocate_roads(self, vmax: float) -> None:
        """One row of road heights per member, long enough for an episode at ``vmax`` (m/s); refused over
        :data:`ROAD_MEMORY_LIMIT_BYTES`."""
        self.road_dx = 0.02
        self.road_len = int(math.ceil(self.road_length(vmax) / self.road_dx)) + 1
        need = 8.0 * self.n * self.road_len
        if need > ROAD_MEMORY_LIMIT_BYTES:
            raise ValueError(f"{self.n} environments of {self.cfg.duration_s:g} s at up to {vmax * 3.6:g} km/h need "
                             f"{need / 2**30:.1f} GiB of road ({self.road_len} heights each at {self.road_dx} m); the "
                             f"limit is {ROAD_MEMORY_LIMIT_BYTES / 2**30:g} GiB: shorter episodes or fewer environments")
        self.sim.allocate_roads(self.road_len, self.road_dx)

    # ------------------------------------------------ for controllers and rollouts
    def seat_params(self, b: int = 0) -> SeatParams:
        """Member ``b``'s seat hardware."""
        return self.sim.seat_params[b]

    def human_params(self, b: int = 0) -> HumanParams:
        """Member ``b``'s human this episode (a model-based controller's privileged knowledge of the plant)."""
        return self.sim.human_params[b]

    def vehicle_params(self, b: int = 0) -> VehicleParams:
        """Member ``b``'s vehicle."""
        return self.sim.vehicle_params[b]

    @property
    def speed_ms(self) -> np.ndarray:
        """(n,) each member's speed this episode, m/s (a live view: read it, do not write it)."""
        return self.sim.speed

    def seed_noise(self, seeds: Sequence[Any]) -> None:
        """Reseed the members' sensor-noise generators: member i draws from ``numpy.random.default_rng(seeds[i])``
        (an int, a sequence of ints or a SeedSequence), e.g. a training twin whose noise must not repeat the
        environment's."""
        if len(seeds) != self.n:
            raise ValueError(f"seed_noise needs one seed per member ({self.n}), got {len(seeds)}")
        self.rngs = [np.random.default_rng(s) for s in seeds]

    def restart_window(self) -> None:
        """Start the comfort accumulators' window at the current step (every member)."""
        self.sim.restart_window()

    def ride(self) -> comfort.RideValues:
        """The members' ride values over the window so far."""
        return self.sim.ride()

    def statistics(self) -> dict[str, np.ndarray]:
        """The members' seat statistics (travel, end-stop contacts, force, power) over the window so far."""
        return self.sim.statistics()

    @property
    def diverged(self) -> np.ndarray:
        """(n,) bool: the members whose integration diverged or left the physical envelope."""
        return self.sim.diverged

    # ---------------------------------------------------------- spaces
    def _bounds_cache(self) -> None:
        lo, hi = self.observation_bounds()
        self._lo, self._hi = lo.astype(np.float64), hi.astype(np.float64)

    def observation_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        stroke = max(s.stroke for s in self.sim.seat_params)
        hi = [_ACC_BOUND, _ACC_BOUND, 3 * stroke, _RATE_BOUND, 1.0] + [0.5] * self.preview.size
        if self._n_timed:  # heights relative to the road under the front wheel, the rear wheel's, the speed
            hi += [0.5] * (self.preview_times.size + 1) + [MAX_SPEED_KMH / 3.6]
        if self.cfg.observe_mass:
            hi += [300.0]
        if self.cfg.obs == "full":
            hi += [np.inf] * (self.obs_dim - len(hi))
        bound = np.array(hi, dtype=np.float32)
        return -bound, bound

    def road_length(self, speed_ms: float) -> float:
        """Road (m) an episode at ``speed_ms`` drives over, with the wheelbase, the preview and 5 m to spare:
        ``ridegym.simulate``'s rule, so that a class and seed is the same road in both."""
        ahead = max(float(self.preview.max()) if self.preview.size else 0.0,
                    float(self.preview_times.max()) * speed_ms if self.preview_times.size else 0.0)
        return speed_ms * self.cfg.duration_s + self.wheelbase + ahead + 5

    # ------------------------------------------------------------ reset
    def reset_member(self, b: int, options: Mapping[str, Any] | None = None) -> None:
        options = check_reset_options(options)
        rng = self.rngs[b]
        if "human" in options:
            hp = member_human(self.nominal, options["human"])
        else:
            hp = self.rand.draw_human(rng, self.nominal)
        road = options.get("road") or self.rand.draw_road(rng)
        road_mod.check_class(road, "reset option road")
        speed = float(options.get("speed_kmh", self.rand.draw_speed(rng)))
        if not (math.isfinite(speed) and 0 < speed <= max(self.rand.speed_kmh[1], self.cfg.speed_kmh)):
            raise ValueError(f"reset option speed_kmh={speed!r} must be in (0, "
                             f"{max(self.rand.speed_kmh[1], self.cfg.speed_kmh)}] km/h (the road was sized for it)")
        seed = options.get("road_seed")
        if seed is None:
            seed = int(rng.integers(2 ** 31))
        gd = options.get("road_gd")
        if gd is not None:
            if str(road).lower() == "flat":
                raise ValueError("reset option road_gd needs a random road class, not 'flat'")
            gd = number("reset option road_gd", gd, 1e-9, 1.0, low_open=True,
                        unit="m^3 (ISO 8608 Gd(n0) at n0 = 0.1 cycle/m)")
        # the plant's seat and the mass the seat's weight adjustment reads (default: the occupant's own)
        seat, weighed = self.rand.draw_plant(rng, self.cfg.seat_params, human_mod.body_mass(self.nominal), options)
        self.sim.set_member(b, human_params=hp, speed_kmh=speed, seat_params=seat or self.sim.seat_params[b])
        self.occupant_mass_kg[b] = human_mod.body_mass(hp) if weighed is None else weighed
        self.noise_level[b] = options.get("sensor_noise", self.cfg.sensor_noise)
        if str(road).lower() == "flat":
            z = np.zeros(self.road_len)
        else:
            # the member's own length (its speed's): a road of that class and seed is then the one
            # ridegym.simulate drives at that speed, whatever the other members' speeds (the synthesis
            # period, and so the realisation, depends on the length)
            own = self.road_length(speed / 3.6)
            z = road_mod.iso8608(road, min(own, (self.road_len - 1) * self.road_dx), self.road_dx, seed=seed,
                                 gd0=gd)[1]
            z = road_mod.fade_in(z, self.road_dx, self.wheelbase)
        self.sim.set_road(b, z)
        self.sim.reset([b])
        self.reset_count += 1
        self.steps[b] = 0
        self.prev_action[b] = 0.0
        self.force[b] = 0.0
        self.damping[b] = self.sim.c_nominal[b]
        self.road_class[b] = str(road)
        self._speed_kmh[b] = speed
        for k in STIFFNESS_DAMPING:
            self.human_values[k][b] = getattr(hp, k)
        self._human_floats[b] = {k: float(getattr(hp, k)) for k in STIFFNESS_DAMPING}
        self.fmax[b] = self.sim.seat_params[b].force_max
        self.stroke[b] = self.sim.seat_params[b].stroke
        self.episode_options[b] = {"human": {f.name: float(getattr(hp, f.name)) for f in fields(hp)
                                             if isinstance(getattr(hp, f.name), (int, float))},
                                   "road": str(road), "road_seed": int(seed), "speed_kmh": speed,
                                   "road_gd": gd, "weighed_kg": float(self.occupant_mass_kg[b]),
                                   "sensor_noise": float(self.noise_level[b]),
                                   "seat": self.sim.seat_params[b]}

    # ------------------------------------------------------------- step
    def check_action(self, action: ArrayLike) -> np.ndarray:
        """The action as (N,) floats; ValueError unless it holds one number per environment."""
        try:
            act = np.asarray(action, float)
        except (TypeError, ValueError):
            raise ValueError(f"action={action!r} must be numbers in [-1, 1]") from None
        if act.size != self.n:
            raise ValueError(f"action of shape {act.shape}: give one value in [-1, 1] per environment "
                             f"({self.n}: shape ({self.n},) or ({self.n}, 1))")
        return act.reshape(self.n)

    def apply_action(self, action: np.ndarray) -> None:
        """Clip the action to [-1, 1] into ``prev_action`` and turn it into the seat's command: the actuator force
        (``force``, N) of an active seat, the damping (``damping``, N s/m) of a semi-active one."""
        _apply_action(self.check_action(action), self.prev_action, self._action_kind, self.fmax, self.force,
                      self.sim.c_min, self.sim.c_max, self.damping)

    def step(self, action: np.ndarray, record: np.ndarray | None = None) -> dict[str, np.ndarray]:
        """Advance one control step; returns reward terms and per-member diagnostics ((N,) arrays;
        ``table``: all of them as one (N, 13) array, columns as in ``_step_terms``).

        ``record``: an optional (N, NREC, substeps) array that receives the physics
        samples of the step (see ``ridegym.simulation.CHANNELS``).
        """
        self.apply_action(action)
        A = self.sim.ACC
        np.copyto(self._before, A)
        self.sim.step(self.substeps_per_action, force=self.force,
                      damping=self.damping if self.cfg.seat == "semiactive" else None, record=record,
                      observe_into=self.last_sensors)  # the sensors at the step's end, from the same kernel call
        self._sensed = (self.sim.n, self.reset_count)
        cfg = self.cfg
        terminated, truncated = self._terminated, self._truncated
        weights = (float(cfg.endstop_penalty), float(cfg.force_penalty), float(cfg.power_penalty),
                   float(cfg.divergence_penalty))
        _step_terms(self._before, A, self.sim.status, (comfort.FACTORS, cfg.combine == "sum", ACC_LAYOUT),
                    float(self.substeps_per_action), self.fmax, weights, self._terms, self._episode, self.max_steps)
        T = self._terms
        if cfg.travel_penalty > 0:  # a smooth warning before the end-stops, from the travel at the step's end
            sens = self.sensors()
            excess = np.maximum(np.abs(sens[:, 2]) / self.stroke - cfg.travel_margin, 0.0) / (1 - cfg.travel_margin)
            pt = cfg.travel_penalty * excess ** 2
            T[:, 0] -= np.where(self.sim.status != 0, 0.0, pt)
            T[:, 2] += pt
        if cfg.terminate_on_endstop:  # training aid: an end-stop contact ends the episode
            hit = (T[:, 6] > 0) & ~terminated
            if hit.any():
                T[hit, 0] -= cfg.endstop_terminal_penalty
                terminated |= hit
                truncated &= ~hit
        out = dict(self._term_views)  # views of the live table and flags (the next step overwrites them)
        out["terminated"] = terminated.copy()
        out["truncated"] = truncated.copy()
        return out

    def running_ride_index(self) -> np.ndarray:
        """(N,) ride index (m/s^2) of each member's episode so far (its accumulators since its reset)."""
        out = np.empty(self.n)
        _running_ride(self.sim.ACC, (comfort.FACTORS, self.cfg.combine == "sum", ACC_LAYOUT), out)
        return out

    # ------------------------------------------------------ observation
    def sensors(self) -> np.ndarray:
        """(N, 6): seat acc, floor acc, travel, travel rate, seat velocity, floor velocity (SI), noise-free.

        Also kept in ``last_sensors`` until the next call. Right after :meth:`step` they are the ones that step's
        kernel call read at its end (the same numbers as a new reading: the state, the damping and the actuator's
        force have not changed since)."""
        if self._sensed == (self.sim.n, self.reset_count):
            return self.last_sensors
        return self.sim.observe(self.force, self.damping, self.last_sensors)

    def observations(self) -> np.ndarray:
        sens = self.sensors()
        if self.cfg.obs == "sensors" and not self.extra_obs_size and not self.noise_level.any():
            return _sensor_observation(sens, self.prev_action, self._lo, self._hi)
        obs = np.empty((self.n, self.obs_dim), dtype=np.float64)
        obs[:, :4] = sens[:, :4]
        for b in np.flatnonzero(self.noise_level):  # each member's sensors (the controllers assume cfg.sensor_noise)
            obs[b, :4] += self.noise_level[b] * SENSOR_NOISE_STD * self.rngs[b].standard_normal(4)
        obs[:, 4] = self.prev_action
        k = 5
        if self.preview.size:
            obs[:, k:k + self.preview.size] = self.sim.road_ahead(self.preview)
            k += self.preview.size
        if self._n_timed:
            m = self.preview_times.size
            v = self.sim.speed
            d = np.empty((self.n, m + 1))
            d[:, :m] = v[:, None] * self.preview_times[None, :]
            d[:, m] = -self.wheelbase  # the rear wheel's road: the front wheel's past
            z = self.preview_reading(d)
            obs[:, k:k + m + 1] = z - self.sim.road_ahead(np.zeros(1))  # relative to the road under the front wheel
            obs[:, k + m + 1] = v
            k += m + 2
        if self.cfg.observe_mass:
            obs[:, k] = self.occupant_mass_kg
            k += 1
        if self.cfg.obs == "full":
            obs[:, k:k + kernel.NY] = self.sim.Y
            obs[:, k + kernel.NY:] = self.sim.FZ[:, :kernel.NCOMP].reshape(self.n, -1)
        return _finite_clip(obs, self._lo, self._hi)

    def preview_reading(self, distances_m: np.ndarray, rows: np.ndarray | None = None) -> np.ndarray:
        """(N, k) road heights (m) at ``distances_m`` ((N, k) or (k,)) ahead of each member's front wheel, as the
        preview sensor (``preview_sensor``, :class:`PreviewSensor`) reads them: beyond its reach (``range_m``
        less what the vehicle covered in ``latency_s``) the farthest height it sees, plus its noise (each
        member's Generator). A distance <= 0 (behind the front wheel, e.g. the rear wheel's road) was read
        when it lay ahead, with the same noise. ``rows``: only these members (then N = len(rows); the others'
        Generators are not drawn from)."""
        sen = self.preview_sensor
        sel = np.arange(self.n) if rows is None else np.asarray(rows, int)
        d = distances_m[0] if np.ndim(distances_m) == 2 and np.shape(distances_m)[0] == 1 else distances_m  # (1, k)
        if math.isfinite(sen.range_m) or sen.latency_s > 0:
            d = np.broadcast_to(np.asarray(d, float), (sel.size, np.shape(d)[-1]))
            reach = np.maximum(sen.range_m - self.sim.speed[sel] * sen.latency_s, 0.0)
            d = np.minimum(d, reach[:, None])
        z = self.sim.road_ahead(d, None if rows is None else sel)
        if sen.noise_m > 0:
            for i, b in enumerate(sel):
                z[i] += sen.noise_m * self.rngs[b].standard_normal(z.shape[1])
        return z

    def info_batch(self, terms: dict | None = None) -> dict[str, Any]:
        """The info of every member as arrays (N,) (nested dicts of arrays for ``human``,
        ``weighted_acc`` and ``penalties``); ``terms``: the last :meth:`step`'s, None after a reset.

        The keys, always present (after a reset the step's terms are 0):
        ``ride_index`` (episode so far, m/s^2), ``travel`` (m), ``actuator_force`` (N),
        ``damping`` (N s/m), ``human`` (the 12 stiffness and damping values), ``road``
        (class), ``speed_kmh``, ``diverged``; from the step: ``weighted_acc`` (per component,
        r.m.s. over the step, no factor), ``power`` (W), ``reward_comfort`` (the comfort part of
        the reward), ``penalties`` (``endstop``, ``force``, ``power``), ``endstop_contact``
        (fraction of the step in contact). The single and the vector environments return these.
        """
        if self._human_stamp != self.reset_count:  # the humans change only at resets: copied then
            self._human_copy = {k: v.copy() for k, v in self.human_values.items()}
            self._human_stamp = self.reset_count
        T = (self._zeros if terms is None else terms["table"]).copy()  # one copy of all the step's terms
        out = {k: v.copy() for k, v in self._info_views(None).items() if not isinstance(v, dict)}
        out.update(_step_views(T), human=self._human_copy)
        return {k: out[k] for k in self._info_keys}

    def info(self, b: int, terms: dict | None = None) -> dict[str, Any]:
        """The info dict of member ``b`` (plain Python values; the keys of :meth:`info_batch`, in its order)."""
        fresh = terms is not None and terms["table"] is self._terms  # the last step's: its ride index is kept
        out: dict[str, Any] = {"ride_index": (self._ride if fresh else self.running_ride_index()).item(b)}
        for k, v in self._state_views.items():
            out[k] = dict(self._human_floats[b]) if k == "human" else v.item(b)  # floats since the member's reset
        out["diverged"] = self.sim.status.item(b) != kernel.STATUS_OK
        out.update(_step_values((self._zeros if terms is None else terms["table"])[b].tolist()))
        return out

    def _info_views(self, terms: dict | None) -> dict[str, Any]:
        """The one definition of the info keys: arrays (N,), views of the live buffers where possible."""
        if terms is None:
            step = self._zero_step_views
        elif terms["table"] is self._terms:  # the last step's terms: views of the live table
            step = self._live_step_views
        else:
            step = _step_views(terms["table"])
        return {"ride_index": self.running_ride_index(), **self._state_views, "diverged": self.sim.diverged, **step}


_STEP_INFO: dict[str, Any] = {"weighted_acc": {nm: 7 + i for i, nm in enumerate(comfort.COMPONENT_NAMES)}, "power": 5,
              "reward_comfort": 12, "penalties": {"endstop": 2, "force": 3, "power": 4}, "endstop_contact": 6}
"""The info entries of a step's terms (their columns of the table, as in :func:`_step_terms`): the one definition
that :func:`_step_views` (arrays) and :func:`_step_values` (one member's floats) follow."""


def _step_views(T: np.ndarray) -> dict[str, Any]:
    """The info entries of a step's terms table (N, 13), as views."""
    return {k: {n: T[:, j] for n, j in c.items()} if type(c) is dict else T[:, c] for k, c in _STEP_INFO.items()}


_STEP_PLAN: tuple[tuple[str, Any], ...] = tuple((k, tuple(c.items())) if type(c) is dict else (k, c) for k, c in _STEP_INFO.items())


def _step_values(row: list) -> dict[str, Any]:
    """The info entries of one member's row of a step's terms table (a list of 13 floats)."""
    out: dict[str, Any] = {}
    for k, c in _STEP_PLAN:
        out[k] = {n: row[j] for n, j in c} if type(c) is tuple else row[c]
    return out


@njit(cache=True)
def _sensor_observation(sens, prev_action, lo, hi):
    """The ``obs="sensors"`` observation (N, 5): seat and floor acceleration, travel, travel rate, the previous
    action; as :func:`_finite_clip` makes it (float32, clipped to the space, a non-finite row zeros)."""
    n = sens.shape[0]
    obs = np.empty((n, 5))
    for b in range(n):
        for j in range(4):
            obs[b, j] = sens[b, j]
        obs[b, 4] = prev_action[b]
    return _finite_clip(obs, lo, hi)


ACC_LAYOUT = (kernel.A_N, kernel.A_SUM2, kernel.A_CONTACT, kernel.A_F2, kernel.A_ABSPOWER, kernel.A_POWER)
"""The kernel's accumulator columns, an argument of the compiled functions below: numba's cache checks only
this file, so ``kernel`` constants read inside them would stay as compiled when a kernel moves them."""


@njit(cache=True)
def _running_ride(acc, rule, out):
    """Overall ride value of each member's accumulators (``comfort.overall_from_components``); ``rule`` =
    (factors, use_sum, :data:`ACC_LAYOUT`)."""
    for b in range(acc.shape[0]):
        out[b] = _member_ride(acc, b, rule)


@njit(cache=True)
def _member_ride(acc, b, rule):
    comp = np.empty(5)
    n = max(acc[b, rule[2][0]], 1.0)
    for j in range(5):
        comp[j] = rule[0][j] * math.sqrt(acc[b, rule[2][1] + j] / n)
    return comfort.overall_from_components(comp, rule[1])


@njit(cache=True)
def _apply_action(act, prev, kind, fmax, force, c_min, c_max, damping):
    """``prev`` <- the action clipped to [-1, 1] (NaN stays NaN, as numpy's clip); ``kind`` 0: ``force`` <- it times
    ``fmax`` (active seat), 1: ``damping`` <- its place in [c_min, c_max] (semi-active seat), 2: no command."""
    for b in range(act.shape[0]):
        a = act[b]
        if a < -1.0:
            a = -1.0
        elif a > 1.0:
            a = 1.0
        prev[b] = a
        if kind == 0:
            force[b] = a * fmax[b]
        elif kind == 1:
            damping[b] = c_min[b] + 0.5 * (a + 1.0) * (c_max[b] - c_min[b])


@njit(cache=True)
def _step_terms(before, after, status, rule, m, fmax, weights, out, episode, max_steps):
    """Reward and its terms for one control step from the accumulators' increments (``m`` physics steps), with
    the comfort ``rule`` (factors, use_sum, :data:`ACC_LAYOUT`) and the reward's ``weights`` (end-stop, force, power, divergence).
    ``episode`` = (steps, terminated, truncated, ride), updated per member: its step count + 1, its episode
    end: terminated (its run stopped, ``status``), truncated (its ``max_steps`` reached, not terminated); ride:
    its ride index so far (:func:`_running_ride`'s).

    out[:, 0] reward, 1 comfort term (the square of the overall ride value over the
    step, by ``comfort.overall_from_components``), 2-4 end-stop / force / power
    penalties, 5 mean power (W), 6 end-stop contact fraction, 7-11 weighted r.m.s.
    per component over the step (no factor), 12 the comfort part of the reward (-out[:, 1]).
    """
    factors, use_sum, (_, a_sum2, a_contact, a_f2, a_abspower, a_power) = rule
    w_es, w_f, w_p, w_div = weights
    steps, terminated, truncated, ride = episode
    comp = np.empty(5)
    for b in range(before.shape[0]):
        steps[b] += 1
        ride[b] = _member_ride(after, b, rule)
        terminated[b] = status[b] != 0
        truncated[b] = steps[b] >= max_steps and not terminated[b]
        for j in range(5):
            d2 = (after[b, a_sum2 + j] - before[b, a_sum2 + j]) / m
            out[b, 7 + j] = math.sqrt(d2) if d2 > 0 else 0.0
            comp[j] = factors[j] * out[b, 7 + j]
        overall = comfort.overall_from_components(comp, use_sum)
        c = overall * overall
        contact = (after[b, a_contact] - before[b, a_contact]) / m
        f2 = (after[b, a_f2] - before[b, a_f2]) / m
        absp = (after[b, a_abspower] - before[b, a_abspower]) / m
        fm = max(fmax[b], 1.0)
        pes = w_es * contact
        pf = w_f * f2 / (fm * fm)
        pp = w_p * absp / fm
        r = -(c + pes + pf + pp)
        if status[b] != 0 or not math.isfinite(r):
            r = -w_div
        out[b, 0] = r
        out[b, 1] = c
        out[b, 2] = pes
        out[b, 3] = pf
        out[b, 4] = pp
        out[b, 5] = (after[b, a_power] - before[b, a_power]) / m
        out[b, 6] = contact
        out[b, 12] = -c


@njit(cache=True)
def _finite_clip(obs, lo, hi):
    """Observations as float32, clipped to the space; a non-finite row becomes zeros."""
    n, k = obs.shape
    out = np.empty((n, k), dtype=np.float32)
    for b in range(n):
        ok = True
        for j in range(k):
            if not math.isfinite(obs[b, j]):
                ok = False
        for j in range(k):
            v = obs[b, j] if ok else 0.0
            out[b, j] = min(max(v, lo[j]), hi[j])
    return out


__all__ = ["PreviewSensor", "PREVIEW_MAX_S", "SENSOR_NOISE_STD", "DomainRandomization", "as_randomization",
           "CoreConfig", "ROAD_MEMORY_LIMIT_BYTES", "SeatControlCore"]
