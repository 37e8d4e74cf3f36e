"""Draws the reproduced figures into a folder (used by docs/results.md).

    python examples/paper_figures.py results docs/img

`results` is the output folder of `fuzzypilot montecarlo` (its runs.csv).
"""

import sys
from pathlib import Path

import pandas as pd

import fuzzypilot as fp
import fuzzypilot.plot as fplot


def main(results: str, out: str) -> None:
    out_dir = Path(out)
    out_dir.mkdir(parents=True, exist_ok=True)
    runs = pd.read_csv(Path(results) / "runs.csv")
    # Figures 17-19: extra distance of the approximate solutions per density.
    fplot.optimality_hist(runs).savefig(out_dir / "fig17-19_optimality.png", dpi=90)
    # Figures 4-9: membership functions of the paper's controller (our choice).
    fis = fp.Fis.paper()
    fplot.membership(fis).savefig(out_dir / "fig4-9_membership.png", dpi=80)
    fplot.control_surface(fis, "obstacle_distance", "obstacle_angle", output="heading_change",
                          fixed={"target_distance": 3000, "target_angle": 0}).savefig(out_dir / "surface_heading.png", dpi=80)
    # Example trajectories: environment 0 of each density, the three planners.
    import matplotlib.pyplot as plt
    fig, axes = plt.subplots(1, 3, figsize=(18, 6))
    first_flc = None
    for ax, density in zip(axes, ["simple", "moderate", "complex"]):
        seed = int(runs[(runs.density == density) & (runs.env_index == 0)].env_seed.iloc[0])
        s = fp.generate(density, seed)
        rs = [fp.simulate(s, p) for p in ("flc", "apf", "optimal")]
        first_flc = first_flc or rs[0]
        fplot.trajectory(s, rs, redefined=fp.redefined_cells(s), ax=ax, title=f"{density}, env 0 (seed {seed})")
    fig.tight_layout()
    fig.savefig(out_dir / "trajectories.png", dpi=70)
    # Figures 12-16: constraint verification time series of an FLC flight.
    fplot.timeseries(first_flc).savefig(out_dir / "fig12-16_timeseries.png", dpi=80)
    # The first two failed FLC flights of each failure mode (docs/reproduction.md).
    fplot.failures(runs, per_mode=2, planner="flc").savefig(out_dir / "failures_flc.png", dpi=60)
    # C pockets entered head-on (docs/simulation.md): collision, escape, patrol.
    fig, axes = plt.subplots(1, 3, figsize=(15, 6))
    for ax, mouth in zip(axes, [40, 60, 100]):
        s = fp.c_pocket(mouth, 100)
        r = fp.simulate(s, "flc")
        fplot.trajectory(s, r, redefined=fp.redefined_cells(s), ax=ax,
                         title=f"C pocket {mouth} m wide, 100 m deep: {r.outcome}")
        ax.set_xlim(700, 1150)
        ax.set_ylim(750 - mouth / 2 - 120, 750 + mouth / 2 + 120)
    fig.tight_layout()
    fig.savefig(out_dir / "c_pockets.png", dpi=70)
    # The same head-on entry into wider pockets, with the route extension (examples/flc_route.toml).
    route = Path(__file__).resolve().parent / "flc_route.toml"
    fig, axes = plt.subplots(1, 3, figsize=(18, 7))
    for ax, (mouth, depth) in zip(axes, [(100, 100), (300, 200), (600, 100)]):
        s = fp.c_pocket(mouth, depth)
        paper, routed = fp.simulate(s, "flc"), fp.simulate(s, "flc", config=str(route))
        fplot.trajectory(s, paper, ax=ax, title=f"C pocket {mouth} m wide, {depth} m deep\n"
                                                f"paper FLC {paper.outcome}, with route {routed.outcome}")
        ax.plot(routed.trajectory["x"], routed.trajectory["y"], color="tab:purple", lw=1.2,
                label=f"flc + route ({routed.outcome})", zorder=4)
        ax.legend(loc="lower left", fontsize=8)
        ax.set_xlim(150, 1500)
        ax.set_ylim(750 - mouth / 2 - 350, 750 + mouth / 2 + 350)
    fig.tight_layout()
    fig.savefig(out_dir / "c_pockets_route.png", dpi=70)
    print(f"figures written to {out_dir}")


if __name__ == "__main__":
    main(*sys.argv[1:3])
