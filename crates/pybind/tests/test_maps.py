"""Real maps in Python: fp.load_map, Map.scenario, fp.simulate / fp.optimal on a map problem,
the route checked with shapely, images and ROS maps, errors, and the `maps` command."""
import os
from pathlib import Path

import numpy as np
import pytest

import fuzzypilot as fp

SHARED = Path(os.environ.get("FUZZYPILOT_MAPS", Path(__file__).resolve().parents[3] / ".." / "shared" / "maps"))
needs_shared = pytest.mark.skipif(not (SHARED / "movingai-street").is_dir(),
                                  reason=f"{SHARED} not found (set FUZZYPILOT_MAPS)")

ROWS = ["..........", "...@@@....", "...@......", "...@..@@@.", "......@...", ".........."]


def write_map(tmp_path, rows=ROWS, scen=None):
    p = tmp_path / "t.map"
    p.write_text(f"type octile\nheight {len(rows)}\nwidth {len(rows[0])}\nmap\n" + "\n".join(rows) + "\n")
    if scen is not None:
        (tmp_path / "t.map.scen").write_text("version 1\n" + "\n".join(scen) + "\n")
    return p


def test_a_map_problem_flies_every_planner_and_the_route_is_exact(tmp_path):
    p = write_map(tmp_path, scen=["0\tt.map\t10\t6\t0\t5\t9\t0\t11.07106781"])
    m = fp.load_map(p, cell_m=20.0)
    assert (m.name, m.shape, m.cell_m, len(m)) == ("t", (10, 6), 20.0, 1)
    assert m.blocked.shape == (6, 10) and m.blocked[4, 3] and not m.blocked[0, 0]
    s = m.scenario(0)
    assert s.size == (200.0, 120.0)
    assert s.start[:2] == (10.0, 10.0) and tuple(s.targets[0]) == (190.0, 110.0)
    length, path = fp.optimal(s)
    straight = np.hypot(180.0, 100.0)
    assert straight - 1e-9 <= length <= 11.07106781 * 20.0
    # Independent check: the route never enters the blocked cells (shapely), touching allowed.
    shapely = pytest.importorskip("shapely")
    from shapely.geometry import LineString, box
    from shapely.ops import unary_union
    blocked = unary_union([box(i * 20, j * 20, (i + 1) * 20, (j + 1) * 20)
                           for j, i in zip(*np.nonzero(m.blocked))])
    line = LineString(path)
    assert line.intersection(blocked).area == 0.0
    assert not line.crosses(blocked.buffer(-1e-6)), "the route enters a blocked cell"
    assert abs(line.length - length) < 1e-9
    for planner in ("optimal", "flc", "tangentbug"):
        r = fp.simulate(s, planner=planner)
        assert r.outcome in ("reached", "collision", "timeout", "stuck")
        assert r.optimal_length_m == pytest.approx(length)


def test_bad_maps_raise_scenario_errors_naming_the_place(tmp_path):
    bad = tmp_path / "bad.map"
    bad.write_text("type octile\nheight 2\nwidth 3\nmap\n...\n.#.\n")
    with pytest.raises(fp.ScenarioError, match=r"bad.map:6:2: unknown map character `#`"):
        fp.load_map(bad)
    p = write_map(tmp_path, scen=["0\tt.map\t10\t6\t3\t1\t9\t0\t9.0"])
    with pytest.raises(fp.ScenarioError, match=r"t.map.scen:2:14: the start \(3, 1\) is on a blocked cell"):
        fp.load_map(p)
    with pytest.raises(fp.ParameterError, match="cell_m must be a positive number"):
        fp.load_map(write_map(tmp_path), cell_m=0)
    m = fp.load_map(write_map(tmp_path, scen=["0\tt.map\t10\t6\t0\t5\t9\t0\t11.07106781"]))
    with pytest.raises(fp.ParameterError, match="problem 3 does not exist"):
        m.scenario(3)


