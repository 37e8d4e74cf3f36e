"""fuzzypilot.gym (issue 27): gymnasium's checker passes, the vector contract holds (spaces,
same-step autoreset, seeding whatever the thread count), following the FLC expert replays
the study's FLC flight, and bad input is a clear error naming it."""

import subprocess
import sys

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import fuzzypilot as fp  # noqa: E402
from fuzzypilot.gym import NavEnv, NavVectorEnv, expert  # noqa: E402


@pytest.mark.parametrize("observation", ["paper", "rays:16", "patch:4"])
def test_gymnasium_check_env_passes(observation):
    from gymnasium.utils.env_checker import check_env

    check_env(NavEnv(seed=1, density="simple", observation=observation), skip_render_check=True)


@pytest.mark.parametrize("observation, width", [("paper", 6), ("rays:9", 13), ("patch:3", 53)])
def test_the_vector_contract_holds(observation, width):
    v = NavVectorEnv(4, seed=2, density="simple", observation=observation)
    assert v.metadata["autoreset_mode"] == gym.vector.AutoresetMode.SAME_STEP
    assert v.observation_space.shape == (4, width) and v.action_space.shape == (4, 2)
    obs, info = v.reset(seed=2)
    assert obs.dtype == np.float64 and obs in v.observation_space
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(3000):
        obs, rew, term, trunc, info = v.step(rng.uniform(-1, 1, (4, 2)))
        assert obs in v.observation_space and rew.shape == (4,)
        done = term | trunc
        if done.any():
            ended += int(done.sum())
            for j in np.flatnonzero(done):
                assert info["final_obs"][j] in v.single_observation_space
                assert info["final_info"][j]["outcome"] in ("reached", "collision", "timeout", "stuck")
                # Environment j flies the study's environments j, j + 4, ...
                assert info["env_index"][j] == info["final_info"][j]["env_index"] + 4
    assert ended > 0


def test_a_pool_cycles_through_its_environments_generated_once():
    # 4 environments over a pool of 6: episode k flies study environment k mod 6, whose first
    # observation is that of the study's environment k mod 6 every time it starts.
    v = NavVectorEnv(4, seed=2, density="simple", pool=6)
    assert v.pool == 6
    first = dict(enumerate(NavVectorEnv(6, seed=2, density="simple").reset()[0]))
    obs, _ = v.reset()
    for j in range(4):
        np.testing.assert_array_equal(obs[j], first[j])
    # Circling at full speed and turn: the stuck rule ends every episode in a few thousand
    # steps.
    circle = np.ones((4, 2))
    starts = 0
    for _ in range(20000):
        obs, rew, term, trunc, info = v.step(circle)
        for j in np.flatnonzero(term | trunc):
            e = info["env_index"][j]
            assert e == (info["final_info"][j]["env_index"] + 4) % 6
            np.testing.assert_array_equal(obs[j], first[e])
            starts += 1
    assert starts > 6 and v._b.generated == 6
    with pytest.raises(fp.ParameterError, match="pool must hold at least 1"):
        NavVectorEnv(2, pool=0)


def rollout(n, seed, steps=400, stepping="adaptive"):
    v = NavVectorEnv(n, seed=seed, density="moderate", stepping=stepping)
    v.reset(seed=seed)
    out = []
    for k in range(steps):
        a = np.stack([np.sin(np.arange(n) + k * 0.1), np.cos(np.arange(n) * 0.5 + k * 0.05)], axis=1)
        out.append(v.step(a)[:2])
    return out


def test_the_same_seed_gives_the_same_rollouts():
    a, b = rollout(64, 5), rollout(64, 5)
    for (o1, r1), (o2, r2) in zip(a, b):
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(r1, r2)
    assert not np.array_equal(rollout(2, 6, 50)[-1][0], rollout(2, 5, 50)[-1][0])


def test_every_stepping_gives_the_same_rollouts():
    # On the calling thread, across the lanes, or whichever the batch times faster.
    want = rollout(64, 5, 150, "serial")
    for way in ("parallel", "adaptive"):
        for (o1, r1), (o2, r2) in zip(want, rollout(64, 5, 150, way)):
            np.testing.assert_array_equal(o1, o2)
            np.testing.assert_array_equal(r1, r2)


