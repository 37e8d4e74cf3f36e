"""Tuning of the FLC's membership functions (or a reactive planner's gains: apf, dwa, vfh,
tangentbug) by CMA-ES, the instrument the paper names ("tuned based on the distance travelled
... until the quality reached a plateau").

    python -m fuzzypilot.tune --trials 120 --runs 30 --seed 1000 --out tune_flc
    python -m fuzzypilot.tune --target apf --trials 120 --runs 30 --seed 1000 --out tune_apf
    python -m fuzzypilot.tune --target dwa --trials 200 --runs 50 --seed 1000 --out tune_dwa

The optimiser is optuna's CMA-ES sampler (the ``cmaes`` package behind it) with an SQLite study
file as its storage: a killed run keeps every finished trial and resumes where it stopped, and
several machines can share one study through a database URL (``--storage``). Every trial is one
in-process study on the tuning seed's environments, generated once (``fp.Environments``, about
2 GB for 300 per density) and flown by every trial: no process start, no recompilation and no
generation per trial.

Parameters: the breakpoints of every term of the chosen variables, as the log-gaps between
consecutive distinct breakpoints, normalised to the variable's range. So every point of the
space is a valid controller: breakpoints stay ordered and inside the range, terms that overlap
keep overlapping, and the starting point is the controller itself. With ``mirror`` (the default)
a variable symmetric about 0 keeps each negative term the mirror of its positive twin.

Objective (smaller is better), on the tuning seed only: ``w_f * failure rate + w_d * mean excess
distance of the reached flights + w_c * mean control effort`` (weights ``--weights``, default
1, 0.1, 0.01: failures first). The seeds the docs report results on (0, 2000, 5000, 7000, 9000 and the confirmation seed 8000) are refused.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import sys
import shutil
import tempfile
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional, Sequence

import numpy as np

import fuzzypilot as fp

#: Master seeds whose results the docs report: never tuned on. 8000 is the confirmation seed
#: of docs/reproduction.md, which no tuning and no design decision has used.
HELD_OUT_SEEDS = (0, 2000, 5000, 7000, 8000, 9000)
DEFAULT_VARIABLES = ("obstacle_distance", "obstacle_angle", "heading_change")
#: The tuned gains of every planner target, as (name, low, high); the search is in their
#: logarithms. Safety radii stay at r_f / 2 (the 20 m gap ruling) and are not tuned.
GAINS = {
    "apf": (("k_att", 0.1, 10.0), ("k_rep", 10.0, 1000.0), ("rho0_m", 10.0, 50.0)),
    "dwa": (("heading_weight", 0.01, 2.0), ("speed_weight", 0.05, 10.0),
            ("clearance_weight", 0.05, 10.0), ("horizon_s", 1.0, 8.0)),
    "vfh": (("mu_target", 0.5, 50.0), ("mu_heading", 0.2, 20.0),
            ("mu_previous", 0.2, 20.0), ("threshold_high", 1.5, 20.0)),
    "tangentbug": (("follow_m", 13.0, 40.0), ("follow_gain", 0.01, 1.0),
                   ("switch_m", 0.5, 50.0), ("leave_m", 0.5, 20.0)),
}
#: Where each target's search starts unless the config sets a gain: the settings of
#: examples/local_anchors.toml, read from the one copy the Rust crate holds.
ANCHORS = tomllib.loads(fp._core.local_anchors())
TARGETS = ("flc", *GAINS)


class TuneError(ValueError):
    """Bad tuning input (unknown variable, empty budget, no parameter to tune, bad storage)."""


@dataclass
class _Var:
    """One variable's breakpoints as a gap vector."""

    index: tuple  # ("inputs" | "outputs", position)
    name: str
    lo: float
    hi: float
    positions: List[float]  # the free breakpoints, in (lo, hi)
    mirror: bool

    def gaps(self) -> np.ndarray:
        p = [self.lo] + self.positions + [self.hi]
        return np.diff(p)

    def decode(self, z: np.ndarray) -> List[float]:
        g = np.exp(z)
        g *= (self.hi - self.lo) / g.sum()
        return list(self.lo + np.cumsum(g)[:-1])


