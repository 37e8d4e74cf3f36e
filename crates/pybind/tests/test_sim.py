import json
from pathlib import Path

import numpy as np
import pytest

import fuzzypilot as fp

ROUTE = Path(__file__).resolve().parents[3] / "examples" / "flc_route.toml"

OPEN = {"world": {"width_m": 1000, "height_m": 1000}, "obstacles": [],
        "start": {"x": 100, "y": 500, "heading_deg": 0, "speed_mps": 10}, "targets": [{"x": 900, "y": 500}]}


def test_straight_flight_distance_and_limits():
    r = fp.simulate(fp.Scenario.from_json(json.dumps(OPEN)), "flc")
    assert r.outcome == "reached"
    # Stops on entering the 10 m target radius.
    assert r.distance_m == pytest.approx(790.0, abs=0.6)
    tr = r.trajectory
    assert set(tr) == {"t", "x", "y", "heading_deg", "speed_mps", "turn_rate_rad_s", "heading_cmd_deg", "speed_cmd_mps"}
    assert all(v.dtype == np.float64 and len(v) == r.steps + 1 for v in tr.values())
    assert np.all(np.abs(tr["turn_rate_rad_s"]) <= 2.618 + 1e-9)
    assert np.all((tr["speed_mps"] >= 3 - 1e-12) & (tr["speed_mps"] <= 10 + 1e-12))
    assert np.all(np.abs(np.diff(tr["speed_mps"]) / 0.05) <= 3 + 1e-9)


def test_every_planner_flies_a_generated_environment_and_matches_cli(cli, tmp_path):
    s = fp.generate("moderate", 11)
    p = tmp_path / "s.json"
    s.save(str(p))
    assert fp.Scenario.load(str(p)).to_json() == s.to_json()
    gen = cli("generate", "--density", "moderate", "--seed", 11)
    assert json.loads(gen.stdout) == json.loads(s.to_json())
    for planner in ("flc", "apf", "optimal"):
        r = fp.simulate(s, planner)
        out = tmp_path / f"{planner}.json"
        cli("run", "--scenario", p, "--planner", planner, "--out", out)
        c = json.loads(out.read_text())
        assert c["outcome"] == r.outcome
        assert c["distance_m"] == r.distance_m
        assert c["control_effort"] == r.control_effort
        np.testing.assert_array_equal(np.array(c["trajectory"]["x"]), r.trajectory["x"])
    length, path = fp.optimal(s)
    o = json.loads(cli("optimal", "--scenario", p).stdout)
    assert o["length"] == length and np.array_equal(np.array(o["path"]), path)


def test_bad_scenarios_raise_scenario_errors():
    bad = dict(OPEN, obstacles=[{"vertices": [[0, 0], [10, 10], [10, 0], [0, 5]]}])
    with pytest.raises(fp.ScenarioError, match=r"obstacles\[0\]: self-intersecting polygon"):
        fp.Scenario.from_json(json.dumps(bad))
    with pytest.raises(fp.ParameterError, match="v_min .* must not exceed v_max"):
        fp.Scenario.from_json(json.dumps(dict(OPEN, uav={"v_min": 20})))
    # Well formed but impossible (docs/simulation.md): never changed without a word.
    fast = dict(OPEN, start=dict(OPEN["start"], speed_mps=1000))
    with pytest.raises(fp.ParameterError, match=r"start.speed_mps \(1000\) must lie within \[v_min, v_max\] = \[3, 10\]"):
        fp.Scenario.from_json(json.dumps(fast))
    coarse = dict(OPEN, world=dict(OPEN["world"], cell_m=100))
    with pytest.raises(fp.ParameterError, match=r"world.cell_m \(100\) is too coarse"):
        fp.Scenario.from_json(json.dumps(coarse))
    with pytest.raises(fp.ScenarioError, match="line 1"):
        fp.Scenario.from_json('{"start": {"x": NaN}}')
    with pytest.raises(fp.ParameterError, match="unknown planner `pid`"):
        fp.simulate(fp.Scenario.from_json(json.dumps(OPEN)), "pid")
    with pytest.raises(fp.ParameterError, match="unknown density"):
        fp.generate("dense", 1)


def test_redefinition_closes_a_narrow_gap():
    two = dict(OPEN, obstacles=[{"vertices": [[400, 300], [440, 300], [440, 490], [400, 490]]},
                                 {"vertices": [[400, 510], [440, 510], [440, 700], [400, 700]]}])
    cells = fp.redefined_cells(fp.Scenario.from_json(json.dumps(two)))
    in_gap = (cells[:, 0] > 400) & (cells[:, 0] < 440) & (cells[:, 1] > 490) & (cells[:, 1] < 510)
    assert in_gap.sum() > 20


def test_optimal_path_checked_with_shapely():
    from shapely.geometry import LineString, Polygon
    from shapely.ops import unary_union

    for density, seed in [("simple", 4), ("moderate", 9), ("complex", 13)]:
        s = fp.generate(density, seed)
        length, path = fp.optimal(s)
        line = LineString(path)
        assert line.length == pytest.approx(length, rel=1e-12)
        blocked = unary_union([Polygon(v) for v in s.obstacles])
        # The route may touch walls but never pass through an obstacle's interior.
        assert line.intersection(blocked.buffer(-0.01)).length == 0.0
        # ...and it does run along them (a straight line would have gone through).
        assert LineString([path[0], path[-1]]).intersection(blocked).length > 0.0 or len(path) == 2
        assert tuple(path[0]) == s.start[:2] and tuple(path[-1]) == tuple(s.targets[-1])


def test_the_route_extension_escapes_a_large_c_pocket(tmp_path):
    s = fp.c_pocket(600, 100)
    paper = fp.simulate(s, "flc")
    assert paper.outcome == "stuck"
    # The flight names its own failure: it patrols the back wall (docs/simulation.md).
    assert paper.failure_mode == "patrol"
    route = fp.simulate(s, "flc", config=str(ROUTE))
    assert route.outcome == "reached" and route.failure_mode is None
    tr = route.trajectory
    # In through the mouth, out again and round the outside of the C.
    assert tr["x"].max() > 950 and (tr["y"].max() > 1100 or tr["y"].min() < 400)
    bad = tmp_path / "bad.toml"
    bad.write_text("[flc_route]\nreplan_s = -1\n")
    with pytest.raises(fp.ParameterError, match="flc_route: replan_s must be a positive number"):
        fp.simulate(s, "flc", config=str(bad))
    with pytest.raises(fp.ScenarioError, match="self-intersecting"):
        fp.c_pocket(-100, 50)
