"""A two-level factorial over the levers of the reproduction (docs/reproduction.md, issue 26).

    python examples/factorial.py --runs N --seed S [--scheduler ADDR] [--out DIR]

Six factors, each at the study's default (-) and one alternative (+):

    family      C, rectangle, heptagon (-)  | rectangles only (+)
    clearance   route clearance 12.5 m (-)  | 50 m: corridors of 100 m (+)
    scale       obstacles as given (-)      | 1.25 times as long and wide (+)
    repulsion   APF: every cell, k_rep 100  | nearest cell per obstacle, k_rep 3000 (APF only)
    route       no route, stuck 300 s (-)   | route extension, stuck window 1200 s (+)
    membership  the text's functions (-)    | examples/tuned_flc.fll (+; FLC only)

The FLC's failure rate is a 2^5 design over the factors that act on it (all but repulsion),
the APF's over all but membership. Every cell of the three generator factors flies the same
environments, so the flight factors (repulsion, route, membership) are paired: every effect's
standard error is computed environment by environment (the flight cells of one environment
are not independent), and a flight factor's main effect gets McNemar's exact p over the
paired flights instead (the other flight factor at its default, so that each environment is one
pair). It prints, per planner and density, the main effects and two-way interactions in
percentage points, then the FLC against the APF in every cell (McNemar). With ``--out`` it
writes the tables (factorial.md), the cells (cells.csv), every flight with its cell's levels
(runs.csv; 0 marks a factor that does not act on the planner) and a figure of the main effects
(factorial_effects.png). It runs on the campaign layer: a LocalCluster of its own unless
``--scheduler`` names one; it needs the ``[cluster]`` extra only.
"""

from __future__ import annotations

import argparse
import itertools
import math
import time
from pathlib import Path

from fuzzypilot import campaign, stats

HERE = Path(__file__).resolve().parent
DENSITIES = ("simple", "moderate", "complex")
RECT = [[-500, -300], [500, -300], [500, 300], [-500, 300]]
HEPTAGON = [[-480, -120], [-250, -420], [180, -430], [470, -150], [420, 260], [60, 450], [-380, 300]]
C_SHAPE = [[-500, -450], [500, -450], [500, -200], [-250, -200], [-250, 200], [500, 200],
           [500, 450], [-500, 450]]

GENERATOR = ("family", "clearance", "scale")
FLC_FACTORS = ("family", "clearance", "scale", "route", "membership")
APF_FACTORS = ("family", "clearance", "scale", "repulsion", "route")
LEVELS = {
    "family": ("C, rectangle, heptagon", "rectangles only"),
    "clearance": ("route clearance 12.5 m", "50 m"),
    "scale": ("obstacles as given", "x 1.25"),
    "repulsion": ("every cell, k_rep 100", "nearest per obstacle, k_rep 3000"),
    "route": ("no route, stuck 300 s", "route extension, stuck 1200 s"),
    "membership": ("the text's", "tuned"),
}


def config(lv: dict) -> dict:
    """The config table of one cell (``lv``: factor -> -1 / +1)."""
    s = 1.25 if lv["scale"] > 0 else 1.0
    shapes = [RECT] if lv["family"] > 0 else [C_SHAPE, RECT, HEPTAGON]
    gen = {"obstacle_types": [{"vertices": [[x * s, y * s] for x, y in v]} for v in shapes]}
    if lv["clearance"] > 0:
        gen["route_clearance_m"] = 50.0
    table = {"generator": gen}
    if lv.get("repulsion", -1) > 0:
        table["apf"] = {"repulsion": "nearest_per_obstacle", "k_rep": 3000.0}
    if lv["route"] > 0:
        table["flc_route"] = {"enabled": True}
        table["flight"] = {"stuck_window_s": 1200.0}
    if lv.get("membership", -1) > 0:
        table["controller"] = str(HERE / "tuned_flc.fll")
    return table


def cells_of(factors) -> list:
    return [dict(zip(factors, c)) for c in itertools.product((-1, 1), repeat=len(factors))]


def run(client, runs: int, seed: int):
    """Every cell's flights: {planner: [(levels, runs frame)]}."""
    jobs = [("flc", lv) for lv in cells_of(FLC_FACTORS)] + [("apf", lv) for lv in cells_of(APF_FACTORS)]
    frames = campaign.run_many(client, [{"runs": runs, "seed": seed, "planners": [p],
                                         "config": config(lv)} for p, lv in jobs], progress=True)
    out = {"flc": [], "apf": []}
    for (p, lv), df in zip(jobs, frames):
        out[p].append((lv, df))
    return out


