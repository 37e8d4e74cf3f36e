"""Gymnasium environments over the study's worlds (docs/learning.md).

``pip install "./crates/pybind[gym]"`` installs gymnasium; nothing else in fuzzypilot needs
it. Environment ``j`` of a ``NavVectorEnv`` of ``num_envs`` flies the study's environments
``j, j + num_envs, ...`` of ``density`` and master ``seed``, byte for byte, under the study's
``config`` TOML (moving obstacles, noise, vehicle...) and judged by the study's rules:
``terminated`` on reaching the target or a collision, ``truncated`` on the time limit or the
stuck rule. A step of all environments is one call into Rust, without the GIL, on the
calling thread or across the batch's own helper threads (as many in all as rayon's threads,
spinning 200 µs between steps before they sleep), whichever the batch has timed faster lately.

Observation ``"paper"``: the FLC's four inputs (nearest remembered obstacle in view:
distance m and bearing deg; target distance m and bearing deg), the speed (m/s) and the
heading (deg). ``"rays:K"``: ``K`` range rays over the sensor's field of view (right to left,
each the distance to the first remembered obstacle cell it meets, ``r_s`` when none), then
the target's distance and bearing, the speed and the heading. Action: ``[heading change, speed]`` in [-1, 1], mapped to ±θ_max per step and
to [v_min, v_max]; finite values outside [-1, 1] are clipped, NaN and infinities refused.

``pool=M`` makes episode ``k`` of the batch fly study environment ``k mod M`` instead, each
generated once, when first flown, and kept (about 2.3 MB a world): a reset then costs no
generation, the way a fixed set of training levels works. The rollouts are those of the
study's environments ``0 .. M-1``, byte for byte.

Autoreset: same step (``gymnasium.vector.AutoresetMode.SAME_STEP``). An environment whose
episode ends returns its next episode's first observation, with the final observation in
``info["final_obs"]`` and the final info in ``info["final_info"]``. Most learning libraries
expect this, and it needs no extra step with a dummy action.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Dict, Optional, Union

import numpy as np

try:
    import gymnasium as gym
    from gymnasium import spaces
    from gymnasium.vector.utils import batch_space
except ImportError as e:  # pragma: no cover - exercised without the extra
    raise ImportError('fuzzypilot.gym needs gymnasium: pip install "./crates/pybind[gym]"') from e

from . import _core

_OUTCOMES = tuple(_core.gym_outcomes())
PathLike = Union[str, Path]


class NavVectorEnv(gym.vector.VectorEnv):
    """``num_envs`` environments stepped together in Rust (see the module's docs).

    ``expert`` (a planner name such as ``"flc"``, ``"apf"`` or ``"vfh"``) puts that planner's
    action for each environment's current observation in ``info["expert"]``. ``pool=M``
    cycles the episodes through the study's first ``M`` environments, generated once.
    ``stepping`` is ``"adaptive"`` (timed, the faster way), ``"serial"`` (the calling thread
    only: no helper threads, say when several processes share the cores) or ``"parallel"``;
    the rollouts are the same every way.
    """

    metadata = {"autoreset_mode": gym.vector.AutoresetMode.SAME_STEP}

    def __init__(self, num_envs: int, seed: int = 0, density: str = "moderate",
                 observation: str = "paper", config: Optional[PathLike] = None,
                 reward: Optional[Dict[str, float]] = None, expert: Optional[str] = None,
                 pool: Optional[int] = None, stepping: str = "adaptive"):
        self._b = _core.NavBatch(int(num_envs), int(seed), density, observation,
                                 None if config is None else str(config), reward, expert,
                                 None if pool is None else int(pool))
        self._b.set_stepping(stepping)
        self.num_envs = int(num_envs)
        self.pool = self._b.pool
        self._expert = expert
        low, high = self._b.obs_bounds()
        self.single_observation_space = spaces.Box(low, high, dtype=np.float64)
        self.single_action_space = spaces.Box(-1.0, 1.0, (2,), dtype=np.float64)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        n, m = self.num_envs, self._b.obs_len
        self._obs = np.zeros((n, m))
        self._final = np.zeros((n, m))
        self._rew = np.zeros(n)
        self._term = np.zeros(n, dtype=bool)
        self._trunc = np.zeros(n, dtype=bool)
        self._flown = np.zeros(n, dtype=np.int64)
        self._index = np.zeros(n, dtype=np.int64)
        self._ended = 0
        self._outcome = np.full(n, -1, dtype=np.int8)

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        self._b.reset(self._obs, seed)
        return self._obs.copy(), self._info(False)

    def step(self, actions):
        a = np.ascontiguousarray(actions, dtype=np.float64)
        if a.shape != (self.num_envs, 2):
            raise ValueError(f"actions must have shape ({self.num_envs}, 2), got {a.shape}")
        self._ended = self._b.step(a, self._obs, self._final, self._rew, self._term,
                                   self._trunc, self._flown, self._index, self._outcome)
        return (self._obs.copy(), self._rew.copy(), self._term.copy(), self._trunc.copy(),
                self._info(True))

    def _info(self, stepped: bool) -> Dict[str, Any]:
        info: Dict[str, Any] = {}
        if self._expert is not None:
            e = np.zeros((self.num_envs, 2))
            self._b.expert_actions(e)
            info["expert"] = e
        if not stepped:
            return info
        # The study environment each returned observation belongs to (Rust's: after an
        # episode ends, the next one's).
        info["env_index"] = self._index.copy()
        if self._ended:
            done = self._outcome >= 0
            final = np.empty(self.num_envs, dtype=object)
            finfo = np.empty(self.num_envs, dtype=object)
            for j in np.flatnonzero(done):
                final[j] = self._final[j].copy()
                finfo[j] = {"outcome": _OUTCOMES[self._outcome[j]], "env_index": int(self._flown[j])}
            info["final_obs"], info["_final_obs"] = final, done
            info["final_info"], info["_final_info"] = finfo, done
        return info


class NavEnv(gym.Env):
    """One environment: successive episodes fly the study's environments 0, 1, 2, ... of
    ``density`` and ``seed`` (``reset(seed=S)`` starts again at environment 0 of seed S);
    with ``pool=M``, the environments 0 .. M-1 in turn, each generated once."""

    metadata = {"render_modes": []}

    def __init__(self, seed: int = 0, density: str = "moderate", observation: str = "paper",
                 config: Optional[PathLike] = None, reward: Optional[Dict[str, float]] = None,
                 expert: Optional[str] = None, pool: Optional[int] = None):
        self._v = NavVectorEnv(1, seed, density, observation, config, reward, expert, pool)
        self.observation_space = self._v.single_observation_space
        self.action_space = self._v.single_action_space
        self._next: Optional[tuple] = None

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        if seed is None and self._next is not None:
            # The batch has already started the next environment.
            obs, info = self._next
            self._next = None
            return obs, info
        obs, info = self._v.reset(seed=seed)
        return obs[0], self._one(info)

    def step(self, action):
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (2,):
            raise ValueError(f"action must have shape (2,), got {a.shape}")
        obs, rew, term, trunc, info = self._v.step(a[None, :])
        if term[0] or trunc[0]:
            self._next = (obs[0], self._one({k: v for k, v in info.items() if k == "expert"}))
            final = dict(info["final_info"][0])
            if "expert" in info:
                final["expert"] = info["expert"][0]
            return info["final_obs"][0], float(rew[0]), bool(term[0]), bool(trunc[0]), final
        return obs[0], float(rew[0]), False, False, self._one(info)

    @staticmethod
    def _one(info: Dict[str, Any]) -> Dict[str, Any]:
        out: Dict[str, Any] = {}
        if "expert" in info:
            out["expert"] = info["expert"][0]
        if "env_index" in info:
            out["env_index"] = int(info["env_index"][0])
        return out


def evaluate(policy, runs: int = 300, seed: int = 0, densities=None,
             config: Optional[PathLike] = None, num_envs: int = 64, expert: Optional[str] = None):
    """Scores ``policy`` like a planner over the study's environments: ``runs`` per density of
    master ``seed``, with the optimal reference. Returns a ``StudyResult`` (the runs table,
    the summary, the printed tables) whose rows carry planner name ``policy``.

    An :func:`expert` is flown by Rust directly, so its rows are the planner's own. Any other
    callable ``policy(obs, info) -> actions`` is given batches from a ``NavVectorEnv`` of
    ``num_envs`` environments (with ``expert=`` in ``info["expert"]`` when asked) and its
    actions go through the action space.
    """
    import fuzzypilot as fp

    densities = list(densities) if densities is not None else list(_core.densities())
    ref = fp.montecarlo(runs=runs, seed=seed, planners=["optimal"] + (
        [policy.planner] if isinstance(policy, Expert) else []), densities=densities, config=config)
    tables = [ref.runs] if isinstance(ref.runs, dict) else [{k: np.asarray(ref.runs[k]) for k in ref.runs}]
    table = tables[0]
    if isinstance(policy, Expert):
        table["planner"] = np.array(["policy" if p == policy.planner else p for p in table["planner"]],
                                    dtype=object)
        parts = [table]
    else:
        parts = [table]
        for d in densities:
            env = NavVectorEnv(min(num_envs, runs), seed, d, config=config, expert=expert)
            env._b.score(env._obs)
            obs, info = env._obs.copy(), env._info(False)
            while env._b.finished(runs) < runs:
                obs, _, _, _, info = env.step(policy(obs, info))
            parts.append(env._b.take_rows(runs))
    cols = {k: np.concatenate([np.asarray(p[k], dtype=object if k in _TEXT else None) for p in parts])
            for k in table}
    cols = _core.sort_runs(cols)
    summary, text = _core.summarize_runs(cols, seed, runs)
    import json

    runs_table = cols
    try:
        import pandas as pd

        runs_table = pd.DataFrame(cols)
    except ImportError:  # pragma: no cover
        pass
    return fp.StudyResult(runs=runs_table, summary=json.loads(summary), tables=text,
                          config=None if config is None else str(config))


_TEXT = ("density", "planner", "outcome", "failure_mode")


class Expert:
    """A planner as a policy for ``NavVectorEnv(expert=...)``: its action is in
    ``info["expert"]`` (``expert("flc")``)."""

    def __init__(self, planner: str):
        self.planner = planner

    def __call__(self, obs, info):
        return info["expert"]

    def __repr__(self):
        return f"expert({self.planner!r})"


def expert(planner: str) -> Expert:
    """The planner ``planner`` (flc, apf, dwa, vfh, tangentbug, orca) as a policy."""
    return Expert(planner)
