"""A genetic fuzzy system: learns an FLC's rules, not only its terms.

    python -m fuzzypilot.gfs --controller examples/flc_vocab.fll --config examples/vocab_route.toml \\
        --trials 200 --runs 50 --seed 1000 --out gfs

The genome is mixed:

- **consequents**: for every rule of the starting controller, the term each of its outputs
  takes (categorical over that output's terms);
- **added rules**: ``--slots`` free rules, each ``if A [and B] then heading_change is h [and
  speed is s]``, where ``A`` and ``B`` are any ``variable is term`` of the controller's inputs
  (so also the vocabulary's inputs the file declares: ``left_distance``, ``free_ahead``, ...) and
  a slot with neither consequent is off;
- **terms**: optionally (``--variables``) the breakpoints of chosen variables, as the log-gaps
  of ``fuzzypilot.tune`` (every point a valid, ordered set of terms).

The search is optuna's ``NSGAIISampler`` used with one objective: a genetic algorithm (elitist
selection by rank, uniform crossover of parents, each gene mutated with probability one over
the genome's length) that samples categorical and float genes natively, which CMA-ES and the
Gaussian-process samplers do not, and keeps its population in the same SQLite storage as the
tuner, so a killed run resumes. The first generation is the starting controller and mutants of
it (a few genes changed each, drawn from the tuning seed): a random rule base flies into the
first wall, so random first generations waste the budget.

Objective and seed discipline as in ``fuzzypilot.tune`` (the same ``score``, held-out seeds
refused). Writes ``best.fll`` (loadable through a study config's ``controller``),
``trials.csv`` and ``objective.png`` into ``--out``.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import re
import shutil
import sys
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

import fuzzypilot as fp
from .tune import TuneError, _apply, _describe, _write_config, check_seed_and_weights, load_base, score

OFF = "-"
#: Where optuna's NSGA-II keeps a trial's generation (its system attribute).
GENERATION_KEY = "NSGAIISampler:generation"
_THEN = re.compile(r"^(?P<head>.*\bthen\b)(?P<tail>.*?)(?P<weight>\s+with\s+\S+)?$")
_PROP = re.compile(r"^\s*(?P<var>\w+)\s+is\s+(?P<term>\w+)\s*$")


@dataclass
class _Genome:
    """The genes: names, their choices (categorical) or bounds (float), and the start point."""

    choices: Dict[str, List[str]]
    bounds: Dict[str, tuple]
    start: Dict[str, object]

    def names(self) -> List[str]:
        return [*self.choices, *self.bounds]


def _consequents(rule: str) -> tuple:
    """Splits `if ... then o1 is a and o2 is b [with w]` into its head, the (output, term)
    pairs and the weight suffix; a consequent with hedges or `or` is not a gene."""
    m = _THEN.match(rule.strip())
    if m is None:
        raise TuneError(f"rule without `then`: {rule}")
    pairs = []
    for part in m["tail"].split(" and "):
        p = _PROP.match(part)
        if p is None:
            return m["head"], None, m["weight"] or ""
        pairs.append((p["var"], p["term"]))
    return m["head"], pairs, m["weight"] or ""


def _genome(fis_json: dict, slots: int, specs) -> _Genome:
    outs = {v["name"]: [t["name"] for t in v["terms"]] for v in fis_json["outputs"]}
    for need in ("heading_change", "speed"):
        if need not in outs:
            raise TuneError(f"the controller has no output `{need}` (it has {', '.join(outs)})")
    choices: Dict[str, List[str]] = {}
    start: Dict[str, object] = {}
    for b, block in enumerate(fis_json["rule_blocks"]):
        for r, rule in enumerate(block["rules"]):
            _, pairs, _ = _consequents(rule)
            for out, term in pairs or []:
                if out in outs and term in outs[out]:
                    name = f"b{b}.r{r}.{out}"
                    choices[name], start[name] = outs[out], term
    props = [f"{v['name']}:{t['name']}" for v in fis_json["inputs"] for t in v["terms"]]
    for k in range(slots):
        for g, opts in (("if", props), ("and", [OFF, *props]),
                        ("heading_change", [OFF, *outs["heading_change"]]),
                        ("speed", [OFF, *outs["speed"]])):
            choices[f"slot{k}.{g}"] = opts
            start[f"slot{k}.{g}"] = OFF if g != "if" else props[0]
    bounds = {}
    for s in specs:
        z0 = np.log(s.gaps() / s.gaps().mean())
        for i, v in enumerate(z0):
            name = f"{s.name}.gap{i}"
            bounds[name] = (float(v) - math.log(4.0), float(v) + math.log(4.0))
            start[name] = float(v)
    return _Genome(choices, bounds, start)


def _slot_rule(params: dict, k: int) -> Optional[str]:
    then = [f"{o} is {params[f'slot{k}.{o}']}" for o in ("heading_change", "speed")
            if params[f"slot{k}.{o}"] != OFF]
    if not then:
        return None
    when = [params[f"slot{k}.if"]]
    if params[f"slot{k}.and"] != OFF:
        when.append(params[f"slot{k}.and"])
    cond = " and ".join("{} is {}".format(*p.split(":")) for p in when)
    return f"if {cond} then {' and '.join(then)}"


def build(fis_json: dict, params: dict, slots: int, specs) -> dict:
    """The controller (FIS JSON) a genome's values describe."""
    new = json.loads(json.dumps(fis_json))
    for b, block in enumerate(new["rule_blocks"]):
        rules = []
        for r, rule in enumerate(block["rules"]):
            head, pairs, weight = _consequents(rule)
            if pairs is not None:
                pairs = [(o, params.get(f"b{b}.r{r}.{o}", t)) for o, t in pairs]
                rule = head + " " + " and ".join(f"{o} is {t}" for o, t in pairs) + weight
            rules.append(rule)
        block["rules"] = rules
    added = [r for k in range(slots) if (r := _slot_rule(params, k)) is not None]
    new["rule_blocks"][-1]["rules"].extend(added)
    if specs:
        new = _apply(new, specs, [np.array([params[f"{s.name}.gap{i}"]
                                            for i in range(len(s.gaps()))]) for s in specs])
    return new


