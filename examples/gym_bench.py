"""Env-steps per second of fuzzypilot.gym with random actions on density `simple`, resets
included (docs/learning.md, docs/performance.md).

    python examples/gym_bench.py [--seconds S] [--pool M] [--no-async]

With ``--pool M`` every environment (the vector's and each ``NavEnv``) cycles through the
study's first ``M`` environments, each generated once, so that resets cost no generation.
"""

import argparse
import functools
import time

import numpy as np
import gymnasium as gym

from fuzzypilot.gym import NavEnv, NavVectorEnv


def rate(env, n, seconds, rng):
    env.reset(seed=0)
    steps, t0 = 0, time.perf_counter()
    ends = 0
    while time.perf_counter() - t0 < seconds:
        _, _, term, trunc, _ = env.step(rng.uniform(-1, 1, (n, 2)))
        steps += n
        ends += int(np.sum(term | trunc))
    dt = time.perf_counter() - t0
    return steps / dt, ends


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--pool", type=int, default=None)
    ap.add_argument("--no-async", action="store_true", help="skip AsyncVectorEnv (its 64 processes are slow to start)")
    a = ap.parse_args()
    rng = np.random.default_rng(0)
    print("| env | N | env-steps/s | episodes ended |")
    print("|---|---|---|---|")
    for n in (1, 64, 1024):
        r, e = rate(NavVectorEnv(n, density="simple", pool=a.pool), n, a.seconds, rng)
        print(f"| NavVectorEnv | {n} | {r:,.0f} | {e} |")
    make = [functools.partial(_make_env, a.pool) for _ in range(64)]
    sync = gym.vector.SyncVectorEnv(make)
    r, e = rate(sync, 64, a.seconds, rng)
    print(f"| SyncVectorEnv(NavEnv) | 64 | {r:,.0f} | {e} |")
    if a.no_async:
        return
    # Processes by spawn, not fork: forking after rayon's threads exist deadlocks.
    asyn = gym.vector.AsyncVectorEnv(make, context="spawn")
    r, e = rate(asyn, 64, a.seconds, rng)
    asyn.close()
    print(f"| AsyncVectorEnv(NavEnv), spawn | 64 | {r:,.0f} | {e} |")


def _make_env(pool):
    return NavEnv(density="simple", pool=pool)


if __name__ == "__main__":
    main()
