"""fuzzypilot.sb3: Stable-Baselines3's VecEnv steps over NavVectorEnv. The conversion (Steps)
needs no SB3 and is checked against the vector environment it wraps; the VecEnv class itself
is checked when stable-baselines3 is installed (the `[rl]` extra, not part of `make test`)."""

import numpy as np
import pytest

pytest.importorskip("gymnasium")

from fuzzypilot.gym import NavVectorEnv  # noqa: E402
from fuzzypilot.sb3 import Steps  # noqa: E402


def _short(tmp_path, limit):
    cfg = tmp_path / "short.toml"
    cfg.write_text(f"[flight]\ntime_limit_s = {limit}\n")
    return str(cfg)


def test_steps_are_the_vector_envs_steps_in_sb3s_form(tmp_path):
    # A 20 s limit: every flight is cut (truncated) before it can arrive; a hard turn at full
    # speed into the first walls for some.
    cfg = _short(tmp_path, 20.0)
    ref = NavVectorEnv(3, seed=4, density="complex", config=cfg)
    s = Steps(NavVectorEnv(3, seed=4, density="complex", config=cfg))
    o_ref, _ = ref.reset(seed=4)
    assert np.array_equal(s.reset(seed=4), o_ref)
    rng = np.random.default_rng(0)
    ends = 0
    for _ in range(900):
        a = rng.uniform(-1, 1, (3, 2))
        obs_r, rew_r, term, trunc, info = ref.step(a)
        obs, rew, dones, infos = s.step(a)
        assert np.array_equal(obs, obs_r) and rew.dtype == np.float32
        assert np.array_equal(rew, rew_r.astype(np.float32))
        assert np.array_equal(dones, term | trunc) and len(infos) == 3
        for j in range(3):
            assert infos[j]["env_index"] == info["env_index"][j]
            if dones[j]:
                ends += 1
                assert np.array_equal(infos[j]["terminal_observation"], info["final_obs"][j])
                assert infos[j]["TimeLimit.truncated"] == (trunc[j] and not term[j])
                assert infos[j]["outcome"] == info["final_info"][j]["outcome"]
                # The returned observation is already the next environment's first.
                assert infos[j]["env_index"] == info["final_info"][j]["env_index"] + 3
            else:
                assert "terminal_observation" not in infos[j]
    assert ends >= 3


def test_a_truncated_flight_is_sb3s_time_limit_and_the_expert_travels(tmp_path):
    s = Steps(NavVectorEnv(2, seed=5, density="simple", config=_short(tmp_path, 1.0), expert="flc"))
    s.reset()
    for _ in range(25):  # 1 s of 0.05 s steps, and a little more
        obs, rew, dones, infos = s.step(np.zeros((2, 2)))
        assert all(i["expert"].shape == (2,) for i in infos)
        if dones.all():
            break
    assert dones.all()
    assert [i["TimeLimit.truncated"] for i in infos] == [True, True]
    assert [i["outcome"] for i in infos] == ["timeout", "timeout"]


def test_the_sb3_vec_env_when_stable_baselines3_is_installed():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.env_checker import check_env  # noqa: F401
    from stable_baselines3.common.vec_env import VecEnv

    from fuzzypilot.sb3 import vec_env

    env = vec_env(4, seed=6, density="simple")
    assert isinstance(env, VecEnv) and env.num_envs == 4
    env.seed(6)
    obs = env.reset()
    assert obs.shape == (4, 6)
    obs, rew, dones, infos = env.step(np.zeros((4, 2)))
    assert obs.shape == (4, 6) and rew.shape == (4,) and len(infos) == 4