def test_following_the_flc_expert_replays_the_studys_flc_flight():
    env = NavEnv(seed=4, density="moderate", expert="flc")
    obs, info = env.reset()
    pi = expert("flc")
    steps = 0
    while True:
        obs, rew, term, trunc, info = env.step(pi(obs, info))
        steps += 1
        if term or trunc:
            break
    runs = fp.montecarlo(runs=1, seed=4, densities=["moderate"], planners=["flc"]).runs
    row = runs[runs["planner"] == "flc"].iloc[0]
    assert info["outcome"] == row["outcome"] and steps == row["steps"]
    # The next episode is the study's environment 1.
    obs, info = env.reset()
    assert obs in env.observation_space


def test_bad_input_is_named():
    v = NavVectorEnv(2, seed=1, density="simple")
    v.reset()
    with pytest.raises(fp.ParameterError, match=r"action \[0, 1\] is NaN"):
        v.step(np.array([[0.0, np.nan], [0.0, 0.0]]))
    with pytest.raises(fp.ParameterError, match=r"is inf"):
        v.step(np.array([[np.inf, 0.0], [0.0, 0.0]]))
    with pytest.raises(ValueError, match=r"shape \(2, 2\)"):
        v.step(np.zeros((3, 2)))
    with pytest.raises(fp.ParameterError, match="unknown observation `lidar`"):
        NavVectorEnv(2, observation="lidar")
    with pytest.raises(fp.ParameterError, match="unknown observation `rays:1`"):
        NavVectorEnv(2, observation="rays:1")
    with pytest.raises(fp.ParameterError, match="unknown reward key `speed`"):
        NavVectorEnv(2, reward={"speed": 1.0})
    with pytest.raises(fp.ParameterError, match="not an expert"):
        NavVectorEnv(2, expert="optimal")
    with pytest.raises(fp.ParameterError, match="unknown planner `rrt`"):
        NavVectorEnv(2, expert="rrt")
    with pytest.raises(fp.ParameterError, match=r"unknown stepping `threads` \(adaptive, serial or parallel\)"):
        NavVectorEnv(2, stepping="threads")


def test_fuzzypilot_does_not_import_gymnasium():
    code = "import sys, fuzzypilot; print('gymnasium' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


def test_evaluate_scores_an_expert_and_a_callable_like_the_study():
    from fuzzypilot.gym import evaluate

    flc = fp.montecarlo(runs=3, seed=4, densities=["simple"], planners=["flc", "optimal"]).runs
    flc = flc[flc["planner"] == "flc"].reset_index(drop=True)
    cols = ["env_index", "outcome", "distance_m", "steps", "optimality", "failure_mode"]
    # An expert is flown by Rust: its rows are the FLC's.
    res = evaluate(expert("flc"), runs=3, seed=4, densities=["simple"])
    pol = res.runs[res.runs["planner"] == "policy"].reset_index(drop=True)
    assert pol[cols].equals(flc[cols])
    assert "policy" in res.tables and set(res.runs["planner"]) == {"optimal", "policy"}
    # A callable that follows the FLC expert through the action space flies the same flights.
    follow = evaluate(lambda obs, info: info["expert"], runs=3, seed=4, densities=["simple"],
                      num_envs=2, expert="flc")
    got = follow.runs[follow.runs["planner"] == "policy"].reset_index(drop=True)
    assert list(got["env_index"]) == [0, 1, 2]
    assert list(got["outcome"]) == list(flc["outcome"]) and list(got["steps"]) == list(flc["steps"])
    np.testing.assert_allclose(got["distance_m"], flc["distance_m"], rtol=1e-9)
    # Random actions are scored too, with the study's failure modes.
    rng = np.random.default_rng(1)
    rand = evaluate(lambda obs, info: rng.uniform(-1, 1, (len(obs), 2)), runs=2, seed=4,
                    densities=["simple"], num_envs=2)
    r = rand.runs[rand.runs["planner"] == "policy"]
    assert len(r) == 2
    failed = r[r["outcome"] != "reached"]
    assert (failed["failure_mode"].astype(str) != "").all()