def _breakpoints(term: dict) -> List[str]:
    keys = {"Triangle": "abc", "Trapezoid": "abcd"}.get(term["type"])
    if keys is None:
        raise TuneError(f"term {term['name']} is a {term['type']}; the tuner moves only "
                        "Triangle and Trapezoid terms")
    return list(keys)


def _describe(fis_json: dict, variables: Sequence[str], mirror: bool) -> List[_Var]:
    found = {}
    for kind in ("inputs", "outputs"):
        for i, v in enumerate(fis_json[kind]):
            found[v["name"]] = (kind, i)
    out = []
    for name in variables:
        if name not in found:
            raise TuneError(f"unknown variable `{name}` (the controller has {', '.join(found)})")
        kind, i = found[name]
        v = fis_json[kind][i]
        lo, hi = float(v["min"]), float(v["max"])
        pts = sorted({float(t[k]) for t in v["terms"] for k in _breakpoints(t)})
        sym = mirror and math.isclose(lo, -hi) and all(
            any(math.isclose(-p, q, abs_tol=1e-9) for q in pts) for p in pts)
        if sym:
            lo = 0.0
        free = [p for p in pts if lo < p < hi]
        if not free:
            raise TuneError(f"variable `{name}` has no breakpoint inside its range to tune")
        out.append(_Var((kind, i), name, lo, hi, free, sym))
    return out


def _apply(fis_json: dict, specs: List[_Var], zs: List[np.ndarray]) -> dict:
    new = json.loads(json.dumps(fis_json))
    for spec, z in zip(specs, zs):
        moved = dict(zip(spec.positions, spec.decode(z)))
        kind, i = spec.index
        for t in new[kind][i]["terms"]:
            for k in _breakpoints(t):
                x = float(t[k])
                if x in moved:
                    t[k] = moved[x]
                elif spec.mirror and -x in moved:
                    t[k] = -moved[-x]
    return new


def check_seed_and_weights(seed: int, weights: Sequence[float]) -> None:
    """The checks every search shares: a tuning seed, and three usable weights."""
    if seed in HELD_OUT_SEEDS:
        raise TuneError(f"seed {seed} is held out (the docs report results on seeds "
                        f"{', '.join(map(str, HELD_OUT_SEEDS))}); tune on another seed")
    if len(weights) != 3 or not all(math.isfinite(w) and w >= 0 for w in weights):
        raise TuneError(f"weights must be three non-negative numbers, got {list(weights)}")


def load_base(config: Optional[str]) -> dict:
    """The base study config (empty without one); a bad file is a TuneError naming it."""
    if config is None:
        return {}
    try:
        return tomllib.loads(Path(config).read_text())
    except (OSError, tomllib.TOMLDecodeError) as e:
        raise TuneError(f"{config}: {e}") from None


