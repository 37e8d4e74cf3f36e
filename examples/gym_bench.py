"""Env-steps per second of fuzzypilot.gym with random actions on density `simple`, resets
included (docs/learning.md, docs/performance.md).

    python examples/gym_bench.py [--seconds S]
"""

import argparse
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
    a = ap.parse_args()
    rng = np.random.default_rng(0)
    print("| env | N | env-steps/s | episodes ended |")
    print("|---|---|---|---|")
    for n in (1, 64, 1024):
        r, e = rate(NavVectorEnv(n, density="simple"), n, a.seconds, rng)
        print(f"| NavVectorEnv | {n} | {r:,.0f} | {e} |")
    sync = gym.vector.SyncVectorEnv([lambda: NavEnv(density="simple") for _ in range(64)])
    r, e = rate(sync, 64, a.seconds, rng)
    print(f"| SyncVectorEnv(NavEnv) | 64 | {r:,.0f} | {e} |")
    # Processes by spawn, not fork: forking after rayon's threads exist deadlocks.
    make = [_make_env for _ in range(64)]
    asyn = gym.vector.AsyncVectorEnv(make, context="spawn")
    r, e = rate(asyn, 64, a.seconds, rng)
    asyn.close()
    print(f"| AsyncVectorEnv(NavEnv), spawn | 64 | {r:,.0f} | {e} |")


def _make_env():
    return NavEnv(density="simple")


if __name__ == "__main__":
    main()
