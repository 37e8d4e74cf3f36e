import json

import numpy as np
import pytest

import fuzzypilot as fp

PAPER_ROW = {"obstacle_distance": 20.0, "obstacle_angle": 10.0, "target_distance": 3000.0, "target_angle": 30.0}


def test_paper_controller_shape():
    fis = fp.Fis.paper()
    assert fis.input_names == ["obstacle_distance", "obstacle_angle", "target_distance", "target_angle"]
    assert fis.output_names == ["speed", "heading_change"]
    assert len(fis.rules) == 40


def test_open_sky_flies_fast_and_straight_at_the_target():
    fis = fp.Fis.paper()
    out = fis.evaluate({"obstacle_distance": 100, "obstacle_angle": 0, "target_distance": 3000, "target_angle": 0})
    assert out["heading_change"] == pytest.approx(0.0, abs=1e-12)
    # Only "very_fast" fires: the centroid of trapezoid 0.7 0.9 1 1.
    a1, c1 = 0.5 * 0.2, 0.7 + 2 / 3 * 0.2
    a2, c2 = 0.1, 0.95
    assert out["speed"] == pytest.approx((a1 * c1 + a2 * c2) / (a1 + a2), rel=1e-12)


def test_obstacle_on_the_left_turns_right():
    out = fp.Fis.paper().evaluate(PAPER_ROW)
    assert out["heading_change"] < -5.0


def test_batch_matches_single_rows():
    fis = fp.Fis.paper()
    rng = np.random.default_rng(3)
    x = np.column_stack([rng.uniform(0, 100, 200), rng.uniform(-90, 90, 200),
                         rng.uniform(0, 4000, 200), rng.uniform(-180, 180, 200)])
    y = fis.evaluate_batch(x)
    assert y.shape == (200, 2) and y.dtype == np.float64
    for i in range(0, 200, 37):
        d = fis.evaluate(dict(zip(fis.input_names, x[i])))
        assert y[i, 0] == d["speed"] and y[i, 1] == d["heading_change"]


def test_rule_activations_explain_the_decision():
    acts = fp.Fis.paper().rule_activations(PAPER_ROW)
    assert len(acts) == 40
    # obstacle at 20 m is "close" 1/3 and "medium" 2/3; angle 10 is positive_small only.
    assert acts[16] == pytest.approx(2 / 3)  # rule 17: medium & PS
    assert acts[22] == pytest.approx(1 / 3)  # rule 23: close & PS
    assert sum(a > 0 for a in acts) == 2


@pytest.mark.parametrize("ext", ["fll", "fis", "json"])
def test_save_load_round_trip(tmp_path, ext):
    fis = fp.Fis.paper()
    p = tmp_path / f"paper.{ext}"
    fis.save(str(p))
    again = fp.Fis.load(str(p))
    rng = np.random.default_rng(1)
    x = np.column_stack([rng.uniform(0, 100, 50), rng.uniform(-90, 90, 50),
                         rng.uniform(0, 4000, 50), rng.uniform(-180, 180, 50)])
    np.testing.assert_array_equal(fis.evaluate_batch(x), again.evaluate_batch(x))


def test_bad_files_raise_package_errors(tmp_path):
    p = tmp_path / "bad.fll"
    p.write_text("Engine: x\nInputVariable: a\n  range: 0 1\n  term: lo Triangel 0 0 1\n")
    with pytest.raises(fp.FisFileError, match=r"bad.fll:4: term `lo` \(Triangel\): unknown term type"):
        fp.Fis.load(str(p))
    p.write_bytes(b"\x00\x01\x02")
    with pytest.raises(fp.FisFileError, match="not a text file"):
        fp.Fis.load(str(p))
    with pytest.raises(fp.FuzzyPilotError):
        fp.Fis.load(str(tmp_path / "missing.fis"))
    with pytest.raises(fp.ParameterError, match="missing input `target_angle`"):
        fp.Fis.paper().evaluate({"obstacle_distance": 1, "obstacle_angle": 0, "target_distance": 3})
    with pytest.raises(fp.ParameterError, match="expected an array with 4 columns"):
        fp.Fis.paper().evaluate_batch(np.zeros((3, 2)))
    assert issubclass(fp.FisFileError, fp.FuzzyPilotError)


def test_json_description_lists_terms():
    d = json.loads(fp.Fis.paper().to_json())
    assert [t["name"] for t in d["inputs"][0]["terms"]] == ["close", "medium", "far", "very_far"]


def test_wheel_ships_stubs_and_marker():
    import importlib.resources as res
    files = {p.name for p in res.files("fuzzypilot").iterdir()}
    assert {"py.typed", "_core.pyi", "plot.py"} <= files
    assert any(n.startswith("_core") and ".abi3." in n for n in files), files
