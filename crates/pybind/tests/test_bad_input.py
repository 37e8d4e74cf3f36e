"""Bad input through every entry point of the bindings: a FuzzyPilotError that names the file
and field, never pyo3's PanicException (a BaseException that `except Exception` misses)."""

import json
import re

import pytest

import fuzzypilot as fp


def _scene(tmp_path, mutate):
    s = json.loads(fp.generate("simple", 3).to_json())
    mutate(s)
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(s))
    return p


def _toml(tmp_path, text):
    p = tmp_path / "bad.toml"
    p.write_text(text)
    return p


def test_a_far_vertex_is_refused_by_name_on_every_path(tmp_path):
    def far(s):
        s["obstacles"][0]["vertices"][1] = [700, 1e308]

    p = _scene(tmp_path, far)
    with pytest.raises(fp.ScenarioError, match=r"bad.json: obstacles\[0\]: vertex 1 \(700, 1e308\) lies too far outside the map"):
        fp.Scenario.load(str(p))
    with pytest.raises(fp.ScenarioError, match=r"obstacles\[0\]: vertex 1"):
        fp.Scenario.from_json(p.read_text())


def test_a_vertex_outside_the_map_but_near_it_is_clipped_and_flown(tmp_path):
    def near(s):
        s["obstacles"][0]["vertices"] = [[-3500, -3500], [7000, -3500], [7000, -3400]]

    s = fp.Scenario.load(str(_scene(tmp_path, near)))
    for planner in ("flc", "apf", "optimal"):
        assert fp.simulate(s, planner).outcome in ("reached", "collision", "stuck", "timeout")


@pytest.mark.parametrize("text, message", [
    ("[generator.world]\nwidth_m = 3.0\nheight_m = 3500.0\ncell_m = 1.0\n",
     "bad.toml: generator: world 3 x 3500 m is too small"),
    ("[generator.world]\nwidth_m = -1e308\nheight_m = 3500.0\ncell_m = 1.0\n",
     "bad.toml: generator: world.width_m must be positive, got -1e308"),
    ("[generator.world]\nwidth_m = 3500.0\nheight_m = 1e308\ncell_m = 1.0\n",
     "bad.toml: generator: world: 3500 x 1e308 m in cells of 1 m is inf cells, too many"),
    ("[generator.world]\nwidth_m = 3500.0\nheight_m = 3500.0\ncell_m = nan\n",
     "bad.toml: generator: world.cell_m must be a finite number, got NaN"),
    ("[generator.start]\nx = 5000.0\ny = 100.0\n", "bad.toml: generator: start (5000, 100) is off the map"),
    ("[uav]\nv_min = 12.0\n", "bad.toml: uav: v_min (12) must not exceed v_max (10)"),
    # What the simulation honours (docs/simulation.md).
    ("[uav]\nv_max = 5.0\n",
     "bad.toml: generator: start.speed_mps (6.5) must lie within [v_min, v_max] = [3, 5]"),
    ("[uav]\ndt = 1.0\n", "bad.toml: uav: dt (1) moves the vehicle 10 m a step at v_max (10)"),
    ("[uav]\nr_f = 80.0\n", "bad.toml: uav: r_f (80) must not exceed r_s (50)"),
    # The log-odds memory (docs/robustness.md).
    ('[memory]\nmodel = "logodds"\np_hit = 1.2\n', "bad.toml: memory: p_hit must lie in (0.5, 1), got 1.2"),
    ("[memory]\nclamp_min = 0.9\nclamp_max = 0.2\n",
     "bad.toml: memory: clamp_min (0.9) must lie in (0, 0.5) and clamp_max (0.2) in (0.5, 1)"),
])
def test_bad_configs_are_named_through_generate_simulate_and_montecarlo(tmp_path, text, message):
    cfg = str(_toml(tmp_path, text))
    pattern = re.escape(message)
    with pytest.raises(fp.ParameterError, match=pattern):
        fp.generate("simple", 1, cfg)
    with pytest.raises(fp.ParameterError, match=pattern):
        fp.montecarlo(runs=1, config=cfg)
    with pytest.raises(fp.ParameterError, match=pattern):
        fp.simulate(fp.generate("simple", 1), "flc", config=cfg)


def test_an_impossible_start_clearance_is_an_error_not_a_hang(tmp_path):
    cfg = str(_toml(tmp_path, "[generator]\nstart_clearance_m = 1e9\n"))
    with pytest.raises(fp.FuzzyPilotError, match="start_clearance_m = 1000000000"):
        fp.generate("simple", 1, cfg)


def test_a_rust_panic_arrives_as_an_internal_error():
    from fuzzypilot import _core

    with pytest.raises(fp.InternalError, match="internal error in fuzzypilot .*self-test panic"):
        _core._selftest_panic()
    try:
        _core._selftest_panic()
    except Exception as e:  # noqa: BLE001 - the point: a plain `except Exception` catches it
        assert isinstance(e, fp.FuzzyPilotError)


def test_a_controller_input_outside_the_vocabulary_is_named(tmp_path, cli):
    mine = tmp_path / "mine.fll"
    mine.write_text(fp.paper_fll().replace("target_angle", "wind_speed"))
    with pytest.raises(fp.ParameterError, match="input variable `wind_speed` is not a sensed input; "
                                                "the vocabulary is obstacle_distance, obstacle_angle"):
        fp.simulate(fp.c_pocket(300, 100), "flc", controller=str(mine))
    cfg = tmp_path / "study.toml"
    cfg.write_text('controller = "mine.fll"\n')
    p = cli("montecarlo", "--runs", 1, "--config", cfg, "--out", tmp_path / "out", check=False)
    assert p.returncode == 1 and "`wind_speed` is not a sensed input" in p.stderr, p.stderr
    # A controller that declares more of the vocabulary flies; no rule reads the new input, so
    # the flight is the paper's.
    extra = tmp_path / "extra.fll"
    extra.write_text(fp.paper_fll().replace(
        "InputVariable: target_distance",
        "InputVariable: free_ahead\n  enabled: true\n  range: 0 50\n  lock-range: true\n"
        "  term: any Rectangle 0 50\nInputVariable: target_distance"))
    r = fp.simulate(fp.c_pocket(300, 100), "flc", controller=str(extra))
    paper = fp.simulate(fp.c_pocket(300, 100), "flc")
    assert (r.outcome, r.steps, r.distance_m) == (paper.outcome, paper.steps, paper.distance_m)
