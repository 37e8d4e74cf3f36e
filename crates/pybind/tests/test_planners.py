"""DWA, VFH+ and TangentBug from Python: simulate, montecarlo, their config sections, and the
default study left as the paper's three planners."""
import numpy as np
import pytest

import fuzzypilot as fp


def test_each_local_planner_flies_and_holds_the_vehicle_limits():
    s = fp.c_pocket(300, 400)
    out = {}
    for p in ("dwa", "vfh", "tangentbug"):
        r = fp.simulate(s, planner=p)
        assert r.planner == p
        t = r.trajectory
        assert np.all(np.abs(t["turn_rate_rad_s"]) <= 25 * 2 * np.pi / 60 + 1e-12)
        assert np.all((t["speed_mps"] >= 3 - 1e-12) & (t["speed_mps"] <= 10 + 1e-12))
        dh = (t["heading_cmd_deg"] - t["heading_deg"] + 540) % 360 - 180
        assert np.all(np.abs(dh) <= 30 + 1e-9)
        out[p] = r.outcome
    # The methods' characters in the deep pocket.
    assert out["tangentbug"] == "reached" and out["dwa"] != "reached"


def test_montecarlo_takes_the_new_planners_and_defaults_to_the_papers_three(tmp_path):
    st = fp.montecarlo(runs=2, seed=5, densities=["simple"])
    assert sorted(set(st.runs["planner"])) == ["apf", "flc", "optimal"]
    six = fp.montecarlo(runs=2, seed=5, densities=["simple"],
                        planners=["flc", "apf", "dwa", "vfh", "tangentbug", "optimal"])
    assert sorted(set(six.runs["planner"])) == ["apf", "dwa", "flc", "optimal", "tangentbug", "vfh"]
    # The paper's rows do not depend on which other planners fly.
    a = st.runs.sort_values(["env_index", "planner"]).reset_index(drop=True)
    b = six.runs[six.runs["planner"].isin(["flc", "apf", "optimal"])].sort_values(
        ["env_index", "planner"]).reset_index(drop=True)
    assert a.equals(b)
    cfg = tmp_path / "c.toml"
    cfg.write_text("[tangentbug]\nswitch_m = -1\n")
    with pytest.raises(fp.ParameterError, match="tangentbug: switch_m must be a positive number, got -1"):
        fp.montecarlo(runs=1, planners=["tangentbug"], config=str(cfg))
    with pytest.raises(fp.FuzzyPilotError, match="unknown planner `bug2`"):
        fp.simulate(fp.c_pocket(100, 100), planner="bug2")
