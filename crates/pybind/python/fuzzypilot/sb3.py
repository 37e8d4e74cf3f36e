"""Stable-Baselines3's ``VecEnv`` interface over ``NavVectorEnv`` (docs/learning.md).

    from fuzzypilot.sb3 import vec_env
    from stable_baselines3 import PPO
    env = vec_env(16, seed=1000, density="moderate")
    PPO("MlpPolicy", env).learn(100_000)

``pip install "./crates/pybind[rl]"`` installs stable-baselines3 (and torch, which runs on the
CPU). SB3 resets an ended environment itself and expects the episode's last observation in
``infos[i]["terminal_observation"]``, with ``infos[i]["TimeLimit.truncated"]`` set when the
episode was cut short rather than ended: that is our same-step autoreset, renamed. So the
adapter is a conversion of one ``NavVectorEnv.step`` per ``step_wait``: ``dones`` is
``terminated | truncated``, and truncation (the time limit or the stuck rule) is marked as
SB3's time limit so that its value bootstrapping treats it as a cut, not an end.

:class:`Steps` holds that conversion and needs no SB3, so it is tested everywhere;
:func:`vec_env` wraps it in SB3's ``VecEnv`` class when SB3 is installed.
"""

from __future__ import annotations

from typing import Any, Dict, List, Optional

import numpy as np

from .gym import NavVectorEnv


class Steps:
    """One ``NavVectorEnv`` stepped the way SB3's ``VecEnv`` returns steps."""

    def __init__(self, env: NavVectorEnv):
        self.env = env
        self.num_envs = env.num_envs

    def reset(self, seed: Optional[int] = None) -> np.ndarray:
        obs, _ = self.env.reset(seed=seed)
        return obs

    def step(self, actions) -> tuple:
        """``(obs, rewards, dones, infos)``: ``infos`` a list of one dict per environment."""
        a = np.asarray(actions, dtype=np.float64).reshape(self.num_envs, -1)
        obs, rew, term, trunc, info = self.env.step(a)
        dones = term | trunc
        infos: List[Dict[str, Any]] = []
        for j in range(self.num_envs):
            d: Dict[str, Any] = {"env_index": int(info["env_index"][j])}
            if "expert" in info:
                d["expert"] = info["expert"][j]
            if dones[j]:
                d["terminal_observation"] = info["final_obs"][j]
                d["TimeLimit.truncated"] = bool(trunc[j] and not term[j])
                d["outcome"] = info["final_info"][j]["outcome"]
            infos.append(d)
        return obs, rew.astype(np.float32), dones, infos


def vec_env(num_envs: int, seed: int = 0, density: str = "moderate", observation: str = "paper",
            config=None, reward: Optional[Dict[str, float]] = None, expert: Optional[str] = None,
            pool: Optional[int] = None, stepping: str = "adaptive"):
    """A stable-baselines3 ``VecEnv`` of ``num_envs`` environments (arguments as for
    ``NavVectorEnv``)."""
    try:
        from stable_baselines3.common.vec_env import VecEnv
    except ImportError as e:
        raise ImportError('fuzzypilot.sb3 needs stable-baselines3: pip install "./crates/pybind[rl]"') from e

    class NavSB3VecEnv(VecEnv):
        def __init__(self):
            self.steps = Steps(NavVectorEnv(num_envs, seed, density, observation, config,
                                            reward, expert, pool, stepping))
            env = self.steps.env
            super().__init__(num_envs, env.single_observation_space, env.single_action_space)
            self._actions = None

        def reset(self):
            # SB3 passes a seed through `seed()` before the reset that should use it.
            s = self._seeds[0] if getattr(self, "_seeds", None) else None
            if hasattr(self, "_reset_seeds"):
                self._reset_seeds()
            return self.steps.reset(seed=s)

        def step_async(self, actions):
            self._actions = actions

        def step_wait(self):
            return self.steps.step(self._actions)

        def close(self):
            pass

        def get_attr(self, attr_name, indices=None):
            return [getattr(self.steps.env, attr_name)] * len(self._get_indices(indices))

        def set_attr(self, attr_name, value, indices=None):
            setattr(self.steps.env, attr_name, value)

        def env_method(self, method_name, *args, indices=None, **kwargs):
            return [getattr(self.steps.env, method_name)(*args, **kwargs)
                    for _ in self._get_indices(indices)]

        def env_is_wrapped(self, wrapper_class, indices=None):
            return [False] * len(self._get_indices(indices))

    return NavSB3VecEnv()
