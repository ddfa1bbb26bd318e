"""Trained seat policies: an SB3 model, its observation statistics and (optionally) a base controller.

A policy folder, as ``ridegym train`` writes it (and as the shipped default,
``agents/policies/rl``, is laid out)::

    config.toml          the full training configuration (see agents.rl.config.TrainConfig)
    model.zip            the stable-baselines3 model (weights, optimiser state)
    normalization.json   VecNormalize's running observation/reward statistics (JSON)
    validation.csv       the training curve on the validation humans

:class:`SeatPolicy` turns such a folder into a controller with the same
``predict(obs, state, episode_start, deterministic)`` interface as the classic
controllers of :mod:`agents.controllers`: it builds the base controller (a
residual policy adds its action to, e.g., the LQG) for the environment it will
drive, augments and normalises the observation exactly as in training (frozen
statistics), and returns the total action.

**Security**: nothing is unpickled by default. SB3 zips keep some entries as
pickles (spaces, schedules, the policy class): :func:`load_model` replaces every one
of them and loads the weights with torch's ``weights_only``; the observation
statistics are JSON. Legacy folders with SB3's ``vecnormalize.pkl`` only load with
``trust=True`` (``--trust-policy``), because unpickling a crafted file runs its code.
"""

from __future__ import annotations

import json
import math
import os
import pickle
import zipfile
from typing import Any

import numpy as np

from agents.control.base import rows_times
from agents.rl.config import ALGOS, TrainConfig, build_base
from agents.rl.residual import augmented_obs_dim, residual_begin, residual_step
from ridegym.files import atomic_write, read_json, write_json
from ridegym.seat import SeatParams


def algo_class(name: str) -> type[Any]:
    """The SB3 class of ``algo`` (imported on first use: SB3 and torch load only then)."""
    if name not in ALGOS:
        raise ValueError(f"algo={name!r}: choose one of {', '.join(ALGOS)}")
    from agents.rl.algorithms import algo_class as sb3_class

    return sb3_class(name)


def _actor_program(model) -> list | None:
    """The deterministic actor of an SB3 model as a list of numpy steps, or None where it is not a plain MLP.

    Steps: ``("linear", W (in, out) float32, b (out,) float32)``, ``("tanh",)``, ``("relu",)``,
    ``("clip", lo, hi)`` (a Hardtanh), then the output map: ``("clip", low, high)`` (PPO's Gaussian mean, clipped
    as SB3's ``predict`` clips it) or ``("unscale", low, high)`` (SAC's tanh-squashed mean, TD3's tanh output,
    mapped to the action space as SB3's ``unscale_action``). The weights are copied when the policy is
    built: a :class:`SeatPolicy` is a frozen controller, like its observation statistics.
    """
    import torch.nn as nn
    from stable_baselines3.common.torch_layers import FlattenExtractor
    pol = getattr(model, "policy", None)
    algo = type(model).__name__.lower()

    def layers(seq) -> list | None:
        out = []
        for m in (seq if isinstance(seq, nn.Sequential) else [seq]):
            if isinstance(m, nn.Sequential):
                inner = layers(m)
                if inner is None:
                    return None
                out += inner
            elif isinstance(m, nn.Linear):
                out.append(("linear", m.weight.detach().cpu().numpy().astype(np.float32).T.copy(),
                            m.bias.detach().cpu().numpy().astype(np.float32).copy()))
            elif isinstance(m, nn.Tanh):
                out.append(("tanh",))
            elif isinstance(m, nn.ReLU):
                out.append(("relu",))
            elif isinstance(m, nn.Hardtanh):
                out.append(("clip", np.float32(m.min_val), np.float32(m.max_val)))
            elif isinstance(m, (nn.Identity, nn.Flatten, FlattenExtractor)):
                continue
            else:
                return None
        return out

    space = getattr(pol, "action_space", None)
    if pol is None or space is None:
        return None  # a policy trained with gSDE (use_sde) is included: its deterministic action is the same mean
    low, high = np.asarray(space.low, np.float32), np.asarray(space.high, np.float32)
    try:
        if "ppo" in algo:
            if getattr(pol, "squash_output", False):
                return None
            feats = layers(getattr(pol, "pi_features_extractor", pol.features_extractor))
            body, head = layers(pol.mlp_extractor.policy_net), layers(pol.action_net)
            tail: list[tuple] = [("clip", low, high)]
        elif "sac" in algo:
            actor = pol.actor
            feats, body, head = layers(actor.features_extractor), layers(actor.latent_pi), layers(actor.mu)
            tail = [("tanh",), ("unscale", low, high)]
        elif "td3" in algo:
            actor = pol.actor
            feats, body, head = layers(actor.features_extractor), layers(actor.mu), []
            tail = [("unscale", low, high)]
        else:
            return None
    except AttributeError:
        return None
    if feats is None or body is None or head is None:
        return None
    return feats + body + head + tail