def _toml_value(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(v)
    return json.dumps(str(v))


def _write_config(base: dict, path: Path, controller: Optional[Path],
                  gains: Optional[dict] = None, section: str = "apf") -> None:
    cfg = json.loads(json.dumps(base))
    if controller is not None:
        cfg["controller"] = str(controller)
    if gains is not None:
        cfg.setdefault(section, {}).update(gains)
    import tomli_w

    path.write_text(tomli_w.dumps(cfg))


def score(runs, weights=(1.0, 0.1, 0.01)) -> Dict[str, float]:
    """Failure rate, mean excess distance of reached flights, mean control effort and the
    weighted objective of one study's runs table."""
    outcome = np.asarray(runs["outcome"])
    fail = float(np.mean(outcome != "reached"))
    j = np.asarray(runs["optimality"], dtype=float)
    j = j[np.isfinite(j)]
    excess = float(np.mean(j - 1.0)) if len(j) else 1.0
    c = float(np.mean(np.asarray(runs["control_effort"], dtype=float)))
    w_f, w_d, w_c = weights
    return {"failure_rate": fail, "mean_excess": excess, "control_effort": c,
            "objective": w_f * fail + w_d * excess + w_c * c}


def tune(*, target: str = "flc", controller: Optional[str] = None,
         variables: Sequence[str] = DEFAULT_VARIABLES, mirror: bool = True, trials: int = 60,
         runs: int = 30, seed: int = 1000, densities: Optional[Sequence[str]] = None,
         weights: Sequence[float] = (1.0, 0.1, 0.01), config: Optional[str] = None,
         storage: Optional[str] = None, study_name: Optional[str] = None, out: str = "tune",
         threads: Optional[int] = None, sigma: float = 0.3, progress: bool = True,
         client=None, batch: Optional[int] = None) -> dict:
    """Runs (or resumes) a tuning study; returns the best trial's scores and writes into
    ``out``: ``best.fll`` (FLC) or ``best_<target>.toml`` (a planner's gains), ``trials.csv``, ``objective.png``
    and, for the FLC, ``membership.png`` (tuned against original).

    With a dask ``client`` (``fuzzypilot.campaign.connect()``), ``batch`` trials at a time
    (default: CMA-ES's population) are asked of the sampler, their studies run together on the
    cluster as campaign chunks, and then told: CMA-ES updates once per population, so this
    draws the same trials as the one-at-a-time loop."""
    import optuna

    if target not in TARGETS:
        raise TuneError(f"unknown target `{target}` (expected {', '.join(TARGETS)})")
    if trials < 1 or runs < 1:
        raise TuneError(f"the budget is empty: trials={trials}, runs={runs} (both must be at least 1)")
    check_seed_and_weights(seed, weights)
    if not 0 < sigma < 5:
        raise TuneError(f"sigma must be in (0, 5), got {sigma}")

    base = load_base(config)
    if config is not None and "controller" in base:
        # Resolve it as the study would, relative to the config file.
        c = Path(base.pop("controller"))
        controller = controller or str(c if c.is_absolute() else Path(config).parent / c)
    outdir = Path(out)
    outdir.mkdir(parents=True, exist_ok=True)
    fis = fp.Fis.load(controller) if controller else fp.Fis.paper()
    fis_json = json.loads(fis.to_json())
    specs = _describe(fis_json, variables, mirror) if target == "flc" else []

    names, x0, bounds = _search_space(target, specs, base)

    storage = storage or f"sqlite:///{(outdir / 'study.db').resolve()}"
    if "://" not in storage:
        storage = f"sqlite:///{Path(storage).resolve()}"
    study_name = study_name or f"fuzzypilot-{target}"
    def sampler_for(n: int):
        # A fresh sampler per trial, seeded by the trial's number: CMA-ES keeps its state in
        # the storage, so a resumed run draws exactly what an uninterrupted one would have.
        import warnings

        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # x0 / sigma0 are deprecated in optuna >= 4.9
            return optuna.samplers.CmaEsSampler(x0=x0, sigma0=sigma, seed=seed * 100_003 + n,
                                                warn_independent_sampling=False)

    meta = {"target": target, "seed": seed, "runs": runs, "variables": list(variables),
            "mirror": mirror, "weights": list(weights), "densities": list(densities or [])}
    study = _open_study(storage, study_name, sampler_for(0), meta)

    work = Path(tempfile.mkdtemp(prefix="fuzzypilot-tune-"))

    def trial_config(params: Dict[str, float], tag: str) -> Path:
        cfg_path = work / f"{tag}.toml"
        if target == "flc":
            zs, k = [], 0
            for s in specs:
                n = len(s.gaps())
                zs.append(np.array([params[names[k + i]] for i in range(n)]))
                k += n
            fll = work / f"{tag}.fll"
            fll.write_text(fp.Fis.from_string(json.dumps(_apply(fis_json, specs, zs)), "json").to_string("fll"))
            _write_config(base, cfg_path, fll, None)
        else:
            _write_config(base, cfg_path, None, {g: math.exp(params[g]) for g in names}, target)
        return cfg_path

    held: List[fp.Environments] = []  # generated at the first local score, flown by every one

    def evaluate(params: Dict[str, float], tag: str) -> Dict[str, float]:
        cfg_path = trial_config(params, tag)
        if not held:  # a trial changes the controller or gains, never the worlds
            held.append(fp.Environments(runs, seed=seed, densities=densities, threads=threads,
                                        config=str(cfg_path)))
        study_runs = held[0].fly([target], threads=threads, config=str(cfg_path)).runs
        return score(study_runs, weights)

    def record(trial, s: Dict[str, float]) -> float:
        for k, v in s.items():
            trial.set_user_attr(k, v)
        return s["objective"]

    def objective(trial):
        params = {n: trial.suggest_float(n, *bounds[n]) for n in names}
        return record(trial, evaluate(params, f"trial{trial.number}"))

    done = len([t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE])
    if done == 0:
        study.enqueue_trial(x0)  # the starting controller is trial 0: the baseline
    bar = None
    if progress and trials > done:
        from tqdm import tqdm

        bar = tqdm(total=trials, initial=done, desc=f"tuning {target}", unit="trial")
    popsize = 4 + math.floor(3 * math.log(len(names)))
    try:
        while done < trials:
            # The baseline (trial 0) goes alone: the sampler learns the search space from it.
            if client is None or done == 0:
                study.sampler = sampler_for(len(study.trials))
                study.optimize(objective, n_trials=1)
            else:
                from . import campaign

                asked = []
                for _ in range(min(batch or popsize, trials - done)):
                    study.sampler = sampler_for(len(study.trials))
                    t = study.ask()
                    asked.append((t, {n: t.suggest_float(n, *bounds[n]) for n in names}))
                tables = campaign.run_many(client, [
                    dict(runs=runs, seed=seed, planners=[target], densities=densities,
                         config=str(trial_config(p, f"trial{t.number}"))) for t, p in asked])
                for (t, _), table in zip(asked, tables):
                    study.tell(t, record(t, score(table, weights)))
            done = len([t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE])
            if bar is not None:
                bar.n = done
                bar.set_postfix(best=f"{study.best_value:.4f}")
                bar.refresh()
        if bar is not None:
            bar.close()
    finally:
        shutil.rmtree(work, ignore_errors=True)  # the trials' controller and config files
    complete = [t for t in study.trials if t.state == optuna.trial.TrialState.COMPLETE]
    best = min(complete, key=lambda t: (t.value, t.number))
    _write_outputs(outdir, target, study, complete, best, specs, names, fis_json, base, meta,
                   controller)
    return {"best_trial": best.number, **best.user_attrs, "trials": len(complete),
            "baseline": complete[0].user_attrs if complete and complete[0].number == 0 else None}


def _search_space(target: str, specs, base: dict):
    """The trial parameters' names, their starting point and their bounds, all on a log
    scale: the FLC's terms' gaps relative to their mean (a quarter to four times), or a
    planner's gains within their ranges, starting at the anchors or the base config's."""
    if target == "flc":
        names = [f"{s.name}.gap{k}" for s in specs for k in range(len(s.gaps()))]
        x0 = {n: float(v) for n, v in zip(names, np.concatenate(
            [np.log(s.gaps() / s.gaps().mean()) for s in specs]))}
        bounds = {n: (v - math.log(4.0), v + math.log(4.0)) for n, v in x0.items()}
        return names, x0, bounds
    names = [g for g, _, _ in GAINS[target]]
    g0 = {g: ANCHORS[target][g] for g in names}
    g0.update({k: v for k, v in base.get(target, {}).items() if k in g0})
    x0 = {g: math.log(g0[g]) for g in names}
    bounds = {g: (math.log(lo), math.log(hi)) for g, lo, hi in GAINS[target]}
    for g in names:
        lo, hi = bounds[g]
        x0[g] = min(max(x0[g], lo), hi)
    return names, x0, bounds


def _open_study(storage: str, study_name: str, sampler, meta: dict):
    """The optuna study in ``storage``, created or resumed; a resumed one must have been made
    with the same ``meta`` settings."""
    import optuna

    optuna.logging.set_verbosity(optuna.logging.WARNING)
    try:
        study = optuna.create_study(storage=storage, study_name=study_name, sampler=sampler,
                                    direction="minimize", load_if_exists=True)
    except Exception as e:  # sqlalchemy / optuna errors: a file that is not a study database
        raise TuneError(f"storage {storage}: not an optuna study database ({type(e).__name__}: "
                        f"{str(e).splitlines()[0]})") from None
    old = study.user_attrs.get("meta")
    if old is not None and old != meta:
        raise TuneError(f"storage {storage}: study `{study_name}` was made with other settings "
                        f"({old}); use another --study-name or --out")
    study.set_user_attr("meta", meta)
    # A trial a killed run left running is marked failed so that the sampler goes on.
    for t in study.get_trials(deepcopy=False, states=(optuna.trial.TrialState.RUNNING,)):
        study._storage.set_trial_state_values(t._trial_id, optuna.trial.TrialState.FAIL)
    return study


def _write_outputs(outdir, target, study, complete, best, specs, names, fis_json, base, meta,
                   controller):
    with open(outdir / "trials.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["trial", "objective", "failure_rate", "mean_excess", "control_effort", *names])
        for t in complete:
            a = t.user_attrs
            w.writerow([t.number, repr(t.value), repr(a["failure_rate"]), repr(a["mean_excess"]),
                        repr(a["control_effort"]), *[repr(t.params[n]) for n in names]])
    header = (f"# Produced by `python -m fuzzypilot.tune` (CMA-ES, optuna): target {target}, "
              f"tuning seed {meta['seed']}, {meta['runs']} environments per density, "
              f"{len(complete)} trials;\n# objective {meta['weights'][0]} * failure rate + "
              f"{meta['weights'][1]} * mean excess distance + {meta['weights'][2]} * control "
              f"effort; best trial {best.number}: failure rate {best.user_attrs['failure_rate']:.4f}, "
              f"excess {best.user_attrs['mean_excess']:.4f}, effort {best.user_attrs['control_effort']:.5f}.\n"
              f"# Variables tuned: {', '.join(meta['variables']) if target == 'flc' else ', '.join(names)}"
              + (f" (mirror {meta['mirror']}); started from {controller or 'the paper controller'}.\n"
                 if target == "flc" else f"; started from the base config's [{target}] settings "
                 f"({', '.join(f'{math.exp(complete[0].params[n]):g}' for n in names) if complete and complete[0].number == 0 else 'defaults'}).\n"))
    if target == "flc":
        zs, k = [], 0
        for s in specs:
            n = len(s.gaps())
            zs.append(np.array([best.params[names[k + i]] for i in range(n)]))
            k += n
        tuned = fp.Fis.from_string(json.dumps(_apply(fis_json, specs, zs)), "json")
        (outdir / "best.fll").write_text(header + tuned.to_string("fll"))
    else:
        gains = {g: math.exp(best.params[g]) for g in names}
        (outdir / f"best_{target}.toml").write_text(
            header + f"[{target}]\n" + "".join(f"{g} = {v!r}\n" for g, v in gains.items()))
    try:
        _plots(outdir, target, complete, specs, fis_json)
    except ImportError:
        pass  # matplotlib is optional; the tables are written


def _plots(outdir, target, complete, specs, fis_json):
    from . import plot

    plt = plot._plt()
    fig, ax = plt.subplots(figsize=(7, 4))
    x = [t.number for t in complete]
    y = [t.value for t in complete]
    ax.plot(x, y, ".", color="0.5", label="trial")
    ax.plot(x, np.minimum.accumulate(y), "-", color="tab:blue", label="best so far")
    ax.set_xlabel("trial")
    ax.set_ylabel("objective")
    ax.set_title(f"CMA-ES tuning of the {target.upper()}")
    ax.legend()
    fig.tight_layout()
    fig.savefig(outdir / "objective.png", dpi=110)
    plt.close(fig)
    if target == "flc":
        tuned = fp.Fis.load(str(outdir / "best.fll"))
        orig = fp.Fis.from_string(json.dumps(fis_json), "json")
        fig, axes = plt.subplots(len(specs), 1, figsize=(7, 2.6 * len(specs)), squeeze=False)
        for ax, s in zip(axes[:, 0], specs):
            kind, i = s.index
            v = fis_json[kind][i]
            xs = np.linspace(v["min"], v["max"], 801)
            for k, t in enumerate(v["terms"]):
                col = f"C{k % 10}"
                ax.plot(xs, orig.membership(s.name, t["name"], xs), "--", color=col, lw=1)
                ax.plot(xs, tuned.membership(s.name, t["name"], xs), "-", color=col, lw=1.4,
                        label=t["name"])
            ax.set_title(f"{s.name}: tuned (solid) against original (dashed)", fontsize=9)
            ax.legend(fontsize=6, ncol=4)
        fig.tight_layout()
        fig.savefig(outdir / "membership.png", dpi=110)
        plt.close(fig)


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="python -m fuzzypilot.tune", description=__doc__.split("\n\n")[0])
    p.add_argument("--target", default="flc",
                   help="flc (membership functions) or a planner's gains: apf, dwa, vfh, tangentbug")
    p.add_argument("--controller", help="FIS file to start from (default: the paper's controller)")
    p.add_argument("--variables", default=",".join(DEFAULT_VARIABLES),
                   help="variables whose terms are tuned (comma-separated)")
    p.add_argument("--no-mirror", action="store_true", help="tune negative terms independently")
    p.add_argument("--trials", type=int, default=60)
    p.add_argument("--runs", type=int, default=30, help="environments per density per trial")
    p.add_argument("--seed", type=int, default=1000, help="tuning master seed (never 0 or 2000)")
    p.add_argument("--densities", help="comma-separated (default all three)")
    p.add_argument("--weights", default="1,0.1,0.01", help="failure rate, excess distance, effort")
    p.add_argument("--config", help="base study TOML (vehicle, flight, generator ...)")
    p.add_argument("--storage", help="optuna storage URL or SQLite file (default OUT/study.db)")
    p.add_argument("--study-name")
    p.add_argument("--sigma", type=float, default=0.3, help="CMA-ES initial step (log-gap units)")
    p.add_argument("--threads", type=int)
    p.add_argument("--out", default="tune")
    a = p.parse_args(argv)
    try:
        weights = [float(w) for w in a.weights.split(",")]
    except ValueError:
        print(f"error: --weights: expected three numbers, got `{a.weights}`", file=sys.stderr)
        return 1
    try:
        r = tune(target=a.target, controller=a.controller,
                 variables=[v for v in a.variables.split(",") if v], mirror=not a.no_mirror,
                 trials=a.trials, runs=a.runs, seed=a.seed,
                 densities=a.densities.split(",") if a.densities else None, weights=weights,
                 config=a.config, storage=a.storage, study_name=a.study_name, out=a.out,
                 threads=a.threads, sigma=a.sigma)
    except (TuneError, fp.FuzzyPilotError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    b = r["baseline"]
    if b:
        print(f"baseline (trial 0): objective {b['objective']:.4f}, failure rate "
              f"{b['failure_rate']:.4f}, excess {b['mean_excess']:.4f}, effort {b['control_effort']:.5f}")
    print(f"best (trial {r['best_trial']} of {r['trials']}): objective {r['objective']:.4f}, failure rate "
          f"{r['failure_rate']:.4f}, excess {r['mean_excess']:.4f}, effort {r['control_effort']:.5f}")
    print(f"wrote {a.out}/{'best.fll' if a.target == 'flc' else f'best_{a.target}.toml'}, trials.csv, objective.png")
    return 0


if __name__ == "__main__":
    sys.exit(main())
