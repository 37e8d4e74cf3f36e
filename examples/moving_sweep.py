"""Success against threat speed per planner (docs/moving.md): examples/moving_crossing.toml
at one threat speed per point, the same environments at every speed.

    python examples/moving_sweep.py [OUT_DIR (default docs/img)] [--runs N] [--seed S]
"""

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np

import fuzzypilot as fp

ROOT = Path(__file__).resolve().parents[1]
PLANNERS = ["flc", "apf", "dwa", "vfh", "tangentbug", "orca"]
SPEEDS = [1.0, 2.0, 4.0, 6.0, 8.0, 10.0, 12.0]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out", nargs="?", default=str(ROOT / "docs/img"))
    ap.add_argument("--runs", type=int, default=50)
    ap.add_argument("--seed", type=int, default=7000)
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    base = (ROOT / "examples/moving_crossing.toml").read_text()
    t0 = time.time()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for v in SPEEDS:
            cfg = Path(tmp) / f"v{v}.toml"
            cfg.write_text(base.replace("speed_mps = [2.0, 8.0]", f"speed_mps = [{v}, {v}]"))
            runs = fp.montecarlo(runs=a.runs, seed=a.seed, planners=PLANNERS + ["optimal"], config=cfg).runs
            for p in PLANNERS:
                sel = runs[runs["planner"] == p]
                ok = float((sel["outcome"] == "reached").mean())
                hit = float((sel["failure_mode"] == "moving").mean())
                rows.append((v, p, ok, hit, len(sel)))
    with open(out / "moving_sweep.csv", "w") as f:
        f.write("threat_speed_mps,planner,success,moving_collisions,runs\n")
        for r in rows:
            f.write(",".join(str(x) for x in r) + "\n")
    plt = fp.plot._plt()
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for p in PLANNERS:
        pts = np.array([(v, ok) for v, q, ok, _, _ in rows if q == p])
        ax.plot(pts[:, 0], 100 * pts[:, 1], "o-", color=fp.plot.PLANNER_COLORS[p], label=p)
    ax.set_xlabel("threat speed (m/s)")
    ax.set_ylabel("success (%)")
    ax.set_title(f"threats crossing the route ({3 * a.runs} environments, seed {a.seed})")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.savefig(out / "moving_sweep.png", dpi=80)
    print(f"wrote {out}/moving_sweep.csv and moving_sweep.png in {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