def _run_actor(program: list, x: np.ndarray) -> np.ndarray:
    """The actor's deterministic action for each row of ``x`` (B, obs) float32, each row on its own (a
    stacked product, :func:`agents.control.base.rows_times`: a member's action does not depend on its batch)."""
    for step in program:
        op = step[0]
        if op == "linear":
            x = rows_times(x, step[1]) + step[2]
        elif op == "tanh":
            x = np.tanh(x)
        elif op == "relu":
            x = np.maximum(x, np.float32(0.0))
        elif op == "clip":
            x = np.clip(x, step[1], step[2])
        else:  # unscale, as SB3's BasePolicy.unscale_action
            low, high = step[1], step[2]
            x = low + (np.float32(0.5) * (x + np.float32(1.0)) * (high - low))
    return x


class SeatPolicy:
    """A trained policy as a batched controller (``predict`` like SB3 and the classic controllers).

    ``model``: an SB3 algorithm; ``obs_rms``: (mean, var) of the policy's
    observations (None: no normalisation); ``base``: a built controller or None;
    ``residual_scale``: the policy's action is scaled by this before it is added
    to the base action; ``fade``: (start, end) fractions of the stroke over which
    the residual fades out with the travel (see :func:`residual_weight`);
    ``washout_s``: time constant of the residual's washout filter (see
    :func:`washout`; 0: none); ``road_scaled``: the residual in units of the road's severity
    (:func:`agents.rl.residual.road_weight`). The recurrent ``state`` that ``predict`` passes
    around is the base controller's state, then the washout filter's, then the road's mean square.
    """

    def __init__(self, model, obs_rms=None, clip_obs: float = 10.0, epsilon: float = 1e-8, base=None,
                 residual_scale: float = 1.0, name: str = "policy", config: dict | None = None, fade=(),
                 washout_s: float = 0.0, *, road_scaled: bool = False):
        self.model = model
        self.obs_rms = obs_rms
        self.clip_obs, self.epsilon = float(clip_obs), float(epsilon)
        self.base = base
        self.residual_scale = float(residual_scale)
        self.fade = tuple(fade)
        self.stroke = float(base.core.stroke[0] if base is not None else SeatParams().stroke)
        self.washout_s = float(washout_s) if base is not None else 0.0
        self.road_scaled = bool(road_scaled) and base is not None
        self.name = name
        self.config = dict(config or {})
        self._actor = _actor_program(model)

    def _act(self, x: np.ndarray, deterministic: bool) -> np.ndarray:
        """The model's action for each row of the (normalised) observations ``x`` (B, obs): deterministic
        actions row by row in numpy, so that a member's action does not depend on its batch (torch's batched
        product blocks the rows together: a member of a batched rollout drifted 1e-6 from the episode alone);
        a model that is not a plain MLP runs through SB3 one row at a time, for the same reason."""
        x = np.asarray(x, np.float32)
        if not deterministic:
            return np.asarray(self.model.predict(x, deterministic=False)[0], float).reshape(len(x), -1)
        if self._actor is not None:
            return _run_actor(self._actor, x).astype(float)
        return np.concatenate([np.asarray(self.model.predict(row[None], deterministic=True)[0], float)
                               .reshape(1, -1) for row in x])

    def state_size(self) -> int:
        return 0 if self.base is None else self.base.state_size() + int(bool(self.washout_s)) + int(self.road_scaled)

    def normalize(self, obs: np.ndarray) -> np.ndarray:
        if self.obs_rms is None:
            return obs
        mean, var = self.obs_rms
        return np.clip((obs - mean) / np.sqrt(var + self.epsilon), -self.clip_obs, self.clip_obs).astype(np.float32)

    def predict(self, obs: np.ndarray, state: np.ndarray | None = None, episode_start: np.ndarray | None = None,
                deterministic: bool = True) -> tuple[np.ndarray, np.ndarray]:
        obs = np.asarray(obs, dtype=np.float64)
        single = obs.ndim == 1
        o = obs[None] if single else obs
        n = o.shape[0]
        k = self.state_size()
        state = np.zeros((n, k)) if state is None else np.array(state, float).reshape(n, k)
        if episode_start is not None:
            state[np.asarray(episode_start, bool).reshape(n)] = 0.0
        if self.base is None:
            a = self._act(self.normalize(o.astype(np.float32)), deterministic)
            action = np.clip(a.reshape(n), -1.0, 1.0)
        else:
            x, pending = residual_begin(self.base, o, state)
            r = self._act(self.normalize(x), deterministic)
            action, state = residual_step(self.base, o, state, r, self.residual_scale, self.fade, self.stroke,
                                          self.washout_s, pending=pending, road_scaled=self.road_scaled)
        action = action.astype(np.float32).reshape(n, 1)
        return (action[0], state[0]) if single else (action, state)

    @classmethod
    def load(cls, path: str, env: Any, model_file: str | None = None, trust: bool = False) -> SeatPolicy:
        """Load a policy folder (or a ``model.zip`` inside one) for ``env``; refuses mismatched spaces.

        Nothing is unpickled: the model through :func:`load_model` and the observation statistics
        from ``normalization.json``. A folder that has only SB3's ``vecnormalize.pkl`` (a pickle,
        which can run code when loaded) is refused unless ``trust=True``.
        """
        folder, zip_path = _locate(path, model_file)
        cfg_path = os.path.join(folder, "config.toml")
        if not os.path.isfile(cfg_path):
            raise ValueError(f"{path!r} has no config.toml next to its model: not a ridegym policy folder "
                             f"(a bare SB3 zip loads with agents.load_policy)")
        cfg = TrainConfig.from_toml(cfg_path)
        base = build_base(cfg, env)
        n_env_obs = env.single_observation_space.shape[0]
        want = augmented_obs_dim(n_env_obs, base, cfg.residual_washout_s > 0, cfg.residual_road_scaled)
        model = load_model(zip_path, cfg.algo, obs_shape=(want,), act_shape=env.single_action_space.shape,
                           trust=trust, hint=f"this environment (with base {cfg.base!r}) gives ({want},); make the "
                                             f"environment as in its config.toml (obs, preview_m, preview_s) or retrain")
        norm = _read_normalization([os.path.dirname(zip_path), folder], trust)
        wants_norm = bool(cfg.normalize.get("norm_obs", False))
        if norm is None and wants_norm:
            raise ValueError(f"{folder}: its config.toml trains on normalised observations (normalize.norm_obs = true) "
                             f"but the folder has no {NORMALIZATION_FILE}: the policy would act on raw observations")
        obs_rms, clip_obs, eps = None, 10.0, 1e-8
        if norm is not None:
            if bool(norm["norm_obs"]) != wants_norm:
                raise ValueError(f"{folder}: {NORMALIZATION_FILE} says norm_obs = {bool(norm['norm_obs'])}, its "
                                 f"config.toml says {wants_norm}")
            obs_rms, clip_obs, eps = _checked_statistics(norm, want, folder)
        return cls(model, obs_rms, clip_obs, eps, base, cfg.residual_scale, name=os.path.basename(folder.rstrip("/")),
                   config=cfg.to_dict(), fade=cfg.residual_fade, washout_s=cfg.residual_washout_s,
                   road_scaled=cfg.residual_road_scaled)


