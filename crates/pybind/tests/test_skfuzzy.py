"""The paper's controller against an independent Mamdani evaluation built from
scikit-fuzzy's membership, aggregation and defuzzification functions."""

import json
import numpy as np
import pytest
import skfuzzy as fuzz

import fuzzypilot as fp


def mf(term, x):
    p = [term[k] for k in ("a", "b", "c", "d") if k in term]
    if term["type"] == "Triangle":
        return fuzz.trimf(x, p)
    if term["type"] == "Trapezoid":
        return fuzz.trapmf(x, p)
    raise AssertionError(term["type"])


def reference(desc, row, steps):
    inputs = {v["name"]: v for v in desc["inputs"]}
    outputs = {v["name"]: v for v in desc["outputs"]}
    grade = {}
    for name, v in inputs.items():
        x = np.clip(row[name], v["min"], v["max"])
        for t in v["terms"]:
            grade[(name, t["name"])] = float(mf(t, np.array([x]))[0])
    universes = {n: np.linspace(v["min"], v["max"], steps + 1) for n, v in outputs.items()}
    agg = {n: np.zeros_like(u) for n, u in universes.items()}
    for rule in desc["rule_blocks"][0]["rules"]:
        ante, cons = rule[3:].split(" then ")
        level = min(grade[tuple(p.split(" is "))] for p in ante.split(" and "))
        for c in cons.split(" and "):
            o, t = c.split(" is ")
            term = next(x for x in outputs[o]["terms"] if x["name"] == t)
            agg[o] = np.fmax(agg[o], np.fmin(level, mf(term, universes[o])))
    return {o: fuzz.defuzz(universes[o], agg[o], "centroid") for o in outputs}


def test_paper_controller_agrees_with_scikit_fuzzy():
    fis = fp.Fis.paper()
    desc = json.loads(fis.to_json())
    rng = np.random.default_rng(7)
    worst = 0.0
    for _ in range(150):
        row = {"obstacle_distance": rng.choice([rng.uniform(0, 55), 100.0]), "obstacle_angle": rng.uniform(-90, 90),
               "target_distance": rng.uniform(0, 4000), "target_angle": rng.uniform(-180, 180)}
        ours = fis.evaluate(row)
        ref = reference(desc, row, 60_000)
        for o, v in ref.items():
            rng_width = next(x for x in desc["outputs"] if x["name"] == o)
            width = rng_width["max"] - rng_width["min"]
            worst = max(worst, abs(ours[o] - v) / width)
    # scikit-fuzzy integrates the sampled aggregate with the trapezoid rule: its error at
    # 60,000 samples is well below 1e-6 of the range; ours is exact.
    assert worst < 1e-6, worst


def test_a_second_system_tipping_agrees_with_scikit_fuzzy():
    fll = """Engine: tipper
InputVariable: service
  range: 0 10
  term: poor Triangle 0 0 5
  term: average Triangle 0 5 10
  term: good Triangle 5 10 10
InputVariable: food
  range: 0 10
  term: bad Trapezoid 0 0 1 3
  term: ok Triangle 1 5 9
  term: great Trapezoid 7 9 10 10
OutputVariable: tip
  range: 0 25
  aggregation: Maximum
  defuzzifier: Centroid 100
  default: nan
  term: low Triangle 0 0 13
  term: medium Triangle 0 13 25
  term: high Triangle 13 25 25
RuleBlock: r
  conjunction: Minimum
  disjunction: Maximum
  implication: Minimum
  rule: if service is poor or food is bad then tip is low
  rule: if service is average then tip is medium
  rule: if service is good or food is great then tip is high
"""
    fis = fp.Fis.from_string(fll, "fll")
    x = np.linspace(0, 25, 250_001)
    lo, mid, hi = fuzz.trimf(x, [0, 0, 13]), fuzz.trimf(x, [0, 13, 25]), fuzz.trimf(x, [13, 25, 25])
    for s, f in [(6.5, 9.8), (1.0, 2.0), (9.0, 4.0), (3.3, 7.7)]:
        sv, fv = np.array([s]), np.array([f])
        poor, avg, good = (fuzz.trimf(sv, p)[0] for p in ([0, 0, 5], [0, 5, 10], [5, 10, 10]))
        bad, great = fuzz.trapmf(fv, [0, 0, 1, 3])[0], fuzz.trapmf(fv, [7, 9, 10, 10])[0]
        agg = np.fmax(np.fmin(max(poor, bad), lo), np.fmax(np.fmin(avg, mid), np.fmin(max(good, great), hi)))
        ref = fuzz.defuzz(x, agg, "centroid")
        assert fis.evaluate({"service": s, "food": f})["tip"] == pytest.approx(ref, abs=1e-6)
