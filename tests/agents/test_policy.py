"""Policy files: nothing is unpickled unless trusted; damaged files are clear errors; statistics are JSON."""

import json
import os
import pickle
import shutil
import zipfile

import numpy as np
import pytest

from agents import load_policy, rollout
from agents.rl.policy import NORMALIZATION_FILE, default_policy_path
from ridegym.envs import SeatVectorEnv


class _Exploit:
    """Unpickling this runs code (writes a marker file): what a crafted pickle does."""

    def __init__(self, marker):
        self.marker = marker

    def __reduce__(self):
        return (open, (self.marker, "w"))


@pytest.fixture()
def env():
    return SeatVectorEnv(num_envs=1, duration_s=1.0, randomize=False)


def test_a_crafted_pickle_beside_a_policy_is_never_run(tmp_path, env):
    folder = tmp_path / "policy"
    shutil.copytree(default_policy_path(), folder)
    os.remove(folder / NORMALIZATION_FILE)
    marker = tmp_path / "owned"
    with open(folder / "vecnormalize.pkl", "wb") as f:
        pickle.dump(_Exploit(str(marker)), f)
    with pytest.raises(ValueError, match="pickle"):
        load_policy(str(folder), env)
    assert not marker.exists()


def test_a_crafted_pickle_inside_an_sb3_zip_is_never_run(tmp_path, env):
    marker = tmp_path / "owned"
    src = os.path.join(default_policy_path(), "model.zip")
    dst = tmp_path / "crafted" / "model.zip"
    shutil.copytree(default_policy_path(), dst.parent)
    import base64

    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(dst, "w") as zout:
        for item in zin.namelist():
            data = zin.read(item)
            if item == "data":
                d = json.loads(data)
                payload = base64.b64encode(pickle.dumps(_Exploit(str(marker)))).decode()
                for key in ("lr_schedule", "clip_range", "policy_class"):
                    d[key] = {":type:": "x", ":serialized:": payload}
                d["policy_class"]["__module__"] = "stable_baselines3.common.policies"
                data = json.dumps(d).encode()
            zout.writestr(item, data)
    policy = load_policy(str(dst.parent), env)  # loads: the payload was replaced, not unpickled
    assert not marker.exists() and policy.predict(np.zeros(5))[0].shape == (1,)


@pytest.mark.parametrize("damage", ["empty", "truncated", "garbage", "no-data"])
def test_damaged_policy_files_are_one_clear_error(tmp_path, env, damage):
    folder = tmp_path / damage
    shutil.copytree(default_policy_path(), folder)
    z = folder / "model.zip"
    if damage == "empty":
        z.write_bytes(b"")
    elif damage == "truncated":
        z.write_bytes(z.read_bytes()[:5000])
    elif damage == "garbage":
        z.write_bytes(os.urandom(3000))
    else:
        with zipfile.ZipFile(z, "w") as out:
            out.writestr("policy.pth", b"nothing")
    with pytest.raises(ValueError, match="model.zip"):
        load_policy(str(folder), env)
    (folder / NORMALIZATION_FILE).write_text("{not json")
    with pytest.raises(ValueError):
        load_policy(str(folder), env)


def test_shipped_policy_loads_from_json_statistics_alone():
    folder = default_policy_path()
    assert not os.path.exists(os.path.join(folder, "vecnormalize.pkl"))
    with open(os.path.join(folder, NORMALIZATION_FILE)) as f:
        stats = json.load(f)
    assert stats["norm_obs"] and len(stats["obs_mean"]) == len(stats["obs_var"]) > 5
    res = rollout("ridegym/ActiveSeat-v0", "rl", episodes=1, seed=0, window_s=(1.0, None),
                  env_kwargs=dict(duration_s=3.0, randomize=False))
    assert res["end_stop_hits"] == [0]


def test_a_policy_is_evaluated_with_what_it_was_trained_to_observe(tmp_path):
    """A road-preview policy's evaluation (report, benchmark, service study) gets its preview, else its
    observation would not fit its network; the seat hardware travels the same way."""
    from agents.rl.policy import policy_env_kwargs

    shipped = policy_env_kwargs(default_policy_path())
    assert shipped["seat_params"].damping == pytest.approx(1131.37)
    assert "preview_m" not in shipped and "obs" not in shipped
    folder = tmp_path / "preview"
    shutil.copytree(default_policy_path(), folder)
    cfg = (folder / "config.toml").read_text()
    assert "\n[env]\n" in cfg
    (folder / "config.toml").write_text(cfg.replace("\n[env]\n", "\n[env]\npreview_m = [0.0, 4.0, 8.0]\n"
                                                    "sensor_noise = 0.5\n", 1))
    kw = policy_env_kwargs(str(folder))
    assert kw["preview_m"] == (0.0, 4.0, 8.0) and kw["sensor_noise"] == 0.5
    assert kw["seat_params"].damping == pytest.approx(1131.37)


def test_a_preview_policy_named_by_its_model_zip_runs_with_its_preview():
    """rollout of ``.../rl-preview/model.zip`` builds the environment the policy was trained for (its preview and
    seat hardware) as its folder does; a plain environment would not fit its network."""
    zip_path = os.path.join(os.path.dirname(default_policy_path()), "rl-preview", "model.zip")
    kw = dict(duration_s=3.0, randomize=False)
    a = rollout("ridegym/ActiveSeat-v0", zip_path, episodes=1, seed=0, window_s=(1.0, None), env_kwargs=kw)
    b = rollout("ridegym/ActiveSeat-v0", os.path.dirname(zip_path), episodes=1, seed=0, window_s=(1.0, None),
                env_kwargs=kw)
    assert a["ride_index"] == b["ride_index"] and a["end_stop_hits"] == [0]
    with pytest.raises(ValueError, match="expects observations"):
        load_policy(zip_path, SeatVectorEnv(num_envs=1, duration_s=1.0, randomize=False))


