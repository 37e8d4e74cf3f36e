"""One planner under several configs on the same environments, compared flight by flight.

    python examples/paired.py [--planner flc] [--runs 300] [--seed 0] default examples/tuned_flc.toml ...

Each config (a TOML path, or `default` for none) flies the planner over the same environments,
so long as the configs leave the generator alone; the first config is the reference. Per
density and over all: each config's failure rate and McNemar's exact p against the reference
(`+b -f`: flights it broke and fixed). A config that changes the generator flies other
environments: the script refuses to pair those and says so.
"""

from __future__ import annotations

import argparse

import fuzzypilot as fp
from fuzzypilot import stats

DENSITIES = ("simple", "moderate", "complex")


def outcomes(df):
    """(density, env_index) -> (failed, what identifies the world: its obstacle area and its
    optimal route's length)."""
    return {(d, int(i)): (o != "reached", (a, l)) for d, i, o, a, l in
            zip(df.density, df.env_index, df.outcome, df.obstacle_area_frac, df.optimal_length_m)}


def compare(ref: dict, now: dict, density=None) -> str:
    """The failure rate under a config, and McNemar's test against the first config."""
    reached = lambda o: {k: not v[0] for k, v in o.items() if density is None or k[0] == density}  # noqa: E731
    r = stats.compare_outcomes(reached(ref), reached(now))
    return f"{100 * r['fail_b']:.1f} (+{r['n01']} -{r['n10']}, p {r['p']:.2g})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("configs", nargs="+", help="TOML files, or `default`")
    ap.add_argument("--planner", default="flc")
    ap.add_argument("--runs", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    lines = ["| config | " + " | ".join((*DENSITIES, "all")) + " |", "|---" * 5 + "|"]
    ref = None
    for c in a.configs:
        cfg = None if c == "default" else c
        df = fp.montecarlo(runs=a.runs, seed=a.seed, planners=[a.planner], config=cfg).runs
        now = outcomes(df)
        if ref is None:
            ref = now
            row = []
            for d in (*DENSITIES, None):
                f = [v[0] for k, v in now.items() if d is None or k[0] == d]
                row.append(f"{100 * sum(f) / len(f):.1f}")
        else:
            if any(ref[k][1] != now[k][1] for k in now):
                raise SystemExit(f"{c} flies other environments than {a.configs[0]}: not paired")
            row = [compare(ref, now, d) for d in (*DENSITIES, None)]
        lines.append(f"| {c} | " + " | ".join(row) + " |")
    print("\n".join(lines))
    print(f"\n{a.planner}, {a.runs} environments per density, seed {a.seed}; failures in %, "
          f"McNemar's exact p against {a.configs[0]}.")


if __name__ == "__main__":
    main()
