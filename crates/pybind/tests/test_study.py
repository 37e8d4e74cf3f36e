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


def test_runs_files_go_through_the_cli_s_output_code(cli, tmp_path):
    # The campaign reads, appends and summarises rows through the Rust output module: the file
    # it writes is the CLI's runs.csv byte for byte, and a torn last line is dropped.
    st = fp.montecarlo(runs=2, seed=4, densities=["moderate"])
    cli("montecarlo", "--runs", 2, "--seed", 4, "--densities", "moderate", "--out", tmp_path / "cli")
    expected = (tmp_path / "cli" / "runs.csv").read_text()
    table = {c: st.runs[c].tolist() for c in st.runs.columns}
    path = tmp_path / "runs.csv"
    fp._core.append_runs(str(path), {c: v[:3] for c, v in table.items()})
    with open(path, "a") as f:
        f.write("moderate,1,77,ap")  # a writer killed mid-line
    fp._core.append_runs(str(path), {c: v[3:] for c, v in table.items()})
    assert path.read_text() == expected
    back = fp._core.read_runs(str(path))
    assert list(back) == list(st.runs.columns)
    np.testing.assert_array_equal(back["optimality"], np.asarray(st.runs["optimality"]))
    shuffled = {c: list(reversed(v)) for c, v in table.items()}
    fp._core.write_runs(str(path), fp._core.sort_runs(shuffled))
    assert path.read_text() == expected
    summary, text = fp._core.summarize_runs(shuffled, 4, 2)
    assert json.loads(summary)["cells"] == [dict(c) for c in st.summary["cells"]]
    assert "flc" in text
    with pytest.raises(fp.ParameterError, match="no column `planner`"):
        fp._core.sort_runs({c: v for c, v in table.items() if c != "planner"})
    with pytest.raises(fp.ParameterError, match="columns differ in length"):
        fp._core.sort_runs({**table, "time_s": table["time_s"][:-1]})
    with pytest.raises(fp.ParameterError, match="unknown outcome `lost`"):
        fp._core.sort_runs({**table, "outcome": ["lost"] * len(table["outcome"])})


def test_planner_names_order_and_colours_come_from_the_registry():
    from fuzzypilot import campaign, plot

    names = [n for n, _ in fp._core.planners()]
    assert names == ["optimal", "flc", "apf", "dwa", "vfh", "tangentbug", "orca"]
    assert plot.PLANNER_COLORS["flc"] == "tab:blue" and len(set(plot.PLANNER_COLORS.values())) == 7
    assert campaign.PLANNERS == ("optimal", "flc", "apf")
    assert campaign.DENSITIES == ("simple", "moderate", "complex")


def test_one_version_for_the_cli_the_package_and_its_metadata(cli):
    from importlib.metadata import version

    assert cli("--version").stdout.strip() == f"fuzzypilot {fp.__version__}"
    assert version("fuzzypilot") == fp.__version__


def test_held_environments_fly_the_montecarlo_rows_under_each_config(tmp_path):
    from conftest import ROOT

    envs = fp.Environments(2, seed=41, densities=["simple", "complex"], threads=1)
    assert len(envs) == 4
    for cfg in [None, ROOT / "examples" / "best_flc.toml"]:
        held = envs.fly(["flc", "apf"], threads=2, config=cfg)
        once = fp.montecarlo(2, seed=41, planners=["flc", "apf"], densities=["simple", "complex"],
                             threads=1, config=cfg)
        assert held.runs.equals(once.runs)
        assert held.summary == once.summary and held.tables == once.tables
    # A config with other worlds is refused by the section's name, not flown on the wrong ones.
    other = tmp_path / "other.toml"
    other.write_text("[generator]\narea_band = false\n")
    with pytest.raises(fp.ParameterError, match=r"\[generator\].*generate them again"):
        envs.fly(["flc"], config=other)
    with pytest.raises(fp.ParameterError, match="threads"):
        envs.fly(["flc"], threads=0)
    with pytest.raises(fp.ParameterError, match="unknown planner|planner"):
        envs.fly(["nope"])
