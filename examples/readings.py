"""The paper's literal readings of the memory and the APF, and "rules or memory?"
(docs/reproduction.md, issue 26).

    python examples/readings.py [--runs 300] [--seed 5000] [--out readings.md]

Each row is one study of the FLC and the APF with one opt-in key set. The worlds do not change,
so every row is compared with the defaults flight by flight: McNemar's exact p of the planner's
failures against its own at the defaults, on the same environments.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import fuzzypilot as fp
from fuzzypilot import stats

DENSITIES = ("simple", "moderate", "complex")
SETTINGS = [
    ("defaults", ""),
    ("FLC without memory (`[flc] obstacles = \"view\"`)", "[flc]\nobstacles = \"view\"\n"),
    ("memory without redefinition (`[memory] redefinition = \"off\"`)", "[memory]\nredefinition = \"off\"\n"),
    ("chained redefinition (`[memory] redefinition = \"chained\"`)", "[memory]\nredefinition = \"chained\"\n"),
    ("APF with the FLC's memory (`[apf] memory = true`)", "[apf]\nmemory = true\n"),
    ("APF, nearest cell per obstacle, k_rep 3000", "[apf]\nrepulsion = \"nearest_per_obstacle\"\nk_rep = 3000.0\n"),
    ("APF, both", "[apf]\nmemory = true\nrepulsion = \"nearest_per_obstacle\"\nk_rep = 3000.0\n"),
]


def outcomes(df, planner):
    d = df[df.planner == planner]
    return {(a, int(i)): o != "reached" for a, i, o in zip(d.density, d.env_index, d.outcome)}


def cell(base, now, density) -> str:
    """The failure rate with the setting, and McNemar's test against the defaults."""
    reached = lambda f: {k: not v for k, v in f.items() if k[0] == density}  # noqa: E731
    r = stats.compare_outcomes(reached(base), reached(now))
    if r["n01"] == r["n10"] == 0:  # the setting fixed (n10) and broke (n01) nothing
        return f"{100 * r['fail_b']:.1f}"
    return f"{100 * r['fail_b']:.1f} (+{r['n01']} -{r['n10']}, p {r['p']:.2g})"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=300)
    ap.add_argument("--seed", type=int, default=5000)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    tmp = Path(tempfile.mkdtemp())
    head = " | ".join(f"{p.upper()} {d}" for p in ("flc", "apf") for d in DENSITIES)
    lines = [f"| setting | {head} |", "|---" * 7 + "|"]
    base = None
    t0 = time.time()
    for k, (name, text) in enumerate(SETTINGS):
        cfg = tmp / f"r{k}.toml"
        cfg.write_text(text)
        df = fp.montecarlo(runs=a.runs, seed=a.seed, planners=["flc", "apf"], config=str(cfg)).runs
        now = {p: outcomes(df, p) for p in ("flc", "apf")}
        base = base or now
        row = [cell(base[p], now[p], d) for p in ("flc", "apf") for d in DENSITIES]
        lines.append(f"| {name} | " + " | ".join(row) + " |")
        print(lines[-1], flush=True)
    text = ("\n".join(lines) + f"\n\nFailures in %, {a.runs} environments per density, seed {a.seed}; "
            "(+b -f, p): flights the setting broke and fixed against the defaults, McNemar's "
            f"exact p. {time.time() - t0:.0f} s.\n")
    if a.out:
        Path(a.out).write_text(text)
    print(text)


if __name__ == "__main__":
    main()