NORMALIZATION_FILE = "normalization.json"
"""VecNormalize's statistics of a policy folder, as JSON (observation and return mean, variance and
count, the clip limits, gamma and epsilon): written by :func:`save_policy`, read without unpickling."""


def normalization_dict(vn: Any) -> dict[str, Any]:
    """The state of an SB3 ``VecNormalize`` as plain JSON data."""
    return {"norm_obs": bool(vn.norm_obs), "norm_reward": bool(vn.norm_reward),
            "obs_mean": np.asarray(vn.obs_rms.mean, float).tolist(), "obs_var": np.asarray(vn.obs_rms.var, float).tolist(),
            "obs_count": float(vn.obs_rms.count), "ret_mean": float(np.asarray(vn.ret_rms.mean)),
            "ret_var": float(np.asarray(vn.ret_rms.var)), "ret_count": float(vn.ret_rms.count),
            "clip_obs": float(vn.clip_obs), "clip_reward": float(vn.clip_reward), "gamma": float(vn.gamma),
            "epsilon": float(vn.epsilon)}


def _checked_statistics(norm: dict, want: int, folder: str):
    """(obs_rms or None, clip_obs, epsilon) of a normalisation file, each value checked: means finite, variances
    finite and >= 0, one per observation, the clip limit and epsilon finite and > 0."""
    def positive(key):
        v = norm[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
            raise ValueError(f"{folder}: {NORMALIZATION_FILE} {key}={v!r} must be a finite number > 0")
        return float(v)

    clip_obs, eps = positive("clip_obs"), positive("epsilon")
    if not norm["norm_obs"]:
        return None, clip_obs, eps
    try:
        mean, var = (np.asarray(norm[k], float) for k in ("obs_mean", "obs_var"))
    except (TypeError, ValueError):
        raise ValueError(f"{folder}: {NORMALIZATION_FILE} obs_mean and obs_var must be lists of numbers") from None
    if mean.shape != (want,) or var.shape != (want,):
        raise ValueError(f"{folder}: normalisation statistics for {mean.shape} observations, need ({want},)")
    if not (np.all(np.isfinite(mean)) and np.all(np.isfinite(var)) and np.all(var >= 0)):
        raise ValueError(f"{folder}: {NORMALIZATION_FILE} obs_mean must be finite and obs_var finite and >= 0")
    return (mean, var), clip_obs, eps


def _read_normalization(folders, trust: bool) -> dict | None:
    for folder in folders:
        path = os.path.join(folder, NORMALIZATION_FILE)
        if os.path.lexists(path):  # a link to /dev/zero or a folder is an error, not "no statistics"
            d = read_json(path, "normalisation file", max_bytes=4 * 1024 ** 2)
            missing = [k for k in ("norm_obs", "obs_mean", "obs_var", "clip_obs", "epsilon") if k not in d]
            if missing:
                raise ValueError(f"{path}: not a valid normalisation file (missing {missing})")
            if not isinstance(d["norm_obs"], bool):
                raise ValueError(f"{path}: norm_obs={d['norm_obs']!r} must be true or false")
            return d
    for folder in folders:
        legacy = os.path.join(folder, "vecnormalize.pkl")
        if os.path.isfile(legacy):
            if not trust:
                raise ValueError(f"{legacy} is a pickle (SB3's VecNormalize): loading it can run any code. Load it "
                                 f"only if you trust its source: trust=True (--trust-policy on the command line), "
                                 f"or convert it once with agents.rl.policy.convert_normalization")
            return normalization_dict(_unpickle(legacy))
    return None


def _unpickle(path: str):
    try:
        with open(path, "rb") as f:
            return pickle.load(f)  # noqa: S301 (only with trust=True, as documented)
    except Exception as e:
        raise ValueError(f"{path}: cannot be read ({type(e).__name__}: {e})") from None


def convert_normalization(folder: str) -> str:
    """Write ``normalization.json`` from a trusted folder's ``vecnormalize.pkl`` (which it unpickles)."""
    d = normalization_dict(_unpickle(os.path.join(folder, "vecnormalize.pkl")))
    path = os.path.join(folder, NORMALIZATION_FILE)
    write_json(path, d)
    return path


def load_model(path: str, algo: str | None = None, obs_shape: tuple[int, ...] | None = None,
               act_shape: tuple[int, ...] | None = None, trust: bool = False, hint: str = "",
               custom_objects: dict | None = None) -> Any:
    """An SB3 model from its zip without unpickling anything (``trust`` is accepted for the callers' sake and
    changes nothing here: it covers only a legacy folder's ``vecnormalize.pkl``, see :class:`SeatPolicy`).

    The zip is checked before it is read (:data:`MODEL_ZIP_LIMITS`: entries, inflated size, no encryption).

    SB3 keeps a model's spaces, policy class, schedules and buffers as pickles inside the zip's
    ``data`` JSON; they are replaced here by ``custom_objects`` (the spaces rebuilt from the JSON's
    own description, the policy class of the algorithm, constant schedules), and the weights load
    with torch's ``weights_only``. ``algo``: ``ppo``, ``sac`` or ``td3`` (default: from the zip).
    ``obs_shape``/``act_shape``: the shapes the caller needs (checked before loading).
    """
    try:
        with zipfile.ZipFile(path) as z:
            _check_archive(z, path)
            data = json.loads(z.read("data").decode("utf-8"))
    except (OSError, zipfile.BadZipFile, KeyError, ValueError, UnicodeDecodeError, EOFError,
            NotImplementedError, RuntimeError) as e:
        if isinstance(e, ValueError) and str(e).startswith(path):
            raise
        raise ValueError(f"{path}: not a stable-baselines3 model file ({type(e).__name__}: {e})") from None
    if not isinstance(data, dict):
        raise ValueError(f"{path}: not a stable-baselines3 model file (its data is not a mapping)")
    algo = algo or _algo_of(data, path)
    cls = algo_class(algo)
    box = {k: _box(data.get(k), path, k) for k in ("observation_space", "action_space")}
    for (key, shape), what in (((("observation_space", obs_shape)), "expects observations of shape"),
                               ((("action_space", act_shape)), "acts with shape")):
        if shape is not None and box[key].shape != tuple(shape):
            raise ValueError(f"policy {path!r} {what} {box[key].shape}, the environment gives {tuple(shape)}"
                             + (f"; {hint}" if hint and key == "observation_space" else ""))
    # every pickled entry replaced, whatever ``trust`` says: --trust-policy is documented for one file, a legacy
    # folder's vecnormalize.pkl, and a model zip never needs it (its spaces and schedules have JSON twins)
    custom: dict[str, Any] = {k: None for k, v in data.items() if isinstance(v, dict) and ":serialized:" in v}
    custom.update(policy_class=cls.policy_aliases["MlpPolicy"], **box)
    for key in ("learning_rate", "lr_schedule", "clip_range"):
        if key in custom:
            custom[key] = _constant_of(data[key])
    if "train_freq" in custom:  # kept only as a pickle; SB3's default (training passes its config's)
        custom["train_freq"] = (1, "step")
    custom.update(custom_objects or {})
    try:
        model = cls.load(path, device="cpu", custom_objects=custom)
    except Exception as e:  # a damaged or foreign zip: one clear error
        raise ValueError(f"{path}: cannot load it as a stable-baselines3 {algo.upper()} model "
                         f"({type(e).__name__}: {' '.join(str(e).split())[:300]})") from None
    for name, tensor in model.policy.state_dict().items():  # a NaN weight would act as NaN forces later
        if tensor.is_floating_point() and not bool(tensor.isfinite().all()):
            raise ValueError(f"{path}: the policy's weights {name!r} hold "
                             f"{int((~tensor.isfinite()).sum())} non-finite values; a trained model's are finite")
    return model


MODEL_ZIP_LIMITS = {"entries": 64, "bytes": 512 * 1024 ** 2, "ratio": 200.0}
"""What a model zip may hold before it is opened: entries, uncompressed bytes in all, and the largest
uncompressed-to-compressed ratio of an entry (a crafted zip that inflates to gigabytes is refused, not read)."""


def _check_archive(z: zipfile.ZipFile, path: str) -> None:
    """Refuse a model zip that is encrypted, has too many entries or inflates beyond :data:`MODEL_ZIP_LIMITS`."""
    infos = z.infolist()
    lim = MODEL_ZIP_LIMITS
    if len(infos) > lim["entries"]:
        raise ValueError(f"{path}: {len(infos)} entries in the model zip, more than {lim['entries']}")
    if any(i.flag_bits & 0x1 for i in infos):
        raise ValueError(f"{path}: the model zip is encrypted; a stable-baselines3 model is not")
    total = sum(i.file_size for i in infos)
    if total > lim["bytes"]:
        raise ValueError(f"{path}: the model zip inflates to {total / 2**20:.0f} MiB, more than "
                         f"{lim['bytes'] / 2**20:.0f} MiB")
    for i in infos:
        if i.file_size > 1024 ** 2 and i.file_size > lim["ratio"] * max(i.compress_size, 1):
            raise ValueError(f"{path}: entry {i.filename!r} inflates {i.file_size / max(i.compress_size, 1):.0f}-fold "
                             f"(to {i.file_size / 2**20:.0f} MiB): refused as a zip bomb")


def _algo_of(data: dict, path: str) -> str:
    entry = data.get("policy_class")
    module = entry.get("__module__", "") if isinstance(entry, dict) else ""
    for algo, mod in (("sac", "stable_baselines3.sac"), ("td3", "stable_baselines3.td3"),
                      ("ppo", "stable_baselines3.common.policies")):
        if module.startswith(mod):
            return algo
    raise ValueError(f"{path}: the model's policy class ({module or 'unknown'}) is not one of PPO, SAC or TD3")


def _box(entry, path: str, key: str):
    """A gymnasium Box from the JSON description SB3 keeps next to its pickle (dtype, shape, low, high)."""
    from gymnasium import spaces

    try:
        shape = entry["_shape"]
        shape = tuple(int(n) for n in (json.loads(shape) if isinstance(shape, str) else shape))
        dtype = np.dtype(entry["dtype"])

        def values(v):
            if isinstance(v, str):
                v = v.replace("[", " ").replace("]", " ").split()
            return np.array([float(x) for x in np.ravel(v)], dtype)

        low, high = values(entry["low"]), values(entry["high"])
        if low.size != int(np.prod(shape)) or high.size != low.size:
            raise ValueError("its bounds are abbreviated")
        return spaces.Box(low.reshape(shape), high.reshape(shape), shape, dtype)
    except (TypeError, KeyError, ValueError) as e:
        raise ValueError(f"{path}: cannot read its {key} without unpickling ({type(e).__name__}: {e}); "
                         f"a model zip is never unpickled: save it again with a current stable-baselines3") from None


def _constant_of(entry) -> float:
    """The value of a serialized constant schedule (``ConstantSchedule(val=3e-05)``), else 0 (inference)."""
    if isinstance(entry, (int, float)):
        return float(entry)
    text = str(entry.get("value_schedule", "")) if isinstance(entry, dict) else ""
    if "val=" in text:
        try:
            return float(text.split("val=")[1].split(")")[0])
        except ValueError:
            pass
    return 0.0


def save_policy(model: Any, folder: str) -> None:
    """Write a policy folder's model: ``model.zip`` and, if the model normalises, ``normalization.json``.

    Each file is written atomically (a unique temporary name in ``folder``, then renamed).
    """
    os.makedirs(folder, exist_ok=True)
    atomic_write(os.path.join(folder, "model.zip"), model.save)
    vn = model.get_vec_normalize_env()
    if vn is not None:
        write_json(os.path.join(folder, NORMALIZATION_FILE), normalization_dict(vn))


def _locate(path: str, model_file: str | None) -> tuple[str, str]:
    if os.path.isdir(path):
        zip_path = os.path.join(path, model_file or "model.zip")
        if not os.path.isfile(zip_path):
            raise ValueError(f"policy folder {path!r} has no {model_file or 'model.zip'}")
        return _locate(zip_path, None)
    if os.path.isfile(path):
        # a model.zip in a run folder, in its best/ or in checkpoints/step_N/: the nearest config.toml above
        here = os.path.dirname(os.path.abspath(path))
        for folder in (here, os.path.dirname(here), os.path.dirname(os.path.dirname(here))):
            if os.path.isfile(os.path.join(folder, "config.toml")):
                return folder, path
        return here, path
    raise ValueError(f"policy {path!r} does not exist (give a policy folder or its model.zip)")


def is_policy_folder(path: str) -> bool:
    """True when ``path`` is a ridegym policy folder or a model inside one."""
    try:
        folder, _ = _locate(path, None)
    except ValueError:
        return False
    return os.path.isfile(os.path.join(folder, "config.toml"))


def default_policy_path() -> str:
    """The policy shipped with the package (``agents/policies/rl``)."""
    return os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "policies", "rl")


