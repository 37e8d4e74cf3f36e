"""The held-out study of docs/best_flc.md: the ablation of the best FLC (terms, inputs and
rules, gap steering, route, memory) and its paired comparison with the peers.

    python examples/best_flc_study.py [--runs 300] [--seed 9000] [--out best_flc_study]

Seed 9000 is the held-out seed of docs/best_flc.md: nothing was tuned or designed on it. Flies
the peers (apf, dwa, vfh, tangentbug, with the optimal reference) and every FLC preset of
ABLATION on the same environments, then the false-detection check (1e-4, log-odds memory
against the paper's) on the first NOISE_RUNS environments per density. Writes OUT/runs.csv
(every row, the preset's name as its planner), OUT/ablation.md, OUT/paired.md and
OUT/ablation.png and OUT/flight.png; runs from any working directory.
"""

import argparse
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

import fuzzypilot as fp
from fuzzypilot import stats

EXAMPLES = Path(__file__).resolve().parent
PEERS = ["apf", "dwa", "vfh", "tangentbug", "optimal"]
#: (name, controller file or None for the paper's, route extension, extra TOML)
ABLATION = [
    ("flc", None, False, ""),
    ("tuned", "tuned_flc.fll", False, ""),
    ("tuned_route", "tuned_flc.fll", True, ""),
    ("vocab", "flc_vocab.fll", False, ""),
    ("vocab_route", "flc_vocab.fll", True, ""),
    ("gap", "flc_gap.fll", False, ""),
    ("gap_route", "flc_gap.fll", True, ""),
    ("learned_route", "flc_gap_learned.fll", True, ""),
    ("best_flc", None, None, ""),  # examples/best_flc.toml itself
]
NOISE_RUNS = 100
NOISE = '[sensor_noise]\nfalse_prob = 0.0001\n'


def config(tmp: Path, name: str, controller, route, extra: str, memory: str = "logodds") -> str:
    if route is None:
        if not extra:
            return str(EXAMPLES / "best_flc.toml")
        text = (EXAMPLES / "best_flc.toml").read_text().replace(
            'controller = "', f'controller = "{EXAMPLES}/').replace(
            'model = "logodds"', f'model = "{memory}"') + "\n" + extra
    else:
        text = (f'controller = "{EXAMPLES / controller}"\n' if controller else "")
        text += "\n[flc_route]\nenabled = true\n" if route else ""
        text += "\n" + extra
    path = tmp / f"{name}.toml"
    path.write_text(text)
    return str(path)


def fly(runs, seed, name, cfg):
    t = fp.montecarlo(runs=runs, seed=seed, planners=["flc"], config=cfg).runs
    t["planner"] = name
    return t


def rates(df):
    f = df.assign(fail=df["outcome"] != "reached")
    t = f.groupby(["planner", "density"])["fail"].mean().unstack()[["simple", "moderate", "complex"]]
    t["all"] = f.groupby("planner")["fail"].mean()
    r = f[~f["fail"]]
    t["excess"] = r.groupby("planner")["optimality"].mean() - 1
    t["effort"] = f.groupby("planner")["control_effort"].mean()
    return t


def flight_figure(df, out: Path) -> None:
    """OUT/flight.png: the first environment (simple first) where the paper's FLC collided
    and best_flc reached, both flights drawn."""
    f = df[df["planner"] == "flc"].set_index(["density", "env_index"])
    b = df[df["planner"] == "best_flc"].set_index(["density", "env_index"])
    for d in ("simple", "moderate", "complex"):
        for i in sorted(f.loc[d].index):
            if f.loc[(d, i), "outcome"] == "collision" and b.loc[(d, i), "outcome"] == "reached":
                sc = fp.generate(d, int(f.loc[(d, i), "env_seed"]))
                flights = [fp.simulate(sc, "flc"),
                           fp.simulate(sc, "flc", config=str(EXAMPLES / "best_flc.toml"))]
                fig = fp.plot.trajectory(sc, flights)
                ax = fig.axes[0]
                lines = ax.get_lines()
                lines[0].set_label(f"paper FLC ({flights[0].outcome})")
                lines[1].set_color("tab:green")
                lines[1].set_label(f"best_flc ({flights[1].outcome})")
                ax.legend(loc="best", fontsize=8)
                ax.set_title(f"{d} environment {i}: the paper's FLC ({flights[0].outcome}) and "
                             f"best_flc ({flights[1].outcome})", fontsize=9)
                fig.savefig(out / "flight.png", dpi=80)
                return


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=300)
    ap.add_argument("--seed", type=int, default=9000)
    ap.add_argument("--out", default="best_flc_study")
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix="best-flc-"))
    frames = [fp.montecarlo(runs=a.runs, seed=a.seed, planners=PEERS).runs]
    for name, ctl, route, extra in ABLATION:
        frames.append(fly(a.runs, a.seed, name, config(tmp, name, ctl, route, extra)))
        print(f"flew {name}", flush=True)
    df = pd.concat(frames, ignore_index=True)
    df.to_csv(out / "runs.csv", index=False)
    flown = df[df["planner"] != "optimal"]
    t = rates(flown)
    order = [n for n, *_ in ABLATION] + PEERS[:-1]
    t = t.loc[[n for n in order if n in t.index]]
    lines = ["| planner | simple | moderate | complex | all | excess distance | control effort |",
             "|---|---|---|---|---|---|---|"]
    for n, r in t.iterrows():
        lines.append(f"| {n} | {100 * r['simple']:.1f} % | {100 * r['moderate']:.1f} % | "
                     f"{100 * r['complex']:.1f} % | {100 * r['all']:.1f} % | "
                     f"{100 * r['excess']:.1f} % | {r['effort']:.4f} |")
    noisy, k = [], min(a.runs, NOISE_RUNS)
    for memory in ("logodds", "paper"):
        name = f"best_flc, 1e-4, {memory} memory"
        n = fly(k, a.seed, name, config(tmp, f"noise_{memory}", None, None, NOISE, memory))
        noisy.append((name, n))
    clean = flown[(flown["planner"] == "best_flc") & (flown["env_index"] < k)]
    lines += ["", f"False detections on the first {k} environments per density:", "",
              "| planner | failures | clean, same environments |", "|---|---|---|"]
    for name, n in noisy:
        lines.append(f"| {name} | {100 * (n['outcome'] != 'reached').mean():.1f} % | "
                     f"{100 * (clean['outcome'] != 'reached').mean():.1f} % |")
    (out / "ablation.md").write_text("\n".join(lines) + "\n")
    paired = stats.table(stats.paired(flown, "best_flc", ["flc", *PEERS[:-1]]))
    (out / "paired.md").write_text(paired + "\n")
    print("\n".join(lines))
    print(paired)
    plt = fp.plot._plt()
    fig, ax = plt.subplots(figsize=(8, 4))
    dens = ["simple", "moderate", "complex"]
    x = np.arange(len(t.index))
    for k, d in enumerate(dens):
        ax.bar(x + (k - 1) * 0.27, 100 * t[d], 0.27, label=d)
    ax.set_xticks(x, t.index, rotation=30, ha="right")
    ax.set_ylabel("failures (%)")
    ax.set_title(f"Held-out seed {a.seed}, {a.runs} environments per density")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "ablation.png", dpi=110)
    flight_figure(flown, out)


if __name__ == "__main__":
    main()
