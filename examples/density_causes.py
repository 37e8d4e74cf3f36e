"""Why complex environments fail less than moderate ones (docs/reproduction.md, issue 26).

    python examples/density_causes.py [--runs 300] [--seed 5000] [--out DIR]

Flies the FLC and the APF over the study's environments, regenerates each environment and
measures, per density: the generator's rejected draws, the obstacle area, the straight-line and
optimal distance to the target, the obstacle clusters left after overlap, the free area that
the start cannot reach (enclosed), and the concave free area a planner can enter (the part of
each cluster's convex hull that is free and reachable, as a share of the map). Then it shows
the failure rate against the straight-line distance within each density, the comparison that
separates length from clutter, and each density's rate at the moderate environments'
distances (direct standardisation over the distance bands). Needs shapely and pandas beside fuzzypilot.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import pandas as pd
import shapely
from shapely.geometry import Point, Polygon, box

import fuzzypilot as fp

DENSITIES = ("simple", "moderate", "complex")


def geometry(sc) -> dict:
    """What one environment's polygons say."""
    w, h = sc.size
    world = box(0, 0, w, h)
    union = shapely.unary_union([Polygon(p) for p in sc.obstacles]).intersection(world)
    parts = list(getattr(union, "geoms", [union]))
    free = world.difference(union)
    x, y, _, _ = sc.start
    tx, ty = sc.targets[0]
    start = Point(x, y)
    pieces = list(getattr(free, "geoms", [free]))
    reach = next((p for p in pieces if p.buffer(1e-6).contains(start)), None)
    reach_area = reach.area if reach is not None else 0.0
    concave = 0.0
    if reach is not None:
        for c in parts:
            concave += c.convex_hull.difference(c).intersection(reach).area
    return {
        "clusters": len(parts),
        "enclosed_pct": 100 * (free.area - reach_area) / world.area,
        "concave_pct": 100 * concave / world.area,
        "straight_m": float(np.hypot(tx - x, ty - y)),
    }


def measure(runs: int, seed: int) -> pd.DataFrame:
    st = fp.montecarlo(runs=runs, seed=seed, planners=["flc", "apf"])
    df = st.runs
    envs = df[df.planner == "flc"][["density", "env_index", "env_seed", "obstacle_area_frac",
                                    "optimal_length_m"]].copy()
    rows = []
    for d, s in zip(envs.density, envs.env_seed):
        sc = fp.generate(d, int(s))
        rows.append({"rejected": sc.rejected_draws, **geometry(sc)})
    envs = pd.concat([envs.reset_index(drop=True), pd.DataFrame(rows)], axis=1)
    for p in ("flc", "apf"):
        f = df[df.planner == p].set_index(["density", "env_index"]).outcome != "reached"
        envs[f"{p}_failed"] = f.loc[list(zip(envs.density, envs.env_index))].to_numpy()
    return envs


def tables(envs: pd.DataFrame) -> str:
    g = envs.groupby("density", sort=False)
    lines = ["| density | rejected draws | area % | straight m | optimal m | optimal / straight | clusters | "
             "enclosed free % | concave free % | FLC fails % | APF fails % |",
             "|---" * 11 + "|"]
    for d in DENSITIES:
        e = g.get_group(d)
        lines.append(
            f"| {d} | {e.rejected.mean():.1f} | {100 * e.obstacle_area_frac.mean():.1f} | "
            f"{e.straight_m.mean():.0f} | {e.optimal_length_m.mean():.0f} | "
            f"{(e.optimal_length_m / e.straight_m).mean():.3f} | {e.clusters.mean():.2f} | "
            f"{e.enclosed_pct.mean():.1f} | {e.concave_pct.mean():.1f} | "
            f"{100 * e.flc_failed.mean():.1f} | {100 * e.apf_failed.mean():.1f} |")
    edges = [0, 1500, 2500, 3500, 1e9]
    labels = ["< 1.5 km", "1.5-2.5 km", "2.5-3.5 km", ">= 3.5 km"]
    envs = envs.assign(length=pd.cut(envs.straight_m, edges, labels=labels, right=False))
    lines += ["", "Failures by straight-line distance to the target (FLC / APF %, environments):", "",
              "| density | " + " | ".join(labels) + " |", "|---" * (len(labels) + 1) + "|"]
    for d in DENSITIES:
        e = envs[envs.density == d]
        cols = []
        for lb in labels:
            b = e[e.length == lb]
            cols.append("-" if b.empty else
                        f"{100 * b.flc_failed.mean():.0f} / {100 * b.apf_failed.mean():.0f} ({len(b)})")
        lines.append(f"| {d} | " + " | ".join(cols) + " |")
    # Direct standardisation: each density's rates per distance band, weighted by the moderate
    # environments' distances: the failure rate it would have on missions as long as those.
    ref = envs[envs.density == "moderate"].length.value_counts(normalize=True)
    lines += ["", "Failure rate at the moderate environments' distances (FLC / APF %):", "",
              "| density | as flown | at moderate's distances |", "|---|---|---|"]
    for d in DENSITIES:
        e = envs[envs.density == d]
        by = e.groupby("length", observed=False)[["flc_failed", "apf_failed"]].mean()
        std = [100 * sum(ref.get(lb, 0.0) * by.loc[lb, c] for lb in labels if not np.isnan(by.loc[lb, c]))
               for c in ("flc_failed", "apf_failed")]
        lines.append(f"| {d} | {100 * e.flc_failed.mean():.1f} / {100 * e.apf_failed.mean():.1f} | "
                     f"{std[0]:.1f} / {std[1]:.1f} |")
    return "\n".join(lines)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=300)
    ap.add_argument("--seed", type=int, default=5000)
    ap.add_argument("--out", default=None, help="a folder for density_causes.md and envs.csv")
    a = ap.parse_args()
    envs = measure(a.runs, a.seed)
    text = f"{a.runs} environments per density, seed {a.seed}.\n\n" + tables(envs)
    print(text)
    if a.out:
        out = Path(a.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "density_causes.md").write_text(text + "\n")
        envs.to_csv(out / "envs.csv", index=False)


if __name__ == "__main__":
    main()
