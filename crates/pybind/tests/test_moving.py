"""Moving obstacles through Python (issue 25): fp.simulate returns each threat's track aligned
with the trajectory, the closest approach agrees with the tracks, a study with [moving] has
the extra column and round-trips through the runs-table functions, the plots draw threats and
write a GIF, and bad input is a clear exception naming the field's path."""

import json
from pathlib import Path

import numpy as np
import pytest

import fuzzypilot as fp
from fuzzypilot import _core

ROOT = Path(__file__).resolve().parents[3]


def scenario(moving):
    return fp.Scenario.from_json(json.dumps({
        "world": {"width_m": 1000, "height_m": 1000}, "moving": moving,
        "start": {"x": 100, "y": 500, "heading_deg": 0}, "targets": [{"x": 900, "y": 500}]}))


CROSSING = {"circle_m": 25, "start": [500, 385.1], "motion": {"constant": {"velocity": [0, 2.5]}}}


def test_simulate_returns_tracks_and_the_closest_approach_they_imply():
    r = fp.simulate(scenario([CROSSING]), "flc")
    assert r.outcome == "reached"
    (track,) = r.moving
    assert len(track["x"]) == len(r.trajectory["t"])
    # The disc moves 2.5 m/s north: its track is that line.
    np.testing.assert_allclose(track["y"], 385.1 + 2.5 * r.trajectory["t"], atol=1e-9)
    gap = np.hypot(r.trajectory["x"] - track["x"], r.trajectory["y"] - track["y"]) - 25.0
    # The recorded poses bound the closest approach from above (it is also judged mid-step).
    assert 0 < r.min_moving_clearance_m <= gap.min() + 1e-9
    assert gap.min() - r.min_moving_clearance_m < 1.0


def test_a_static_result_has_no_tracks():
    r = fp.simulate(scenario([]), "apf")
    assert r.moving == [] and r.min_moving_clearance_m is None


def test_a_moving_study_has_the_column_and_round_trips(tmp_path):
    res = fp.montecarlo(runs=1, seed=4, planners=["flc", "optimal"], config=ROOT / "examples/moving.toml")
    runs = res.runs
    assert "min_moving_clearance_m" in runs
    assert "Moving obstacles" in res.tables
    cols = {k: np.asarray(runs[k]) for k in runs}
    path = tmp_path / "runs.csv"
    _core.write_runs(str(path), cols)
    header = path.read_text().splitlines()[0].split(",")
    assert header.index("min_moving_clearance_m") == header.index("min_clearance_m") + 1
    back = _core.read_runs(str(path))
    np.testing.assert_array_equal(back["min_moving_clearance_m"], cols["min_moving_clearance_m"])
    plain = fp.montecarlo(runs=1, seed=4, planners=["flc"])
    assert "min_moving_clearance_m" not in plain.runs


def test_plots_draw_threats_and_write_a_gif(tmp_path):
    s = scenario([CROSSING, {"vertices": [[-10, -10], [10, -10], [0, 12]], "start": [700, 800],
                             "motion": {"pursuit": {"speed_mps": 3}}}])
    rs = [fp.simulate(s, p) for p in ("flc", "vfh")]
    fig = fp.plot.trajectory(s, rs)
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert "threat tracks" in labels
    gif = tmp_path / "flight.gif"
    fp.plot.animation(s, rs, gif, every=5.0)
    from PIL import Image

    with Image.open(gif) as im:
        assert im.format == "GIF" and im.n_frames > 10


@pytest.mark.parametrize("moving, message", [
    ({"circle_m": 10, "start": [500, 500], "motion": {"constant": {"velocity": [-1, "x"]}}},
     "moving[0].motion.constant.velocity"),
    ({"circle_m": 10, "start": [500, 500], "motion": {"random_walk": {"speed_mps": -2, "turn_sigma_deg": 3}}},
     "moving[0].motion.random_walk.speed_mps: must not be negative"),
    ({"circle_m": 10, "start": [500, 500], "motion": {"orbit": {}}}, "moving[0].motion: unknown variant `orbit`"),
])
def test_bad_moving_obstacles_raise_with_the_field_path(moving, message):
    with pytest.raises(fp.ScenarioError) as e:
        scenario([moving])
    assert message in str(e.value)


def test_generate_with_a_moving_config_adds_threats_and_keeps_the_static_world():
    plain = json.loads(fp.generate("complex", 11).to_json())
    moving = json.loads(fp.generate("complex", 11, config=ROOT / "examples/moving.toml").to_json())
    assert moving["obstacles"] == plain["obstacles"]
    assert len(moving["moving"]) == 20 and "moving" not in plain
