"""``ridegym/ActiveSeat-v0``: a suspended seat with a force actuator on a car over a random road."""

from __future__ import annotations

from .base import SeatEnvBase


class ActiveSeatEnv(SeatEnvBase):
    """
    ## Description

    A large sedan drives at constant speed over an ISO 8608 random road. The
    driver, the nonlinear five-degree-of-freedom seated human of Bae & Kang
    (the reference paper's model), sits on a suspended seat: a 15 kg frame on a
    spring (2 Hz), a damper and +-40 mm end-stops, with a force actuator
    between floor and frame (first-order lag 8 ms, saturation +-1.5 kN). The
    occupant's forces act back on the car (full coupling). The agent commands
    the actuator to make the ride comfortable, measured by the BS 6841
    frequency-weighted acceleration of the occupant. The occupant's 12
    stiffness and damping values are drawn anew at every reset (domain
    randomisation), so a policy must work for whoever sits down.

    ## Action Space

    | Num | Action                           | Min  | Max | Unit                     |
    |-----|----------------------------------|------|-----|--------------------------|
    | 0   | actuator force command           | -1   | 1   | fraction of ``force_max`` (1.5 kN), up + |

    The command is held for one control step (10 ms at 100 Hz); the physics
    runs at 1 kHz output with RK4 inside.

    ## Observation Space

    ``obs="sensors"`` (default), what a real seat controller can measure:

    | Num | Observation                      | Min     | Max    | Unit  |
    |-----|----------------------------------|---------|--------|-------|
    | 0   | seat-frame vertical acceleration | -100    | 100    | m/s^2 |
    | 1   | floor vertical acceleration      | -100    | 100    | m/s^2 |
    | 2   | suspension travel (seat - floor) | -0.12   | 0.12   | m     |
    | 3   | travel rate                      | -5      | 5      | m/s   |
    | 4   | previous action                  | -1      | 1      |       |
    | 5.. | road height ahead (``preview_m``)| -0.5    | 0.5    | m     |
    | 5.. | with ``preview_s=(t_1..t_k)``: road height ``t_i`` s ahead of the front wheel, relative to the road under it | -0.5 | 0.5 | m |
    | +k  | the rear wheel's road, relative to the front wheel's | -0.5 | 0.5 | m |
    | +k+1| vehicle speed                    | -139    | 139    | m/s   |
    | last| occupant body mass (``observe_mass=True``) | -300 | 300 | kg |

    The ``preview_s`` heights are read by the preview sensor (``preview_sensor``, a
    ``ridegym.envs.PreviewSensor``: noise, latency, range; default ideal,
    ``PreviewSensor.production()`` a production stereo camera: 2 mm, 30 ms, 15 m).
    ``preview_m`` (absolute heights at distances, no speed) is kept for the policies
    trained with it; give one or the other. Values are clipped to these bounds. ``sensor_noise=s`` adds Gaussian noise of
    s x (0.05 m/s^2, 0.05 m/s^2, 0.5 mm, 5 mm/s) to channels 0-3.
    ``obs="full"`` appends the model state (21 values, see
    ``ridegym.kernel``) and the 40 weighting-filter states: privileged
    information for upper-bound studies.

    ## Rewards

    Per control step, minus the mean over its physics steps of the squared
    overall weighted acceleration, ``sum_c (k_c a_wc)^2`` over the five BS 6841
    components (hip vertical Wb, hip fore-aft Wd, trunk pitch We x 0.4,
    backrest fore-aft Wc x 0.8, backrest vertical Wd x 0.4), from the same
    streaming filters as the ride index. So the episode mean of -reward is the
    squared ride index of the episode (penalties aside). With ``combine="sum"``
    (the seed paper's wording) the step's comfort term is the square of the sum
    of the factored component values instead; both rules come from
    ``ridegym.comfort.overall_from_components``, like the ride index. Penalties, each in
    ``info["penalties"]``: end-stop contact (``endstop_penalty`` x the fraction of
    the step in contact, on by default, 1 (m/s^2)^2), travel near the end-stops
    (``travel_penalty`` x ((|travel| / stroke - m) / (1 - m))^2 beyond the margin
    m = ``travel_margin`` of the stroke, at the step's end; off by default;
    reported within ``info["penalties"]["endstop"]``),
    actuator force
    (``force_penalty`` x (F / force_max)^2) and power (``power_penalty`` x
    |P| / (force_max x 1 m/s)), off by default.

    ## Starting State

    The car, seat and occupant at static equilibrium in the reference posture
    (thigh 12 deg, trunk 112 deg, head 95 deg from the horizontal); the road
    fades in over 10 m after the front wheel.

    ## Episode End

    Truncation after ``duration_s`` (default 10 s = 1000 steps). Termination if
    the state turns non-finite: ``info["diverged"] = True`` and the reward is
    ``-divergence_penalty``; it never raises. With ``terminate_on_endstop=True``
    (a training aid, off by default) an end-stop contact also ends the episode,
    with ``endstop_terminal_penalty`` (10) taken from that step's reward.

    ## Info

    The single environment and the vector environments (``make_vec``, SB3) return
    the same keys (the vector forms as arrays over the members, with Gymnasium's
    ``_key`` masks), after a reset and after every step:

    | key                | meaning                                                        | unit      |
    |--------------------|----------------------------------------------------------------|-----------|
    | ``ride_index``     | overall ride value of the episode so far                       | m/s^2     |
    | ``travel``         | suspension travel at the last observation                      | m         |
    | ``actuator_force`` | actuator force now                                             | N         |
    | ``damping``        | seat damping now (semi-active: commanded)                      | N s/m     |
    | ``human``          | the episode's 12 stiffness and damping values                  | SI        |
    | ``road``, ``speed_kmh`` | the episode's road class and speed                        | -, km/h   |
    | ``diverged``       | the state turned non-finite                                    |           |
    | ``weighted_acc``   | per component, r.m.s. weighted acceleration over the step (no factor) | m/s^2 |
    | ``reward_comfort`` | the comfort part of the step's reward                          | (m/s^2)^2 |
    | ``penalties``      | ``endstop``, ``force``, ``power`` parts of the step's reward   | (m/s^2)^2 |
    | ``power``          | mean actuator power over the step (+: delivered)               | W         |
    | ``endstop_contact``| fraction of the step in end-stop contact                       |           |

    After a reset the step quantities are 0.

    ## Arguments

    | argument            | default       | meaning                                                      |
    |---------------------|---------------|--------------------------------------------------------------|
    | ``road``            | ``"C"``       | ISO 8608 class A-H or ``"flat"``                             |
    | ``speed_kmh``       | 60            | vehicle speed, km/h                                          |
    | ``duration_s``      | 10            | episode length, s                                            |
    | ``control_hz``      | 100           | control rate (must divide 1000)                              |
    | ``obs``             | ``"sensors"`` | or ``"full"``                                                |
    | ``sensor_noise``    | 0             | noise scale, see above                                       |
    | ``preview_m``       | ()            | road-preview distances ahead of the front wheel, m (absolute heights) |
    | ``preview_s``       | ()            | road-preview times ahead of the front wheel, s (relative heights, rear wheel, speed) |
    | ``preview_sensor``  | None (ideal)  | a ``PreviewSensor``: noise (m), latency (s), range (m)       |
    | ``observe_mass``    | False         | append the occupant's body mass (kg; a seat's weight adjustment knows it) |
    | ``randomize``       | True          | True (5 % Gaussian), False, a dict or ``DomainRandomization`` (e.g. ``body_mass_kg=(55, 100)``) |
    | ``human``           | ``"nonlinear"``| or ``"linear"``                                            |
    | ``coupling``        | ``"full"``    | or ``"partial"``                                             |
    | ``combine``         | ``"rss"``     | overall value: root-sum-of-squares (BS 6841) or ``"sum"``    |
    | ``seat``            | ``"active"``  | ``"passive"`` or ``"rigid"`` baselines ignore the action      |
    | ``endstop_penalty``, ``travel_penalty``, ``force_penalty``, ``power_penalty`` | 1, 0, 0, 0 | reward penalties ((m/s^2)^2) |
    | ``travel_margin``   | 0.75          | fraction of the stroke where ``travel_penalty`` starts       |
    | ``terminate_on_endstop``, ``endstop_terminal_penalty`` | False, 10 | end the episode at an end-stop contact |
    | ``vehicle``         | ``"sedan"``   | a preset: ``"sedan"``, ``"suv"``, ``"tractor"``, ``"textbook"`` (``ridegym.vehicle``) |
    | ``human_params``, ``seat_params``, ``vehicle_params`` | defaults | dataclasses (SI) |

    ``reset(options=...)``: ``{"human": {"k1": ..., ...}}`` fixes the human exactly
    (the gPC module evaluates its nodes this way), ``"road"``, ``"road_seed"``,
    ``"speed_kmh"``, ``"seat"`` (a ``SeatParams``), ``"road_gd"`` (the road's ISO 8608 Gd(n0), m^3; default: the class's geometric mean),
    ``"weighed_kg"`` (the body mass the seat's weight adjustment reads, kg, which the model-based controllers
    pick their design by; default the occupant's own: the nominal mass models a seat that does not weigh its
    occupant). A ``"seat"`` option changes the plant only: a controller keeps the seat it was designed for, so
    ``SeatParams(actuator_tau=...)`` is an actuator slower than its model.

    ## Version History

    * v0: initial release.
    """

    _seat = "active"


__all__ = ["ActiveSeatEnv"]
