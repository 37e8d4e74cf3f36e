"""Are the traps real? The failures flown again with no stuck rule and a 3-hour limit
(docs/reproduction.md, issue 26).

    python examples/traps.py [--runs 300] [--seed 5000]

Flies the FLC and the APF twice over the same environments: with the study's rules, and with
the stuck window and the time limit both at 3 hours (`examples/traps.toml`), so that nothing
ends a flight before then but the target or a collision. Flights that reached their target
under the study's rules are the same flights either way (checked); each failure is followed
into the long flight, by its failure mode.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import pandas as pd

import fuzzypilot as fp

HERE = Path(__file__).resolve().parent


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=300)
    ap.add_argument("--seed", type=int, default=5000)
    a = ap.parse_args()
    kw = dict(runs=a.runs, seed=a.seed, planners=["flc", "apf"])
    short = fp.montecarlo(**kw).runs
    long = fp.montecarlo(config=str(HERE / "traps.toml"), **kw).runs
    m = short.merge(long, on=["density", "env_index", "planner"], suffixes=("", "_3h"))
    reached = m[m.outcome == "reached"]
    assert (reached.outcome_3h == "reached").all() and (reached.steps == reached.steps_3h).all()
    for p in ("flc", "apf"):
        f = m[(m.planner == p) & (m.outcome != "reached")]
        t = pd.crosstab(f.failure_mode, f.outcome_3h, margins=True, margins_name="all")
        arrived = f[f.outcome_3h == "reached"]
        when = (f" (median {arrived.time_s_3h.median():.0f} s, latest {arrived.time_s_3h.max():.0f} s)"
                if len(arrived) else "")
        print(f"\n{p.upper()}: {len(f)} failures of {len(m[m.planner == p])} flights; "
              f"after 3 hours {len(arrived)} arrived{when}\n")
        print(t.to_string())


if __name__ == "__main__":
    main()
