"""Sensitivity of Table 4 to what the paper leaves unsaid (docs/reproduction.md).

    python examples/sensitivity.py [--runs 300] [--seed 0] [--out sensitivity.md]

Each row is one study (FLC and APF on the same environments) with one assumption changed from
the defaults: the obstacle family, the start's and the targets' clearance, the clearance of the
route the generator guarantees, the stuck window and the sensor's field of view. Failure rates
come with Wilson 95 % intervals (from summary.json). The FLC and the APF fly the same
environments in each row, so the last column compares them flight by flight: McNemar's exact
p over the row's 900 environments, and which planner reached more.
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import fuzzypilot as fp
from fuzzypilot import stats

RECT = [[-500, -300], [500, -300], [500, 300], [-500, 300]]
HEPTAGON = [[-480, -120], [-250, -420], [180, -430], [470, -150], [420, 260], [60, 450], [-380, 300]]
SQUARE = [[-387.3, -387.3], [387.3, -387.3], [387.3, 387.3], [-387.3, 387.3]]  # the C's area


def family(*shapes) -> str:
    return "".join(f"[[generator.obstacle_types]]\nvertices = {s}\n" for s in shapes)


SETTINGS = [
    ("defaults (C, rectangle, heptagon; clearances 25 / 25 / 12.5 m; stuck 300 s; FOV ±90°)", ""),
    ("obstacle family: C replaced by a square of equal area", family(RECT, HEPTAGON, SQUARE)),
    ("obstacle family: rectangles only", family(RECT)),
    ("start clearance 100 m", "[generator]\nstart_clearance_m = 100.0\n"),
    ("target clearance 100 m", "[generator]\ntarget_clearance_m = 100.0\n"),
    ("route clearance 25 m (corridors >= 50 m)", "[generator]\nroute_clearance_m = 25.0\n"),
    ("route clearance 50 m (corridors >= 100 m)", "[generator]\nroute_clearance_m = 50.0\n"),
    ("stuck window 600 s", "[flight]\nstuck_window_s = 600.0\n"),
    ("stuck window 1200 s", "[flight]\nstuck_window_s = 1200.0\n"),
    ("field of view ±60°", "[uav]\nfov_half_deg = 60.0\n"),
    ("field of view ±180°", "[uav]\nfov_half_deg = 180.0\n"),
]


def cell(summary, planner, density) -> str:
    c = next(c for c in summary["cells"] if c["planner"] == planner and c["density"] == density)
    lo, hi = c["failure_ci95"]
    return f"{100 * c['failure_rate']:.1f} [{100 * lo:.0f}-{100 * hi:.0f}]"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    tmp = Path(tempfile.mkdtemp())
    lines = ["| setting | FLC simple | FLC moderate | FLC complex | APF simple | APF moderate | APF complex | FLC vs APF, all |",
             "|---|---|---|---|---|---|---|---|"]
    t0 = time.time()
    for k, (name, text) in enumerate(SETTINGS):
        cfg = tmp / f"s{k}.toml"
        cfg.write_text(text)
        st = fp.montecarlo(runs=a.runs, seed=a.seed, planners=["flc", "apf"], config=str(cfg))
        row = [cell(st.summary, p, d) for p in ("flc", "apf") for d in ("simple", "moderate", "complex")]
        m = stats.mcnemar(st.runs, "flc", "apf")
        better = "FLC" if m["n01"] > m["n10"] else "APF" if m["n10"] > m["n01"] else "even"
        row.append(f"p {m['p']:.2g} ({better})")
        lines.append(f"| {name} | " + " | ".join(row) + " |")
        print(lines[-1], flush=True)
    text = "\n".join(lines) + f"\n\n{a.runs} environments per density, seed {a.seed}; {time.time() - t0:.0f} s.\n"
    if a.out:
        Path(a.out).write_text(text)
    print(text)


if __name__ == "__main__":
    main()
