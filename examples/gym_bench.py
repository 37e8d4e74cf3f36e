"""Env-steps per second of fuzzypilot.gym with random actions on density `simple`, resets
included (docs/learning.md, docs/performance.md).

    python examples/gym_bench.py [--seconds S] [--pool M] [--no-async] [--rounds R]

With ``--pool M`` every environment (the vector's and each ``NavEnv``) cycles through the
study's first ``M`` environments, each generated once, so that resets cost no generation.
With ``--rounds R`` the vector's three sizes and ``SyncVectorEnv`` are measured in turn, R
times over the same environments, and each round's ratio at N = 64 is printed, then the
medians and ranges: on a machine whose speed drifts, only rates measured side by side
compare.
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
    ap.add_argument("--rounds", type=int, default=1, help="measure the vector and SyncVectorEnv side by side this many times")
    a = ap.parse_args()
    rng = np.random.default_rng(0)
    if a.rounds > 1:
        rounds(a, rng)
        return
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


def rounds(a, rng):
    """The vector at N = 1, 64 and 1024 and SyncVectorEnv at 64, measured in turn each round."""
    sizes = (1, 64, 1024)
    envs = {n: NavVectorEnv(n, density="simple", pool=a.pool) for n in sizes}
    sync = gym.vector.SyncVectorEnv([functools.partial(_make_env, a.pool) for _ in range(64)])
    rows = []
    print("| round | N = 1 | N = 64 | N = 1024 | SyncVectorEnv, 64 | N = 64 / Sync |")
    print("|---|---|---|---|---|---|")
    for k in range(a.rounds):
        r = [rate(envs[n], n, a.seconds, rng)[0] for n in sizes]
        r.append(rate(sync, 64, a.seconds, rng)[0])
        r.append(r[1] / r[3])
        rows.append(r)
        print(f"| {k + 1} | " + " | ".join(f"{v:,.0f}" for v in r[:4]) + f" | {r[4]:.1f} |")
    cols = np.array(rows).T
    print("| median | " + " | ".join(f"{np.median(c):,.0f}" for c in cols[:4])
          + f" | {np.median(cols[4]):.1f} |")
    print("| range | " + " | ".join(f"{c.min():,.0f}-{c.max():,.0f}" for c in cols[:4])
          + f" | {cols[4].min():.1f}-{cols[4].max():.1f} |")


def _make_env(pool):
    return NavEnv(density="simple", pool=pool)


if __name__ == "__main__":
    main()
