"""The real-map study of docs/maps.md: every planner over the five Moving AI city maps and the
seven MRPB indoor worlds, each at the scale that makes its median street about 60 m wide.

    cargo build --release && make wheel
    .venv/bin/python examples/maps_study.py --maps ../shared/maps --out results-maps

It runs `fuzzypilot maps` once per map (rows in OUT/<map>/runs.csv; `--resume` keeps what a
killed run finished), then prints the markdown tables of docs/maps.md and draws
docs/img/maps.png (one problem per map, every planner's track, all twelve maps).
"""
from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd

PLANNERS = "flc,apf,dwa,vfh,tangentbug,optimal"
# (map file under --maps, metres per cell, every k-th problem)
CITY = [("movingai-street/Berlin_0_256.map", 10.0, 10), ("movingai-street/Denver_1_256.map", 5.0, 10),
        ("movingai-street/NewYork_1_512.map", 3.0, 20), ("movingai-street/Boston_2_512.map", 2.0, 20),
        ("movingai-street/Boston_1_1024.map", 2.0, 40)]
INDOOR = [(f"mrpb/{m}/map.yaml", 4.0, 1) for m in
          ("maze", "narrow_graph", "office01add", "office02", "room02", "shopping_mall", "track")]
ROOT = Path(__file__).resolve().parents[1]


def run(maps: Path, out: Path) -> dict:
    tables = {}
    exe = ROOT / "target" / "release" / "fuzzypilot"
    for rel, cell, every in CITY + INDOOR:
        name = Path(rel).parent.name if rel.endswith("map.yaml") else Path(rel).stem
        o = out / name
        cmd = [str(exe), "maps", "--map", str(maps / rel), "--cell-m", str(cell), "--problems",
               f"every={every}", "--planners", PLANNERS, "--out", str(o), "--resume"]
        print("$", " ".join(cmd), file=sys.stderr)
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            raise SystemExit(p.stderr)
        print(p.stdout.splitlines()[0], file=sys.stderr)
        print(p.stdout.splitlines()[-1], file=sys.stderr)
        tables[name] = (pd.read_csv(o / "runs.csv"), cell)
    return tables


def cell(rows: pd.DataFrame, planner: str) -> str:
    r = rows[rows.planner == planner]
    if r.empty:
        return "-"
    fail = 100 * np.mean(r.outcome != "reached")
    j = r.optimality.to_numpy(dtype=float)
    j = j[np.isfinite(j)]
    ex = f"{100 * (j.mean() - 1):.0f}" if len(j) else "-"
    return f"{fail:.0f} / {ex}"


def markdown(tables: dict) -> str:
    names = [p for p in PLANNERS.split(",") if p != "optimal"]
    out = ["| map | m/cell | buckets | problems | " + " | ".join(names) + " |",
           "|---|---|---|---|" + "---|" * len(names)]
    for name, (d, cellm) in tables.items():
        buckets = sorted(d.bucket.unique())
        # Four bucket ranges per city map (one for the indoor maps).
        edges = np.array_split(np.array(buckets), 4 if len(buckets) >= 4 else 1)
        for e in edges + ([np.array(buckets)] if len(edges) > 1 else []):
            sel = d[d.bucket.isin(e)]
            label = f"{e[0]}-{e[-1]}" if len(e) > 1 else str(e[0])
            if len(edges) > 1 and len(e) == len(buckets):
                label = "**all**"
            out.append(f"| {name} | {cellm:g} | {label} | {sel.problem.nunique()} | "
                       + " | ".join(cell(sel, p) for p in names) + " |")
    return "\n".join(out)


def route_table(tables: dict) -> str:
    out = ["| map | problems | any-angle / octile: mean | min | max | never longer (to the file's rounding) |", "|---|---|---|---|---|---|"]
    for name, (d, _) in tables.items():
        o = d[(d.planner == "optimal") & d.octile_m.notna() & (d.octile_m > 0)]
        if o.empty:
            continue
        r = o.optimal_length_m / o.octile_m
        out.append(f"| {name} | {len(o)} | {r.mean():.4f} | {r.min():.4f} | {r.max():.4f} | "
                   f"{'yes' if (r <= 1 + 1e-7).all() else 'NO'} |")
    return "\n".join(out)


def widths(maps: Path) -> str:
    """Street widths: twice the distance to the nearest blocked cell on the free cells that are
    local maxima of it (a rough medial axis), in cells and at each map's scale."""
    from scipy import ndimage

    import fuzzypilot as fp

    out = ["| map | cells | m per cell | median width (cells) | 25-75 % (cells) | median at scale (m) | 25-75 % (m) |",
           "|---|---|---|---|---|---|---|"]
    for rel, cellm, _ in CITY + INDOOR:
        m = fp.load_map(maps / rel, cell_m=cellm)
        free = ~m.blocked
        d = ndimage.distance_transform_edt(np.pad(free, 1, constant_values=False))[1:-1, 1:-1]
        ridge = free & (d >= ndimage.maximum_filter(d, size=3) - 1e-9) & (d > 0)
        w = 2 * d[ridge]
        q1, med, q3 = np.percentile(w, [25, 50, 75])
        out.append(f"| {m.name} | {m.shape[0]} x {m.shape[1]} | {cellm:g} | {med:.1f} | {q1:.1f}-{q3:.1f} | "
                   f"{med * cellm:.0f} | {q1 * cellm:.0f}-{q3 * cellm:.0f} |")
    return "\n".join(out)


def figure(maps: Path, tables: dict, path: Path) -> None:
    import fuzzypilot as fp
    import fuzzypilot.plot as fpp

    plt = fpp._plt()
    items = list(tables.items())
    rows = (len(items) + 2) // 3
    fig, axes = plt.subplots(rows, 3, figsize=(18, 6 * rows))
    for ax, (name, (d, cellm)) in zip(axes.ravel(), items):
        rel = next(r for r, c, _ in CITY + INDOOR if name in r)
        m = fp.load_map(maps / rel, cell_m=cellm)
        # A problem of the middle bucket range, the first the optimal route reaches.
        probs = sorted(d.problem.unique())
        k = probs[len(probs) // 2]
        s = m.scenario(k)
        rs = [fp.simulate(s, planner=p) for p in PLANNERS.split(",")]
        fpp.trajectory(s, rs, ax=ax, title=f"{name} at {cellm:g} m per cell, problem {k}")
        xs = np.concatenate([r.trajectory["x"] for r in rs])
        ys = np.concatenate([r.trajectory["y"] for r in rs])
        pad = 0.15 * max(np.ptp(xs), np.ptp(ys), 200.0)
        ax.set_xlim(max(0, xs.min() - pad), xs.max() + pad)
        ax.set_ylim(max(0, ys.min() - pad), ys.max() + pad)
        ax.legend(fontsize=7, loc="best")
    for ax in axes.ravel()[len(items):]:
        ax.set_visible(False)
    fig.tight_layout()
    fig.savefig(path, dpi=60)


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--maps", default=str(ROOT / ".." / "shared" / "maps"))
    p.add_argument("--out", default="results-maps")
    p.add_argument("--figure", default=str(ROOT / "docs" / "img" / "maps.png"))
    a = p.parse_args()
    maps, out = Path(a.maps), Path(a.out)
    print(widths(maps))
    print()
    tables = run(maps, out)
    print(markdown(tables))
    print()
    print(route_table(tables))
    figure(maps, tables, Path(a.figure))


if __name__ == "__main__":
    main()
