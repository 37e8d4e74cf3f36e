"""The picture of docs/performance.md: where a study's time goes, stage by stage and per step.

    cargo run --release --example stage_costs > stages.md
    cargo run --release --example stage_costs -- 300 optimal,flc,apf,dwa,vfh,tangentbug > stages6.md
    .venv/bin/python examples/stage_figure.py stages.md stages6.md --figure docs/img/stage_costs.png

The first table (the default study) gives the left panel: each stage's seconds on one thread
and its share. The second (any planners) gives the right: each planner's cost per step, beside
the path follower's (`optimal`), the least a step costs (the common loop: motion, judging,
metrics and the clearance sensing).
"""
from __future__ import annotations

import argparse
import re
from pathlib import Path

ROW = re.compile(r"^\| (?P<stage>[^|]+?) \| (?P<secs>[0-9.]+) s \| (?P<share>[0-9]+) % \| (?P<unit>[^|]*)\|$")
STEPS = re.compile(r"(?P<steps>[0-9]+) steps, (?P<us>[0-9.]+) µs per step")


def parse(text: str) -> list[dict]:
    """The rows of a `stage_costs` table (its `total` last): stage, seconds, share (%), and for
    a planner's flights its planner, steps and µs per step. Raises ValueError when there is no
    table."""
    rows = []
    for line in text.splitlines():
        m = ROW.match(line.strip())
        if not m:
            continue
        row = {"stage": m["stage"], "seconds": float(m["secs"]), "share": int(m["share"])}
        s = STEPS.search(m["unit"])
        if s:
            row["planner"] = m["stage"].split(" flights")[0]
            row["steps"] = int(s["steps"])
            row["us_per_step"] = float(s["us"])
        rows.append(row)
    if not rows:
        raise ValueError("no stage_costs table in the input (run `cargo run --release --example stage_costs`)")
    return rows


def short(stage: str) -> str:
    """A stage's name without its parenthesis."""
    return stage.split(" (")[0]


def figure(default: list[dict], planners: list[dict], path: Path) -> None:
    import fuzzypilot.plot as fpp

    plt = fpp._plt()
    fig, (left, right) = plt.subplots(1, 2, figsize=(13, 4.6))
    stages = [r for r in default if r["stage"] != "total"]
    names = [short(r["stage"]) for r in stages][::-1]
    secs = [r["seconds"] for r in stages][::-1]
    total = next((r["seconds"] for r in default if r["stage"] == "total"), sum(secs))
    bars = left.barh(names, secs, color="#4c72b0")
    for b, r in zip(bars, stages[::-1]):
        left.text(b.get_width(), b.get_y() + b.get_height() / 2, f" {r['seconds']:.2f} s ({r['share']} %)",
                  va="center", fontsize=9)
    left.set_xlim(0, max(secs) * 1.35)
    left.set_xlabel("seconds on one thread")
    left.set_title(f"default study, one thread: {total:.2f} s")
    flown = [r for r in planners if "us_per_step" in r]
    flown.sort(key=lambda r: r["us_per_step"])
    floor = next((r["us_per_step"] for r in flown if r["planner"] == "optimal"), None)
    bars = right.bar([r["planner"] for r in flown], [r["us_per_step"] for r in flown], color="#dd8452")
    for b, r in zip(bars, flown):
        right.text(b.get_x() + b.get_width() / 2, b.get_height(), f"{r['us_per_step']:.2f}",
                   ha="center", va="bottom", fontsize=9)
    if floor is not None:
        right.axhline(floor, color="0.3", lw=1, ls="--")
        right.text(-0.4, floor * 1.9, "dashed: the follower's step,\nthe loop every step runs",
                   ha="left", va="bottom", fontsize=8, color="0.3")
    right.set_ylabel("µs per step, one thread")
    right.set_title("cost of a step by planner")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("default", type=Path, help="stage_costs output for the default study")
    ap.add_argument("planners", type=Path, help="stage_costs output for the planners to compare")
    ap.add_argument("--figure", type=Path, default=Path("docs/img/stage_costs.png"))
    a = ap.parse_args(argv)
    figure(parse(a.default.read_text()), parse(a.planners.read_text()), a.figure)
    print(f"wrote {a.figure}")


if __name__ == "__main__":
    main()
