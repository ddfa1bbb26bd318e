"""The stable-baselines3 algorithms ``ridegym train`` uses, with one addition to PPO.

:class:`SeatPPO` is SB3's PPO with a separate learning rate for the critic:
``critic_lr_scale`` multiplies the (scheduled) learning rate of the value
network's parameters. A residual seat policy needs a small actor step (3e-5:
larger steps leave the safe neighbourhood of the base controller within a few
updates), but with that rate shared, the critic never learns the return (its
explained variance stayed at or below 0 in every run of docs/TRAINING.md) and
GAE with a wrong critic is biased. Adam normalises each parameter's step, so
``vf_coef`` cannot stand in for a critic rate when the two networks are
separate (SB3's default ``net_arch``); a second parameter group can.

With ``critic_lr_scale = 1`` (the default) the model is plain PPO with one
parameter group, so zips saved by SB3's own PPO load unchanged.
"""

from __future__ import annotations

import math
from typing import Any

from stable_baselines3 import PPO, SAC, TD3

from agents.rl.config import ALGOS
from ridegym.checks import is_number


class SeatPPO(PPO):
    """PPO whose value network learns ``critic_lr_scale`` times faster than the policy.

    ``critic_lr_scale``: ratio of the critic's to the actor's learning rate (> 0;
    1: SB3's PPO). Needs separate actor and critic networks (SB3's default for
    ``MlpPolicy``); the shared feature extractor, if it has parameters, learns at
    the actor's rate.
    """

    def __init__(self, *args, critic_lr_scale: float = 1.0, **kwargs):
        if not (is_number(critic_lr_scale) and math.isfinite(critic_lr_scale)
                and critic_lr_scale > 0):
            raise ValueError(f"critic_lr_scale={critic_lr_scale!r} must be a finite number > 0")
        self.critic_lr_scale = float(critic_lr_scale)
        super().__init__(*args, **kwargs)

    def _critic_parameters(self):
        pol = self.policy
        mods = [pol.value_net, pol.mlp_extractor.value_net]
        if not pol.share_features_extractor:
            mods.append(pol.vf_features_extractor)
        return [p for m in mods for p in m.parameters()]

    def _setup_model(self) -> None:
        super()._setup_model()
        if self.critic_lr_scale == 1.0:
            return
        pol = self.policy
        critic = self._critic_parameters()
        ids = {id(p) for p in critic}
        actor = [p for p in pol.parameters() if id(p) not in ids]
        lr = self.lr_schedule(1)
        pol.optimizer = pol.optimizer_class(  # type: ignore[call-arg]  # torch's optimisers all take lr
            [{"params": actor, "lr": lr}, {"params": critic, "lr": lr * self.critic_lr_scale}],
            lr=lr, **pol.optimizer_kwargs)

    def _update_learning_rate(self, optimizers) -> None:
        super()._update_learning_rate(optimizers)
        opt = self.policy.optimizer
        if self.critic_lr_scale != 1.0 and len(opt.param_groups) == 2:
            lr = self.lr_schedule(self._current_progress_remaining)
            opt.param_groups[1]["lr"] = lr * self.critic_lr_scale
            self.logger.record("train/critic_learning_rate", lr * self.critic_lr_scale)


def algo_class(name: str) -> type[Any]:
    """The SB3 algorithm class for ``ppo`` (:class:`SeatPPO`), ``sac`` or ``td3``."""
    table = {"ppo": SeatPPO, "sac": SAC, "td3": TD3}
    if name not in table:
        raise ValueError(f"algo={name!r}: choose one of {', '.join(ALGOS)}")
    return table[name]


__all__ = ["SeatPPO", "algo_class"]
