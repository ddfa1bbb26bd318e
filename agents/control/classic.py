"""The passive seat and the velocity-feedback laws: skyhook, groundhook and their hybrid.
"""

from __future__ import annotations

import math

import numpy as np

from .base import Controller


class Passive(Controller):
    """No control: zero actuator force (active seat) or the minimum damping (semi-active)."""

    def act(self, obs: np.ndarray, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        if self.seat == "semiactive":
            return np.full(obs.shape[0], -1.0), state
        return np.zeros(obs.shape[0]), state


class _VelocityEstimates(Controller):
    """Seat and floor absolute velocities from leaky integrals of the accelerometers."""

    def __init__(self, core, *, highpass_hz: float = 0.2):
        super().__init__(core)
        if not highpass_hz > 0:
            raise ValueError(f"highpass_hz={highpass_hz!r} must be > 0")
        self.leak = math.exp(-2 * math.pi * highpass_hz * self.dt)

    def state_size(self) -> int:
        return 2

    def velocities(self, obs: np.ndarray, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Advance the leaky integrals in ``state`` and return (seat, floor) velocity estimates (m/s)."""
        state[:, 0] = self.leak * state[:, 0] + obs[:, 0] * self.dt
        state[:, 1] = self.leak * state[:, 1] + obs[:, 1] * self.dt
        return state[:, 0], state[:, 1]


class Skyhook(_VelocityEstimates):
    """Skyhook damper on the seat frame: ``F = -c_sky v_seat`` (N s/m)."""

    def __init__(self, core, *, c_sky: float = 2000.0, highpass_hz: float = 0.2):
        super().__init__(core, highpass_hz=highpass_hz)
        self.c_sky = float(c_sky)

    def act(self, obs: np.ndarray, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        vs, _ = self.velocities(obs, state)
        return self.force_to_action(-self.c_sky * vs, obs), state


class Groundhook(_VelocityEstimates):
    """``F = c_g v_floor``: pushes the seat with the floor's velocity (N s/m)."""

    def __init__(self, core, *, c_ground: float = 500.0, highpass_hz: float = 0.2):
        super().__init__(core, highpass_hz=highpass_hz)
        self.c_ground = float(c_ground)

    def act(self, obs: np.ndarray, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        _, vf = self.velocities(obs, state)
        return self.force_to_action(self.c_ground * vf, obs), state


class Hybrid(_VelocityEstimates):
    """``alpha`` skyhook + ``(1 - alpha)`` groundhook."""

    def __init__(self, core, *, c_sky: float = 2000.0, c_ground: float = 500.0, alpha: float = 0.8,
                 highpass_hz: float = 0.2):
        super().__init__(core, highpass_hz=highpass_hz)
        if not 0 <= alpha <= 1:
            raise ValueError(f"alpha={alpha!r} must be in [0, 1]")
        self.c_sky, self.c_ground, self.alpha = float(c_sky), float(c_ground), float(alpha)

    def act(self, obs: np.ndarray, state: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        vs, vf = self.velocities(obs, state)
        f = self.alpha * (-self.c_sky * vs) + (1 - self.alpha) * self.c_ground * vf
        return self.force_to_action(f, obs), state


__all__ = ["Passive", "Skyhook", "Groundhook", "Hybrid"]