def test_png_and_ros_maps_honour_thresholds_negate_and_origin(tmp_path):
    from PIL import Image  # matplotlib depends on pillow

    img = np.full((20, 30), 254, dtype=np.uint8)
    img[5:10, 10:20] = 0      # occupied
    img[12:14, 2:4] = 205     # map_saver's unknown grey: blocked
    Image.fromarray(img).save(tmp_path / "map.png")
    m = fp.load_map(tmp_path / "map.png")
    b = m.blocked
    assert b.shape == (20, 30)
    # Image row 5 from the top is j = 14 from the bottom.
    assert b[14, 10] and b[10, 19] and not b[15, 10] and not b[0, 0]
    (tmp_path / "map.yaml").write_text(
        "image: map.png\nresolution: 0.5\norigin: [-2.0, -1.0, 0.0]\nnegate: 1\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    (tmp_path / "config.txt").write_text(
        '# Test 1\n<arg name="initial_pose_x" default="-1.5"/>\n<arg name="initial_pose_y" default="0.0"/>\n'
        '<arg name="initial_pose_a" default="0.0"/>\n<arg name="goal_pose_x" default="0.5"/>\n'
        '<arg name="goal_pose_y" default="2.2"/>\n<arg name="goal_pose_a" default="0.0"/>\n')
    # Negated: the white floor (254) is now occupied, the black block free.
    with pytest.raises(fp.ScenarioError, match=r"config.txt:2: the start \(-1.5, 0\) is on a blocked cell"):
        fp.load_map(tmp_path / "map.yaml")
    (tmp_path / "map.yaml").write_text(
        "image: map.png\nresolution: 0.5\norigin: [-2.0, -1.0, 0.0]\nnegate: 0\n"
        "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    m = fp.load_map(tmp_path / "map.yaml", cell_m=10.0)
    assert m.problems[0]["start"] == (1, 2) and m.problems[0]["goal"] == (5, 6)
    assert m.blocked[6, 2], "unknown grey counts as blocked"
    (tmp_path / "map.yaml").write_text("image: map.png\nresolution: -1\n")
    with pytest.raises(fp.ScenarioError, match="map.yaml"):
        fp.load_map(tmp_path / "map.yaml")


@needs_shared
def test_a_city_problem_and_its_plot(tmp_path):
    import fuzzypilot.plot as fpp

    m = fp.load_map(SHARED / "movingai-street" / "Denver_1_256.map", cell_m=5.0)
    assert len(m) == 830
    k = 400
    s = m.scenario(k)
    rs = [fp.simulate(s, planner=p) for p in ("optimal", "flc")]
    assert rs[0].outcome == "reached"
    assert rs[0].optimal_length_m <= m.problems[k]["octile_cells"] * 5.0 + 1e-6
    fig = fpp.trajectory(s, rs)
    fig.savefig(tmp_path / "denver.png")
    assert (tmp_path / "denver.png").stat().st_size > 10_000


@needs_shared
def test_the_maps_command_writes_rows_and_the_bucket_table(cli, tmp_path):
    import pandas as pd

    out = tmp_path / "out"
    p = cli("maps", "--map", SHARED / "movingai-street" / "Denver_1_256.map", "--problems",
            "buckets=2-3,every=5", "--planners", "flc,vfh,optimal", "--out", out)
    assert "bucket" in p.stdout and "vfh fail | excess" in p.stdout
    d = pd.read_csv(out / "runs.csv")
    assert list(d.columns[:4]) == ["map", "problem", "bucket", "planner"]
    assert set(d.bucket) <= {2, 3} and set(d.planner) == {"flc", "vfh", "optimal"}
    assert (d[d.planner == "optimal"].outcome == "reached").all()
    again = cli("maps", "--map", SHARED / "movingai-street" / "Denver_1_256.map", "--problems",
                "buckets=2-3,every=5", "--planners", "flc,vfh,optimal", "--out", out, "--resume")
    assert pd.read_csv(out / "runs.csv").equals(d)
    bad = cli("maps", "--map", SHARED / "movingai-street" / "Denver_1_256.map", "--problems", "every=0",
              "--out", out, check=False)
    assert bad.returncode == 1 and "--problems: every must be a whole number" in bad.stderr