def policy_info(path: str) -> dict[str, Any]:
    """The configuration of a policy folder, without loading the model."""
    folder, _ = _locate(path, None)
    return TrainConfig.from_toml(os.path.join(folder, "config.toml")).to_dict()


def policy_env_kwargs(path: str) -> dict[str, Any]:
    """The settings of a policy's training environment that its evaluation must reuse (the rest, road, speed,
    occupant, duration, are the evaluation's to choose):
    ``seat_params`` (:class:`ridegym.seat.SeatParams`) when its training environment set the seat's hardware
    (e.g. the tuned passive damper of a residual on the adaptive LQG), and ``preview_m`` (m), ``preview_s`` (s), ``obs`` and
    ``sensor_noise`` when it changed what the policy observes (a road-preview variant sees the road ahead:
    evaluated without it, its observation would not fit its network)."""
    from ridegym.seat import as_seat_params

    env = policy_info(path).get("env", {})
    out: dict[str, Any] = {}
    if env.get("seat_params"):
        out["seat_params"] = as_seat_params(env["seat_params"])
    if env.get("preview_m"):
        out["preview_m"] = tuple(float(d) for d in env["preview_m"])
    if env.get("preview_s"):
        out["preview_s"] = tuple(float(t) for t in env["preview_s"])
    if env.get("obs", "sensors") != "sensors":
        out["obs"] = env["obs"]
    if env.get("sensor_noise"):
        out["sensor_noise"] = float(env["sensor_noise"])
    return out


def policy_env_kwargs_or_none(path: str) -> dict[str, Any]:
    """:func:`policy_env_kwargs`, or ``{}`` where ``path`` is no readable policy folder or model (a bare SB3
    zip, a damaged folder): :func:`load_policy` then says what is wrong, or runs it as it is."""
    try:
        return policy_env_kwargs(path)
    except (ValueError, OSError):
        return {}


__all__ = ["algo_class", "SeatPolicy", "NORMALIZATION_FILE", "normalization_dict", "convert_normalization",
           "load_model", "MODEL_ZIP_LIMITS", "save_policy", "is_policy_folder", "default_policy_path",
           "policy_info", "policy_env_kwargs", "policy_env_kwargs_or_none"]