def failed(df, density=None) -> dict:
    """(density, env_index) -> failed, of one cell's frame."""
    d = df if density is None else df[df.density == density]
    return {(a, int(i)): o != "reached" for a, i, o in zip(d.density, d.env_index, d.outcome)}


def effects(cells, factors, density):
    """The factorial's effects (mains, then two-factor interactions) for one planner and
    density (None: all densities), with the base cell's failure rate."""
    rows = []
    for m in (1, 2):
        for combo in itertools.combinations(range(len(factors)), m):
            value, se = by_environment(cells, factors, density, combo)
            name = " x ".join(factors[i] for i in combo)
            r = {"effect": name, "value": value, "half_width": 1.96 * se,
                 "p": 1.0 if se == 0.0 else math.erfc(abs(value) / se / math.sqrt(2.0)),
                 "test": "normal"}
            # A flight factor's two levels fly the same environments: McNemar's exact test.
            if m == 1 and name not in GENERATOR:
                r["p"], r["test"] = paired_p(cells, factors, name, density), "McNemar"
            rows.append(r)
    base = failed(dict((tuple(lv[k] for k in factors), df) for lv, df in cells)
                  [tuple(-1 for _ in factors)], density)
    return sum(base.values()) / len(base), rows


def by_environment(cells, factors, density, combo):
    """An effect and its standard error with the cells that share environments taken
    together. The effect is a contrast of the cells' rates, so it is the sum over generator
    cells of the mean over their environments of each environment's contrast over the flight
    cells; environments are independent draws, flight cells of one environment are not (the
    per-cell binomial error of ``stats.factorial_effects`` treats them as independent)."""
    scale = 2.0 / 2 ** len(factors)
    groups = {}
    for lv, df in cells:
        groups.setdefault(tuple(lv[g] for g in GENERATOR), []).append((lv, failed(df, density)))
    value = var = 0.0
    for members in groups.values():
        envs = sorted(members[0][1])
        z = [0.0] * len(envs)
        for lv, f in members:
            w = scale * math.prod(lv[factors[i]] for i in combo)
            for k, e in enumerate(envs):
                z[k] += w * f[e]
        mean = sum(z) / len(z)
        value += mean
        if len(z) > 1:
            var += sum((x - mean) ** 2 for x in z) / (len(z) - 1) / len(z)
    return value, math.sqrt(var)


def paired_p(cells, factors, name, density) -> float:
    """McNemar's p of flight factor ``name``'s two levels over every generator cell, the other
    flight factor at its default: each environment gives one pair (pooling over the other
    flight factor too would count an environment twice)."""
    by = {tuple(lv[k] for k in factors): df for lv, df in cells}
    i = factors.index(name)
    others = [j for j, f in enumerate(factors) if f not in GENERATOR and j != i]
    n01 = n10 = 0
    for key, df in by.items():
        if key[i] > 0 or any(key[j] > 0 for j in others):
            continue
        hi = key[:i] + (1,) + key[i + 1:]
        a, b = failed(df, density), failed(by[hi], density)
        for k in a.keys() & b.keys():
            n01 += (not a[k]) and b[k]
            n10 += a[k] and (not b[k])
    return stats.mcnemar_p(n01, n10)


def effects_table(planner, cells, factors) -> str:
    per = {d: effects(cells, factors, d) for d in (*DENSITIES, None)}
    head = "| effect (percentage points) | " + " | ".join(d or "all" for d in per) + " |"
    lines = [f"**{planner.upper()}**, failure rate at the defaults: "
             + " / ".join(f"{100 * per[d][0]:.1f} %" for d in per) + " (simple / moderate / complex / all)",
             "", head, "|---" * (len(per) + 1) + "|"]
    names = [r["effect"] for r in per[None][1]]
    for k, name in enumerate(names):
        cols = []
        for d in per:
            r = per[d][1][k]
            star = "*" if r["p"] < 0.05 else ""
            cols.append(f"{100 * r['value']:+.1f} ± {100 * r['half_width']:.1f} (p {r['p']:.2g}){star}")
        lines.append(f"| {name} | " + " | ".join(cols) + " |")
    return "\n".join(lines)


