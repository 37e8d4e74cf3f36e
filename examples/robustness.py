"""The robustness study of docs/robustness.md: FLC, APF and optimal against each uncertainty's
level, on the campaign layer (a LocalCluster here, or --scheduler tcp://HOST:8786).

    python examples/robustness.py [--runs 100] [--seed 0] [--out robustness]

Writes OUT/robustness.csv (every run, a column per swept key), OUT/table.md and
OUT/robustness.png (failure rate against level, one panel per uncertainty, 95 % intervals).
"""

import argparse
import time
from pathlib import Path

import fuzzypilot as fp
from fuzzypilot import campaign as fc

SWEEPS = [
    ("sensor_noise.range_sigma_m", [0.0, 2.0, 5.0, 10.0], "sensor range error sigma (m)"),
    ("sensor_noise.miss_prob", [0.0, 0.5, 0.8, 0.95], "sensor miss probability"),
    ("sensor_noise.false_prob", [0.0, 0.0005, 0.002, 0.005], "sensor false-detection probability"),
    ("position_noise.sigma_m", [0.0, 2.0, 5.0, 10.0], "position error sigma (m)"),
    ("wind.mean_mps", [0.0, 1.5, 3.0, 4.5], "mean wind (m/s), towards +y"),
    ("map_error.offset_sigma_m", [0.0, 10.0, 25.0, 50.0], "map offset sigma (m), optimal judged"),
]


def wilson(k, n, z=1.959963984540054):
    q = k / n
    den = 1 + z * z / n
    c = (q + z * z / (2 * n)) / den
    h = z * ((q * (1 - q) / n + z * z / (4 * n * n)) ** 0.5) / den
    return 100 * q, 100 * max(0.0, c - h), 100 * min(1.0, c + h)


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=100)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default="robustness")
    ap.add_argument("--scheduler")
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    client = fc.connect(a.scheduler)
    import pandas as pd

    t0 = time.time()
    frames, lines = [], ["| uncertainty | level | FLC failures % [95 % CI] | APF | optimal | FLC excess | APF excess | FLC effort | APF effort |",
                         "|---|---|---|---|---|---|---|---|---|"]
    for key, levels, label in SWEEPS:
        df = fc.run_sweep(client, {key: levels}, runs=a.runs, seed=a.seed, progress=True)
        df.insert(0, "swept", key)
        df = df.rename(columns={key: "level"})
        frames.append(df)
        for lv, part in df.groupby("level", sort=True):
            cells = []
            for p in ("flc", "apf", "optimal"):
                sel = part[part["planner"] == p]
                f, lo, hi = wilson(int((sel["outcome"] != "reached").sum()), len(sel))
                cells.append(f"{f:.1f} [{lo:.0f}-{hi:.0f}]")
            ex = []
            for p in ("flc", "apf"):
                sel = part[(part["planner"] == p) & part["optimality"].notna()]
                ex.append(f"{100 * (sel['optimality'].mean() - 1):.1f} %")
            ce = [f"{part[part['planner'] == p]['control_effort'].mean():.4f}" for p in ("flc", "apf")]
            lines.append(f"| {label} | {lv:g} | " + " | ".join(cells + ex + ce) + " |")
            print(lines[-1], flush=True)
    allruns = pd.concat(frames, ignore_index=True)
    allruns.to_csv(out / "robustness.csv", index=False)
    (out / "table.md").write_text("\n".join(lines) + f"\n\n{a.runs} environments per density, seed {a.seed}; {time.time() - t0:.0f} s.\n")
    plt = fp.plot._plt()
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.5))
    for ax, (key, levels, label) in zip(axes.flat, SWEEPS):
        part = allruns[allruns["swept"] == key]
        for p in ("flc", "apf", "optimal"):
            rows = [wilson(int((g["outcome"] != "reached").sum()), len(g))
                    for _, g in part[part["planner"] == p].groupby("level", sort=True)]
            xs = sorted(part["level"].unique())
            line, = ax.plot(xs, [r[0] for r in rows], "o-", label=p)
            ax.fill_between(xs, [r[1] for r in rows], [r[2] for r in rows], color=line.get_color(), alpha=0.2)
        ax.set_xlabel(label, fontsize=8)
        ax.set_ylabel("failure rate (%)", fontsize=8)
        ax.tick_params(labelsize=7)
    axes.flat[0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "robustness.png", dpi=80)
    print(f"wrote {out}/robustness.csv, table.md, robustness.png in {time.time() - t0:.0f} s")
    client.close()
