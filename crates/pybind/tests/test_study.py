import csv
import io
import json

import numpy as np
import pytest

import fuzzypilot as fp


def test_montecarlo_matches_cli_and_is_thread_independent(cli, tmp_path):
    py1 = fp.montecarlo(runs=3, seed=5, densities=["simple", "complex"], threads=1)
    py2 = fp.montecarlo(runs=3, seed=5, densities=["simple", "complex"], threads=2)
    df1, df2 = py1.runs, py2.runs
    assert len(df1) == 3 * 2 * 3
    assert list(df1["planner"]) == list(df2["planner"])
    np.testing.assert_array_equal(np.asarray(df1["distance_m"]), np.asarray(df2["distance_m"]))
    cli("montecarlo", "--runs", 3, "--seed", 5, "--densities", "simple,complex", "--out", tmp_path)
    with open(tmp_path / "runs.csv") as f:
        reader = csv.DictReader(f)
        rows = list(reader)
    # Every runs.csv column, in its order, and the same values.
    assert list(df1.columns) == reader.fieldnames
    for name in ("env_seed", "steps", "targets_reached"):
        assert [int(r[name]) for r in rows] == [int(v) for v in df1[name]]
    assert [float(r["distance_m"]) for r in rows] == list(np.asarray(df1["distance_m"]))
    assert {r["outcome"] for r in rows} <= {"reached", "collision", "timeout", "stuck"}
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["runs_per_density"] == 3
    assert py1.summary["cells"] == [dict(c) for c in summary["cells"]]
    runs, summ = py1
    assert summ is py1.summary


def test_montecarlo_options_are_checked():
    with pytest.raises(fp.ParameterError, match="--runs must be at least 1"):
        fp.montecarlo(runs=0)
    with pytest.raises(fp.ParameterError, match="unknown planner"):
        fp.montecarlo(runs=1, planners=["rrt"])