def _copy_policy(tmp_path, name="p"):
    folder = tmp_path / name
    shutil.copytree(default_policy_path(), folder)
    return folder


@pytest.mark.parametrize("damage, match", [
    ("missing", "no normalization.json"), ("dev_zero", "not a regular file"), ("inf_var", "finite"),
    ("neg_clip", "clip_obs"), ("nan_mean", "finite"), ("not_object", "JSON object"), ("short", "need"),
])
def test_a_policy_folder_is_validated_as_a_whole(tmp_path, env, damage, match):
    """Statistics missing while the config normalises, linked to a device, non-finite or inconsistent: each
    a clear error naming the file, before the policy ever acts (issue 22)."""
    folder = _copy_policy(tmp_path)
    path = folder / NORMALIZATION_FILE
    d = json.loads(path.read_text())
    if damage == "missing":
        os.remove(path)
    elif damage == "dev_zero":
        os.remove(path)
        os.symlink("/dev/zero", path)
    else:
        if damage == "inf_var":
            d["obs_var"][0] = float("inf")
        elif damage == "neg_clip":
            d["clip_obs"] = -5.0
        elif damage == "nan_mean":
            d["obs_mean"][1] = float("nan")
        elif damage == "short":
            d["obs_mean"] = d["obs_mean"][:-1]
        path.write_text("[1]" if damage == "not_object" else json.dumps(d))
    with pytest.raises(ValueError, match=match):
        load_policy(str(folder), env)


def test_a_model_with_a_non_finite_weight_is_refused_at_load(tmp_path, env):
    """A NaN in any weight would act as NaN forces (or NaN values in training) later: refused when the zip loads,
    naming the tensor."""
    import io

    import torch

    folder = _copy_policy(tmp_path)
    path = folder / "model.zip"
    raw = path.read_bytes()
    with zipfile.ZipFile(io.BytesIO(raw)) as zin, zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as zout:
        for item in zin.namelist():
            data = zin.read(item)
            if item == "policy.pth":
                sd = torch.load(io.BytesIO(data), weights_only=True)
                sd["action_net.weight"].view(-1)[0] = float("nan")
                buf = io.BytesIO()
                torch.save(sd, buf)
                data = buf.getvalue()
            zout.writestr(item, data)
    with pytest.raises(ValueError, match="action_net.weight.*non-finite"):
        load_policy(str(folder), env)


def test_model_zips_that_inflate_or_are_encrypted_are_refused_before_reading(tmp_path, env):
    folder = _copy_policy(tmp_path)
    bomb = folder / "model.zip"
    with zipfile.ZipFile(default_policy_path() + "/model.zip") as zin, zipfile.ZipFile(bomb, "w",
                                                                                      zipfile.ZIP_DEFLATED) as zout:
        for item in zin.namelist():
            zout.writestr(item, zin.read(item))
        zout.writestr("padding", b"\0" * (64 * 1024 ** 2))  # 64 MiB of zeros in a few kB
    with pytest.raises(ValueError, match="zip bomb"):
        load_policy(str(folder), env)
    enc = folder / "model.zip"
    raw = bytearray(open(default_policy_path() + "/model.zip", "rb").read())
    # set the 'encrypted' flag bit of every local and central header
    for sig in (b"PK\x03\x04", b"PK\x01\x02"):
        i = raw.find(sig)
        while i >= 0:
            off = i + (6 if sig == b"PK\x03\x04" else 8)
            raw[off] |= 0x01
            i = raw.find(sig, i + 4)
    enc.write_bytes(bytes(raw))
    with pytest.raises(ValueError, match="encrypted"):
        load_policy(str(folder), env)


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_the_numpy_actor_of_a_gsde_policy_is_its_deterministic_action(algo):
    """A policy trained with state-dependent exploration (use_sde) runs through the same row-by-row numpy actor
    as any MLP (its deterministic action is the same mean, without the exploration matrix): the action equals
    SB3's own deterministic predict, for weights drawn at random (not the zero head a residual starts with)."""
    import torch

    from agents.rl.algorithms import algo_class
    from agents.rl.policy import SeatPolicy, _actor_program
    from ridegym.envs.sb3 import SB3SeatVecEnv

    torch.manual_seed(0)
    venv = SB3SeatVecEnv(num_envs=2, duration_s=1.0, randomize=False)
    kw = {"n_steps": 8, "batch_size": 16} if algo == "ppo" else {"learning_starts": 0, "buffer_size": 100}
    model = algo_class(algo)("MlpPolicy", venv, use_sde=True, seed=0, device="cpu", **kw)
    with torch.no_grad():
        for p in model.policy.parameters():
            p.normal_(0.0, 0.3)
    assert _actor_program(model) is not None
    x = np.random.default_rng(0).standard_normal((5, venv.observation_space.shape[0])).astype(np.float32)
    sb3 = model.predict(x, deterministic=True)[0].reshape(-1)
    mine = SeatPolicy(model)._act(x, deterministic=True).reshape(-1)
    assert np.abs(sb3).max() > 0.05  # the weights move the action: the comparison is not of zeros
    np.testing.assert_allclose(mine, sb3, rtol=1e-5, atol=1e-6)