def versus_table(res) -> str:
    """The FLC against the APF in every cell of the generator and route factors, at the
    other factors' defaults, with McNemar's p."""
    lines = ["| family | clearance | scale | route | " + " | ".join(f"{d}: FLC / APF, p" for d in DENSITIES) + " |",
             "|---" * 7 + "|"]
    flc = {tuple(lv[k] for k in GENERATOR + ("route",)): df for lv, df in res["flc"] if lv["membership"] < 0}
    apf = {tuple(lv[k] for k in GENERATOR + ("route",)): df for lv, df in res["apf"] if lv["repulsion"] < 0}
    for key in sorted(flc):
        cols = []
        for d in DENSITIES:
            a, b = failed(flc[key], d), failed(apf[key], d)
            ks = a.keys() & b.keys()
            n01 = sum((not a[k]) and b[k] for k in ks)
            n10 = sum(a[k] and (not b[k]) for k in ks)
            fa, fb = 100 * sum(a[k] for k in ks) / len(ks), 100 * sum(b[k] for k in ks) / len(ks)
            cols.append(f"{fa:.1f} / {fb:.1f}, {stats.mcnemar_p(n01, n10):.2g}")
        names = [LEVELS[f][(v > 0)] for f, v in zip(GENERATOR + ("route",), key)]
        lines.append("| " + " | ".join(names) + " | " + " | ".join(cols) + " |")
    return "\n".join(lines)


def figure(res, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(11, 4), sharey=True)
    for ax, (planner, factors) in zip(axes, (("flc", FLC_FACTORS), ("apf", APF_FACTORS))):
        width = 0.2
        for j, d in enumerate((*DENSITIES, None)):
            rows = effects(res[planner], factors, d)[1][:len(factors)]
            xs = [i + (j - 1.5) * width for i in range(len(factors))]
            ax.bar(xs, [100 * r["value"] for r in rows], width,
                   yerr=[100 * r["half_width"] for r in rows], capsize=2, label=d or "all")
        ax.axhline(0, color="k", lw=0.6)
        ax.set_xticks(range(len(factors)), factors, rotation=20)
        ax.set_title(f"{planner.upper()}: main effects on the failure rate")
    axes[0].set_ylabel("percentage points (+ level minus - level)")
    axes[1].legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=100, help="environments per density and cell")
    ap.add_argument("--seed", type=int, default=5000)
    ap.add_argument("--scheduler", default=None, help="a dask scheduler's address (default: a LocalCluster)")
    ap.add_argument("--out", default=None, help="a folder for factorial.md, cells.csv and the figure")
    a = ap.parse_args()
    t0 = time.time()
    client = campaign.connect(a.scheduler)
    try:
        res = run(client, a.runs, a.seed)
    finally:
        client.close()
    text = "\n\n".join([
        f"Two-level factorial, {a.runs} environments per density and cell, seed {a.seed} "
        f"({time.time() - t0:.0f} s). Effects in percentage points with 95 % half-widths; "
        "* p < 0.05; p is McNemar's exact test for a flight factor's main effect (its two "
        "levels on the same environments, the other flight factor at its default), a normal "
        "test with the error computed environment by environment otherwise.",
        effects_table("flc", res["flc"], FLC_FACTORS),
        effects_table("apf", res["apf"], APF_FACTORS),
        "**FLC against APF** (failures %, McNemar p), membership and repulsion at their defaults:",
        versus_table(res),
    ])
    print(text)
    if a.out:
        out = Path(a.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "factorial.md").write_text(text + "\n")
        import pandas as pd

        rows = []
        for planner, factors in (("flc", FLC_FACTORS), ("apf", APF_FACTORS)):
            for lv, df in res[planner]:
                for d in DENSITIES:
                    f = failed(df, d)
                    rows.append({"planner": planner, **{k: lv.get(k, 0) for k in LEVELS}, "density": d,
                                 "failures": sum(f.values()), "runs": len(f)})
        pd.DataFrame(rows).to_csv(out / "cells.csv", index=False)
        # Every flight, with its cell's levels, for analyses beyond these tables.
        flights = [df.assign(**{k: lv.get(k, 0) for k in LEVELS})
                   for planner in ("flc", "apf") for lv, df in res[planner]]
        pd.concat(flights, ignore_index=True).to_csv(out / "runs.csv", index=False)
        figure(res, out / "factorial_effects.png")
        print(f"wrote factorial.md, cells.csv, runs.csv and factorial_effects.png in {out}")


if __name__ == "__main__":
    main()
