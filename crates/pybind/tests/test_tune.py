"""The tuner (python -m fuzzypilot.tune) end to end on a tiny budget, its outputs, resume and
errors; the failure-mode column and its gallery."""

import json
import sqlite3
import subprocess
import sys

import numpy as np
import pytest

import fuzzypilot as fp
from fuzzypilot import tune as ft


def _terms(fis, var):
    j = json.loads(fis.to_json())
    v = next(v for k in ("inputs", "outputs") for v in j[k] if v["name"] == var)
    return {t["name"]: [t[k] for k in "abcd" if k in t] for t in v["terms"]}


def test_tiny_tuning_run_writes_a_valid_controller_that_the_study_flies(tmp_path, cli):
    r = ft.tune(trials=3, runs=2, seed=1001, out=str(tmp_path / "t"), progress=False)
    assert r["trials"] == 3 and r["baseline"] is not None
    # Trial 0 is the paper's controller itself, scored on the tuning seed.
    st = fp.montecarlo(runs=2, seed=1001, planners=["flc"])
    base = ft.score(st.runs)
    assert base["objective"] == pytest.approx(r["baseline"]["objective"], rel=0, abs=0)
    best = (tmp_path / "t" / "best.fll").read_text()
    assert best.startswith("# Produced by `python -m fuzzypilot.tune`")
    assert "tuning seed 1001" in best
    rows = (tmp_path / "t" / "trials.csv").read_text().splitlines()
    assert len(rows) == 4 and rows[0].startswith("trial,objective,failure_rate")
    for f in ("objective.png", "membership.png"):
        assert (tmp_path / "t" / f).stat().st_size > 1000
    tuned = fp.Fis.load(str(tmp_path / "t" / "best.fll"))
    # Every tuned term is still ordered and inside the range; mirrored twins stay mirrored.
    for var, lo, hi in (("obstacle_distance", 0, 100), ("obstacle_angle", -90, 90), ("heading_change", -30, 30)):
        for name, pts in _terms(tuned, var).items():
            assert pts == sorted(pts) and lo <= pts[0] and pts[-1] <= hi, (var, name, pts)
    a = _terms(tuned, "obstacle_angle")
    assert a["negative_small"] == pytest.approx([-x for x in reversed(a["positive_small"])])
    # The written controller loads through --config, as a preset would.
    cfg = tmp_path / "t" / "preset.toml"
    cfg.write_text('controller = "best.fll"\n')
    p = cli("montecarlo", "--runs", "1", "--planners", "flc", "--seed", "3", "--config", cfg,
            "--out", tmp_path / "o")
    assert "flc" in p.stdout


def test_a_killed_run_resumes_and_the_same_seed_gives_the_same_trials(tmp_path):
    ft.tune(trials=2, runs=1, seed=1002, out=str(tmp_path / "a"), progress=False)
    first = (tmp_path / "a" / "trials.csv").read_text().splitlines()
    ft.tune(trials=4, runs=1, seed=1002, out=str(tmp_path / "a"), progress=False)
    resumed = (tmp_path / "a" / "trials.csv").read_text().splitlines()
    assert resumed[:3] == first and len(resumed) == 5
    ft.tune(trials=4, runs=1, seed=1002, out=str(tmp_path / "b"), progress=False)
    assert (tmp_path / "b" / "trials.csv").read_text().splitlines() == resumed


def test_the_apf_gains_are_tuned_by_the_same_tuner(tmp_path):
    r = ft.tune(target="apf", trials=2, runs=1, seed=1003, out=str(tmp_path / "apf"), progress=False)
    text = (tmp_path / "apf" / "best_apf.toml").read_text()
    assert "[apf]" in text and "k_rep = " in text and r["trials"] == 2