def _mutants(genome: _Genome, count: int, rng: np.random.Generator) -> List[dict]:
    """`count` copies of the start point with 1 + Poisson(2) genes changed each."""
    names = genome.names()
    out = []
    for _ in range(count):
        p = dict(genome.start)
        for n in rng.choice(names, size=min(len(names), 1 + rng.poisson(2.0)), replace=False):
            n = str(n)
            if n in genome.choices:
                opts = [c for c in genome.choices[n] if c != p[n]]
                p[n] = str(opts[rng.integers(len(opts))]) if opts else p[n]
                if n.startswith("slot") and p[n] != OFF and n.endswith((".heading_change", ".speed")):
                    k = n.split(".")[0]
                    opts = genome.choices[f"{k}.if"]
                    p[f"{k}.if"] = str(opts[rng.integers(len(opts))])
            else:
                lo, hi = genome.bounds[n]
                p[n] = float(np.clip(p[n] + rng.normal(0.0, 0.3), lo, hi))
        out.append(p)
    return out


def learn(*, controller: str, config: Optional[str] = None, slots: int = 8,
          variables: Sequence[str] = (), mirror: bool = True, trials: int = 200, runs: int = 50,
          seed: int = 1000, population: int = 20, densities: Optional[Sequence[str]] = None,
          weights: Sequence[float] = (1.0, 0.1, 0.01), storage: Optional[str] = None,
          out: str = "gfs", threads: Optional[int] = None, progress: bool = True) -> dict:
    """Runs (or resumes) the rule search; returns the best trial's scores and writes
    ``best.fll``, ``trials.csv`` and ``objective.png`` into ``out``."""
    import optuna

    if trials < 1 or runs < 1 or population < 2 or slots < 0:
        raise TuneError(f"the budget is empty: trials={trials}, runs={runs}, population="
                        f"{population}, slots={slots} (trials and runs at least 1, population "
                        "at least 2, slots not negative)")
    check_seed_and_weights(seed, weights)
    base = load_base(config)
    base.pop("controller", None)  # the genome's controller replaces it
    fis_json = json.loads(fp.Fis.load(controller).to_json())
    specs = _describe(fis_json, variables, mirror) if variables else []
    genome = _genome(fis_json, slots, specs)
    outdir = Path(out)
    outdir.mkdir(parents=True, exist_ok=True)
    storage = storage or f"sqlite:///{(outdir / 'study.db').resolve()}"
    if "://" not in storage:
        storage = f"sqlite:///{Path(storage).resolve()}"
    optuna.logging.set_verbosity(optuna.logging.WARNING)

    def sampler_for(n: int):
        # Seeded by the trial's number (the population lives in the storage), so a resumed
        # run draws what an uninterrupted one would.
        return optuna.samplers.NSGAIISampler(
            population_size=population, seed=seed * 100_003 + n,
            crossover=optuna.samplers.nsgaii.UniformCrossover())

    try:
        study = optuna.create_study(storage=storage, study_name="fuzzypilot-gfs",
                                    sampler=sampler_for(0), direction="minimize",
                                    load_if_exists=True)
    except Exception as e:
        raise TuneError(f"storage {storage}: not an optuna study database ({type(e).__name__})") from None
    meta = {"controller": str(Path(controller).resolve()), "seed": seed, "runs": runs,
            "slots": slots, "variables": list(variables), "population": population,
            "weights": list(weights), "densities": list(densities or [])}
    old = study.user_attrs.get("meta")
    if old is not None and old != meta:
        raise TuneError(f"storage {storage}: the study was made with other settings ({old}); "
                        "use another --out")
    study.set_user_attr("meta", meta)
    for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
        study._storage.set_trial_state_values(t._trial_id, optuna.trial.TrialState.FAIL)
    if not study.trials:
        study.enqueue_trial(genome.start)
        for p in _mutants(genome, population - 1, np.random.default_rng(seed)):
            study.enqueue_trial(p)

    work = Path(tempfile.mkdtemp(prefix="fuzzypilot-gfs-"))

    def objective(trial):
        if "fixed_params" in trial.storage.get_trial_system_attrs(trial._trial_id):
            # An enqueued member of the first generation: NSGA-II counts only trials that carry
            # its generation, and would otherwise breed its first parents at random.
            trial.storage.set_trial_system_attr(trial._trial_id, GENERATION_KEY, 0)
        params = {n: trial.suggest_categorical(n, c) for n, c in genome.choices.items()}
        params.update({n: trial.suggest_float(n, *b) for n, b in genome.bounds.items()})
        fll = work / f"trial{trial.number}.fll"
        fll.write_text(fp.Fis.from_string(json.dumps(build(fis_json, params, slots, specs)),
                                          "json").to_string("fll"))
        cfg = work / f"trial{trial.number}.toml"
        _write_config(base, cfg, fll)
        table = fp.montecarlo(runs=runs, seed=seed, planners=["flc"], densities=densities,
                              threads=threads, config=str(cfg)).runs
        s = score(table, weights)
        for k, v in s.items():
            trial.set_user_attr(k, v)
        return s["objective"]

    def complete():
        return [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]

    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=trials, initial=len(complete()), desc="rule search", unit="trial")
    try:
        while len(complete()) < trials:
            study.sampler = sampler_for(len(study.trials))
            study.optimize(objective, n_trials=1)
            if bar is not None:
                bar.n = len(complete())
                bar.set_postfix(best=f"{study.best_value:.4f}")
                bar.refresh()
    finally:
        if bar is not None:
            bar.close()
        shutil.rmtree(work, ignore_errors=True)
    done = complete()
    best = min(done, key=lambda t: (t.value, t.number))
    _write(outdir, done, best, genome, fis_json, slots, specs, meta, controller)
    return {"best_trial": best.number, **best.user_attrs, "trials": len(done),
            "baseline": done[0].user_attrs if done[0].number == 0 else None}


