"""The figures of docs/moving.md: a generated environment of examples/moving.toml flown by the
FLC, VFH+ and ORCA with the threats' tracks (PNG), and the same flights as a GIF.

    python examples/moving_figures.py [OUT_DIR (default docs/img)] [--seed S]
"""

import argparse
import time
from pathlib import Path

import fuzzypilot as fp

ROOT = Path(__file__).resolve().parents[1]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out", nargs="?", default=str(ROOT / "docs/img"))
    ap.add_argument("--seed", type=int, default=4)
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.time()
    config = ROOT / "examples/moving.toml"
    s = fp.generate("moderate", a.seed, config=config)
    rs = [fp.simulate(s, p, config=config) for p in ("flc", "vfh", "orca")]
    fig = fp.plot.trajectory(s, rs, title="moderate environment with 15 threats (examples/moving.toml)")
    fig.savefig(out / "moving.png", dpi=70)
    fp.plot.animation(s, rs, out / "moving.gif", every=4.0, fps=12)
    for r in rs:
        print(f"{r.planner}: {r.outcome} ({r.failure_mode}) closest approach {r.min_moving_clearance_m:.1f} m")
    print(f"wrote {out}/moving.png and moving.gif in {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
