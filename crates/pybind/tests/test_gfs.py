"""The rule search (python -m fuzzypilot.gfs) end to end on a tiny budget: the genome's
controller, trial 0 as the starting controller, the written .fll through --config, resume and
errors."""

import json
import subprocess
import sys

import pytest

import fuzzypilot as fp
from fuzzypilot import gfs, tune
from pathlib import Path

ROOT = Path(__file__).resolve().parents[3]

VOCAB = ROOT / "examples" / "flc_vocab.fll"
ROUTE = ROOT / "examples" / "vocab_route.toml"


def _rules(fis_json):
    return [r for b in fis_json["rule_blocks"] for r in b["rules"]]


def test_a_genome_changes_consequents_and_adds_rules_over_the_vocabulary():
    j = json.loads(fp.Fis.load(str(VOCAB)).to_json())
    genome = gfs._genome(j, 2, [])
    # The start point is the file itself: every consequent as written, every slot off.
    assert _rules(gfs.build(j, genome.start, 2, [])) == _rules(j)
    first = _rules(j)[0]
    assert first == "if obstacle_distance is very_far and target_distance is far then speed is very_fast"
    p = dict(genome.start)
    p["b0.r0.speed"] = "slow"
    p["slot1.if"] = "free_ahead:blocked"
    p["slot1.and"] = "left_distance:close"
    p["slot1.heading_change"] = "negative_big"
    built = _rules(gfs.build(j, p, 2, []))
    assert built[0] == "if obstacle_distance is very_far and target_distance is far then speed is slow"
    assert built[1:len(_rules(j))] == _rules(j)[1:]
    assert built[len(_rules(j)):] == [
        "if free_ahead is blocked and left_distance is close then heading_change is negative_big"]
    # Consequent genes choose among the output's own terms; slots among every input term.
    assert genome.choices["b0.r0.speed"] == ["very_slow", "slow", "fast", "very_fast"]
    assert "widest_gap_angle:left" in genome.choices["slot0.if"]
    # The built controller evaluates: the added rule turns right when the way ahead is blocked
    # by a near wall on the left (all other rules as in the file).
    fis = fp.Fis.from_string(json.dumps(gfs.build(j, p, 2, [])), "json")
    x = dict(obstacle_distance=100.0, obstacle_angle=0.0, target_distance=800.0, target_angle=0.0,
             left_distance=12.0, right_distance=100.0, free_ahead=5.0, widest_gap_angle=0.0)
    before = fp.Fis.load(str(VOCAB)).evaluate(x)
    after = fis.evaluate(x)
    assert before["heading_change"] == pytest.approx(0.0, abs=1e-9)
    assert after["heading_change"] < -10.0


def test_tiny_rule_search_starts_from_the_controller_and_writes_a_file_the_study_flies(tmp_path, cli):
    r = gfs.learn(controller=str(VOCAB), config=str(ROUTE), slots=2, trials=4, runs=1,
                  population=3, seed=1001, out=str(tmp_path / "g"), progress=False)
    assert r["trials"] == 4 and r["baseline"] is not None
    # Trial 0 is the starting controller flown with the base config, scored exactly.
    st = fp.montecarlo(runs=1, seed=1001, planners=["flc"], config=str(ROUTE))
    assert tune.score(st.runs)["objective"] == r["baseline"]["objective"]
    best = (tmp_path / "g" / "best.fll").read_text()
    assert best.startswith("# Produced by `python -m fuzzypilot.gfs` (NSGA-II, optuna) from flc_vocab.fll")
    rows = (tmp_path / "g" / "trials.csv").read_text().splitlines()
    assert len(rows) == 5 and rows[0].startswith("trial,objective,failure_rate")
    assert (tmp_path / "g" / "objective.png").stat().st_size > 1000
    cfg = tmp_path / "g" / "preset.toml"
    cfg.write_text('controller = "best.fll"\n\n[flc_route]\nenabled = true\n')
    p = cli("montecarlo", "--runs", "1", "--planners", "flc", "--seed", "3", "--config", cfg,
            "--out", tmp_path / "o")
    assert "flc" in p.stdout


def test_a_resumed_search_draws_what_an_uninterrupted_one_does(tmp_path):
    kw = dict(controller=str(VOCAB), slots=1, runs=1, population=2, seed=1003,
              densities=["simple"], progress=False)
    gfs.learn(trials=3, out=str(tmp_path / "a"), **kw)
    gfs.learn(trials=5, out=str(tmp_path / "a"), **kw)
    gfs.learn(trials=5, out=str(tmp_path / "b"), **kw)
    a = (tmp_path / "a" / "trials.csv").read_text()
    assert a == (tmp_path / "b" / "trials.csv").read_text()
    assert len(a.splitlines()) == 6
    # The first generation is the seeded one (the start and its mutant), so the next one is
    # bred from it, not drawn at random.
    import optuna

    st = optuna.load_study(study_name="fuzzypilot-gfs",
                           storage=f"sqlite:///{tmp_path / 'b' / 'study.db'}")
    gens = [t.system_attrs.get(gfs.GENERATION_KEY) for t in st.trials]
    assert gens == [0, 0, 1, 1, 2]


@pytest.mark.parametrize("kwargs, message", [
    (dict(seed=0), "seed 0 is held out"),
    (dict(population=1), "population=1"),
    (dict(trials=0), "the budget is empty"),
    (dict(variables=["nonesuch"]), "unknown variable `nonesuch`"),
    (dict(weights=(1, -1, 0)), "weights must be three non-negative numbers"),
])
def test_bad_search_input_is_named(tmp_path, kwargs, message):
    args = dict(controller=str(VOCAB), trials=1, runs=1, seed=1001, out=str(tmp_path / "x"),
                progress=False)
    args.update(kwargs)
    with pytest.raises(tune.TuneError, match=message):
        gfs.learn(**args)


def test_a_controller_without_the_flcs_outputs_and_the_command_line_errors(tmp_path):
    f = tmp_path / "one.fll"
    f.write_text("Engine: one\nInputVariable: x\n  range: 0 1\n  term: a Triangle 0 0.5 1\n"
                 "OutputVariable: y\n  range: 0 1\n  aggregation: Maximum\n  defuzzifier: Centroid 100\n"
                 "  term: b Triangle 0 0.5 1\n"
                 "RuleBlock: r\n  implication: Minimum\n  rule: if x is a then y is b\n")
    with pytest.raises(tune.TuneError, match="no output `heading_change`"):
        gfs.learn(controller=str(f), trials=1, runs=1, seed=1001, out=str(tmp_path / "x"),
                  progress=False)
    p = subprocess.run([sys.executable, "-m", "fuzzypilot.gfs", "--controller", str(tmp_path / "none.fll"),
                        "--out", str(tmp_path / "y")], capture_output=True, text=True)
    assert p.returncode == 1 and "none.fll" in p.stderr