def _write(outdir, done, best, genome, fis_json, slots, specs, meta, controller) -> None:
    names = genome.names()
    with open(outdir / "trials.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["trial", "objective", "failure_rate", "mean_excess", "control_effort", *names])
        for t in done:
            a = t.user_attrs
            w.writerow([t.number, repr(t.value), repr(a["failure_rate"]), repr(a["mean_excess"]),
                        repr(a["control_effort"]), *[t.params[n] for n in names]])
    changed = [n for n in genome.choices if best.params[n] != genome.start[n]
               and not n.startswith("slot")]
    added = [r for k in range(slots) if (r := _slot_rule(best.params, k)) is not None]
    a = best.user_attrs
    header = (f"# Produced by `python -m fuzzypilot.gfs` (NSGA-II, optuna) from {Path(controller).name}: "
              f"tuning seed {meta['seed']}, {meta['runs']} environments per density, {len(done)} "
              f"trials, population {meta['population']};\n# objective {meta['weights'][0]} * failure "
              f"rate + {meta['weights'][1]} * mean excess distance + {meta['weights'][2]} * control "
              f"effort; best trial {best.number}: failure rate {a['failure_rate']:.4f}, excess "
              f"{a['mean_excess']:.4f}, effort {a['control_effort']:.5f}.\n# {len(changed)} "
              f"consequents changed, {len(added)} rules added"
              + (f", terms of {', '.join(meta['variables'])} moved" if meta["variables"] else "")
              + ".\n")
    fis = fp.Fis.from_string(json.dumps(build(fis_json, best.params, slots, specs)), "json")
    (outdir / "best.fll").write_text(header + fis.to_string("fll"))
    try:
        from . import plot

        plt = plot._plt()
    except ImportError:
        return
    fig, ax = plt.subplots(figsize=(7, 4))
    x = [t.number for t in done]
    y = [t.value for t in done]
    ax.plot(x, y, ".", color="0.5", label="trial")
    ax.plot(x, np.minimum.accumulate(y), "-", color="tab:blue", label="best so far")
    ax.set_xlabel("trial")
    ax.set_ylabel("objective")
    ax.set_title("Rule search (NSGA-II) of the FLC")
    ax.legend()
    fig.tight_layout()
    fig.savefig(outdir / "objective.png", dpi=110)
    plt.close(fig)


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="python -m fuzzypilot.gfs", description=__doc__.split("\n\n")[0])
    p.add_argument("--controller", required=True, help="FIS file to start from")
    p.add_argument("--config", help="base study TOML (its controller is replaced)")
    p.add_argument("--slots", type=int, default=8, help="rules the search may add")
    p.add_argument("--variables", default="", help="variables whose terms move too (comma-separated)")
    p.add_argument("--no-mirror", action="store_true", help="move negative terms independently")
    p.add_argument("--trials", type=int, default=200)
    p.add_argument("--runs", type=int, default=50, help="environments per density per trial")
    p.add_argument("--population", type=int, default=20)
    p.add_argument("--seed", type=int, default=1000, help="tuning master seed")
    p.add_argument("--densities", help="comma-separated (default all three)")
    p.add_argument("--weights", default="1,0.1,0.01", help="failure rate, excess distance, effort")
    p.add_argument("--storage", help="optuna storage URL or SQLite file (default OUT/study.db)")
    p.add_argument("--threads", type=int)
    p.add_argument("--out", default="gfs")
    a = p.parse_args(argv)
    try:
        weights = [float(w) for w in a.weights.split(",")]
        r = learn(controller=a.controller, config=a.config, slots=a.slots,
                  variables=[v for v in a.variables.split(",") if v], mirror=not a.no_mirror,
                  trials=a.trials, runs=a.runs, seed=a.seed, population=a.population,
                  densities=a.densities.split(",") if a.densities else None, weights=weights,
                  storage=a.storage, out=a.out, threads=a.threads)
    except (ValueError, fp.FuzzyPilotError) as e:  # TuneError and bad --weights are ValueErrors
        print(f"error: {e}", file=sys.stderr)
        return 1
    b = r["baseline"]
    if b:
        print(f"baseline (trial 0): objective {b['objective']:.4f}, failure rate {b['failure_rate']:.4f}")
    print(f"best (trial {r['best_trial']} of {r['trials']}): objective {r['objective']:.4f}, "
          f"failure rate {r['failure_rate']:.4f}, excess {r['mean_excess']:.4f}, "
          f"effort {r['control_effort']:.5f}")
    print(f"wrote {a.out}/best.fll, trials.csv, objective.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
