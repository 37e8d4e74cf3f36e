"""Env-steps per second of fuzzypilot.gym with random actions on density `simple`, resets
included (docs/learning.md, docs/performance.md).

    python examples/gym_bench.py [--seconds S] [--pool M] [--no-async] [--rounds R]
                                 [--pairs K --slice T] [--ways R]

With ``--pool M`` every environment (the vector's and each ``NavEnv``) cycles through the
study's first ``M`` environments, each generated once, so that resets cost no generation.
With ``--rounds R`` the vector's three sizes and ``SyncVectorEnv`` are measured in turn, R
times over the same environments, and each round's ratio at N = 64 is printed, then the
medians and ranges: on a machine whose speed drifts, only rates measured side by side
compare.
With ``--pairs K`` the vector at N = 64 and ``SyncVectorEnv`` over 64 ``NavEnv`` take turns
in slices of ``--slice T`` seconds (0.25 by default), K slices each; the environments go on
from slice to slice (one reset each, at the start). Each pair's ratio is printed, then the
medians and quartiles: on this VM, whose speed changes within seconds, rounds of several
seconds each way put different machine speeds into one ratio, and slices a quarter of a
second long mostly do not.
With ``--ways R`` the vector at N = 1024 steps serially, in parallel and adaptively in turn
(``stepping=``), R rounds of ``--seconds`` each way: the adaptive way should match the
faster of the other two.
"""

import argparse
import functools
import time

import numpy as np
import gymnasium as gym

from fuzzypilot.gym import NavEnv, NavVectorEnv


def rate(env, n, seconds, rng, reset=True):
    if reset:
        env.reset(seed=0)
    steps, t0 = 0, time.perf_counter()
    ends = 0
    while time.perf_counter() - t0 < seconds:
        _, _, term, trunc, _ = env.step(rng.uniform(-1, 1, (n, 2)))
        steps += n
        # count_nonzero, not np.sum: the same count in 1.2 µs instead of 5.5 µs, a tenth of a
        # step of 64 that the benchmark charged to the environment (docs/performance.md).
        ends += np.count_nonzero(term | trunc)
    dt = time.perf_counter() - t0
    return steps / dt, ends


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--pool", type=int, default=None)
    ap.add_argument("--no-async", action="store_true", help="skip AsyncVectorEnv (its 64 processes are slow to start)")
    ap.add_argument("--rounds", type=int, default=1, help="measure the vector and SyncVectorEnv side by side this many times")
    ap.add_argument("--pairs", type=int, default=0, help="alternate the vector and SyncVectorEnv in this many short slices each")
    ap.add_argument("--slice", type=float, default=0.25, help="seconds of a slice of --pairs")
    ap.add_argument("--ways", type=int, default=0, help="rounds of the three stepping ways at N = 1024")
    a = ap.parse_args()
    rng = np.random.default_rng(0)
    if a.ways > 0:
        ways(a, rng)
        return
    if a.pairs > 0:
        pairs(a, rng)
        return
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


def pairs(a, rng):
    """N = 64 against SyncVectorEnv over 64 NavEnv, in alternating slices."""
    vec = NavVectorEnv(64, density="simple", pool=a.pool)
    sync = gym.vector.SyncVectorEnv([functools.partial(_make_env, a.pool) for _ in range(64)])
    for e in (vec, sync):
        e.reset(seed=0)
        rate(e, 64, 1.0, rng, reset=False)  # warm: the pools, the caches
    rows = []
    print("| pair | N = 64 | SyncVectorEnv, 64 | N = 64 / Sync |")
    print("|---|---|---|---|")
    for k in range(a.pairs):
        r64 = rate(vec, 64, a.slice, rng, reset=False)[0]
        rs = rate(sync, 64, a.slice, rng, reset=False)[0]
        rows.append((r64, rs, r64 / rs))
        print(f"| {k + 1} | {r64:,.0f} | {rs:,.0f} | {r64 / rs:.1f} |")
    cols = np.array(rows).T
    q = [np.percentile(c, [25, 50, 75]) for c in cols]
    print(f"| median | {q[0][1]:,.0f} | {q[1][1]:,.0f} | {q[2][1]:.1f} |")
    print(f"| quartiles | {q[0][0]:,.0f}-{q[0][2]:,.0f} | {q[1][0]:,.0f}-{q[1][2]:,.0f} | "
          f"{q[2][0]:.1f}-{q[2][2]:.1f} |")
    print(f"pairs at 20x or more: {int(np.sum(cols[2] >= 20))} of {a.pairs}")


def ways(a, rng):
    """The vector at N = 1024 stepped each way in turn, over the same environments."""
    names = ("serial", "parallel", "adaptive")
    envs = {w: NavVectorEnv(1024, density="simple", pool=a.pool, stepping=w) for w in names}
    for e in envs.values():
        e.reset(seed=0)
    print("| round | " + " | ".join(names) + " |")
    print("|---|---|---|---|")
    for k in range(a.ways):
        r = [rate(envs[w], 1024, a.seconds, rng, reset=False)[0] for w in names]
        print(f"| {k + 1} | " + " | ".join(f"{v:,.0f}" for v in r) + " |")


def _make_env(pool):
    return NavEnv(density="simple", pool=pool)


if __name__ == "__main__":
    main()
