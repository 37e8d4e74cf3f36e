"""The extended Table 4 and the six-planner figure of docs/results.md.

    cargo run --release -- montecarlo --planners flc,apf,dwa,vfh,tangentbug,optimal --out results-six
    .venv/bin/python examples/planners_figure.py results-six [--figure docs/img/planners.png]

Prints the markdown table (failure rate with its Wilson 95 % interval per density, mean excess
distance of reached flights, mean control effort) from OUT/summary.json, and draws environment
0 of each density of the same master seed with every planner's track.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

import fuzzypilot as fp
import fuzzypilot.plot as fpp

PLANNERS = ("flc", "apf", "dwa", "vfh", "tangentbug", "optimal")
DENSITIES = ("simple", "moderate", "complex")


def table(summary: dict) -> str:
    cells = {(c["planner"], c["density"]): c for c in summary["cells"] + summary["overall"]}
    head = "| planner | " + " | ".join(DENSITIES) + " | all | mean excess | C ((rad/s)²) |"
    out = [head, "|---|" + "---|" * (len(DENSITIES) + 3)]
    for p in PLANNERS:
        if (p, "all") not in cells:
            continue
        row = [p]
        for d in DENSITIES + ("all",):
            c = cells[(p, d)]
            lo, hi = c["failure_ci95"]
            row.append(f"{100 * c['failure_rate']:.1f} [{100 * lo:.1f}-{100 * hi:.1f}]")
        a = cells[(p, "all")]
        j = a["mean_optimality"]
        row.append("-" if p == "optimal" or j is None else f"{100 * (j - 1):.1f} %")
        row.append(f"{a['mean_control_effort']:.4f}")
        out.append("| " + " | ".join(row) + " |")
    return "\n".join(out)


def figure(seed: int, path: Path) -> None:
    plt = fpp._plt()
    fig, axes = plt.subplots(1, 3, figsize=(21, 7.4))
    env = fp.montecarlo(runs=1, seed=seed, planners=["optimal"]).runs
    for ax, d in zip(axes, DENSITIES):
        es = int(env[env["density"] == d]["env_seed"].iloc[0])
        s = fp.generate(d, es)
        rs = [fp.simulate(s, planner=p) for p in PLANNERS]
        fpp.trajectory(s, rs, ax=ax, title=f"{d} environment 0 (seed {es})")
    fig.tight_layout()
    fig.savefig(path, dpi=75)


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("results")
    p.add_argument("--figure", default=str(Path(__file__).resolve().parents[1] / "docs" / "img" / "planners.png"))
    a = p.parse_args()
    summary = json.loads((Path(a.results) / "summary.json").read_text())
    print(table(summary))
    figure(summary["seed"], Path(a.figure))


if __name__ == "__main__":
    main()