def test_a_local_planners_settings_are_tuned_and_the_preset_flies(tmp_path):
    r = ft.tune(target="vfh", trials=2, runs=1, seed=1004, out=str(tmp_path / "vfh"), progress=False)
    preset = tmp_path / "vfh" / "best_vfh.toml"
    text = preset.read_text()
    assert "[vfh]" in text and "mu_target = " in text and r["trials"] == 2
    assert "started from the base config's [vfh] settings (5, 2, 2, 3)" in text
    st = fp.montecarlo(runs=1, densities=["simple"], planners=["vfh"], config=str(preset))
    assert len(st.runs) == 1


@pytest.mark.parametrize("kwargs, message", [
    (dict(variables=["wind_speed"]), "unknown variable `wind_speed`"),
    (dict(trials=0), "the budget is empty"),
    (dict(seed=0), "seed 0 is held out"),
    (dict(seed=2000), "seed 2000 is held out"),
    (dict(seed=8000), "seed 8000 is held out"),
    (dict(target="rrt"), "unknown target `rrt` \\(expected flc, apf, dwa, vfh, tangentbug\\)"),
    (dict(weights=[1, -1, 0]), "weights must be three non-negative numbers"),
])
def test_bad_tuning_input_is_named(tmp_path, kwargs, message):
    with pytest.raises(ft.TuneError, match=message):
        ft.tune(**{"trials": 1, "runs": 1, "seed": 1004, "out": str(tmp_path), **kwargs})


def test_a_variable_without_breakpoints_and_a_storage_that_is_not_a_study(tmp_path):
    flat = tmp_path / "flat.fll"
    flat.write_text(fp.Fis.paper().to_string("fll").replace(
        "term: on_top Trapezoid 0 0 10 30", "term: on_top Trapezoid 0 0 5000 5000").replace(
        "term: medium Triangle 10 40 100", "term: medium Trapezoid 0 0 5000 5000").replace(
        "term: far Trapezoid 40 100 5000 5000", "term: far Trapezoid 0 0 5000 5000"))
    with pytest.raises(ft.TuneError, match="variable `target_distance` has no breakpoint"):
        ft.tune(controller=str(flat), variables=["target_distance"], trials=1, runs=1, seed=1005,
                out=str(tmp_path / "x"))
    junk = tmp_path / "junk.db"
    junk.write_text("this is not a database")
    with pytest.raises(ft.TuneError, match="not an optuna study database"):
        ft.tune(storage=str(junk), trials=1, runs=1, seed=1005, out=str(tmp_path / "y"))


def test_the_command_line_reports_errors_with_status_1(tmp_path):
    p = subprocess.run([sys.executable, "-m", "fuzzypilot.tune", "--seed", "0", "--out", str(tmp_path)],
                       capture_output=True, text=True)
    assert p.returncode == 1 and "error: seed 0 is held out" in p.stderr


def test_failure_modes_come_with_the_runs_and_draw_as_a_gallery(tmp_path):
    st = fp.montecarlo(runs=6, seed=42, planners=["flc", "apf"])
    runs = st.runs
    failed = runs["outcome"] != "reached"
    assert failed.any()
    assert (runs["failure_mode"][failed] != "").all() and (runs["failure_mode"][~failed] == "").all()
    fig = fp.plot.failures(st, per_mode=2)
    fig.savefig(tmp_path / "g.png")
    assert (tmp_path / "g.png").stat().st_size > 5000
    modes = sorted(set(runs["failure_mode"][failed]))
    assert len(fig.axes) == 2 * len(modes)
    with pytest.raises(ValueError, match="no failed runs"):
        fp.plot.failures(fp.montecarlo(runs=1, seed=5, planners=["optimal"]))


def test_every_tuned_gain_starts_from_the_anchors_file():
    from pathlib import Path

    import tomllib

    from fuzzypilot import tune

    on_disk = tomllib.loads((Path(__file__).parents[3] / "examples" / "local_anchors.toml").read_text())
    assert tune.ANCHORS == on_disk
    for target, gains in tune.GAINS.items():
        for name, lo, hi in gains:
            assert lo <= tune.ANCHORS[target][name] <= hi, (target, name)
