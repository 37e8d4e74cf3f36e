"""The instruments of docs/reproduction.md: examples/factorial.py's cells and analysis,
examples/density_causes.py's geometry, and the generator's rejected draws."""

import itertools
import json
import sys
from pathlib import Path

import pandas as pd
import pytest
import shapely
from shapely.geometry import Polygon

import fuzzypilot as fp

EXAMPLES = Path(__file__).resolve().parents[3] / "examples"


def test_every_factorial_cell_is_a_config_the_study_accepts(tmp_path, example):
    tomli_w = pytest.importorskip("tomli_w")
    fx = example("factorial")
    for planner, factors in (("flc", fx.FLC_FACTORS), ("apf", fx.APF_FACTORS)):
        cells = fx.cells_of(factors)
        assert len(cells) == 32
        for k, lv in enumerate(cells[::7]):
            cfg = tmp_path / f"{planner}{k}.toml"
            cfg.write_text(tomli_w.dumps(fx.config(lv)))
            st = fp.montecarlo(runs=1, seed=3, planners=[planner], densities=["complex"], config=str(cfg))
            assert len(st.runs) == 1
    # The levels do what they say.
    hi = fx.config(dict.fromkeys(fx.LEVELS, 1))
    assert hi["generator"]["route_clearance_m"] == 50.0
    assert len(hi["generator"]["obstacle_types"]) == 1
    assert hi["generator"]["obstacle_types"][0]["vertices"][0] == [-625.0, -375.0]
    assert hi["apf"] == {"repulsion": "nearest_per_obstacle", "k_rep": 3000.0}
    assert hi["flc_route"] == {"enabled": True} and hi["flight"] == {"stuck_window_s": 1200.0}
    assert Path(hi["controller"]).name == "tuned_flc.fll" and Path(hi["controller"]).is_absolute()
    assert fx.config(dict.fromkeys(fx.LEVELS, -1)).keys() == {"generator"}


def synthetic(fx, factors, fails):
    """One frame per cell of ``factors``: 20 environments per density; environment i fails
    when ``fails(levels, i)``."""
    out = []
    for lv in fx.cells_of(factors):
        rows = [{"density": d, "env_index": i, "outcome": "stuck" if fails(lv, i) else "reached"}
                for d in fx.DENSITIES for i in range(20)]
        out.append((lv, pd.DataFrame(rows)))
    return out


def test_the_factorial_finds_a_paired_main_effect_and_nothing_else(example):
    fx = example("factorial")
    # The route fixes environments 0-9 (failing at -) and breaks none.
    cells = synthetic(fx, fx.FLC_FACTORS, lambda lv, i: i < 10 and lv["route"] < 0)
    base, rows = fx.effects(cells, fx.FLC_FACTORS, None)
    e = {r["effect"]: r for r in rows}
    assert base == pytest.approx(0.5)
    assert e["route"]["value"] == pytest.approx(-0.5)
    assert e["route"]["test"] == "McNemar"
    # 8 generator cells (membership at its default) x 60 environments, half fixed, none broken.
    assert e["route"]["p"] == pytest.approx(fp.stats.mcnemar_p(240, 0))
    assert e["family"]["test"] == "normal" and e["family"]["value"] == pytest.approx(0.0)
    assert all(abs(r["value"]) < 1e-12 for r in rows if r["effect"] != "route")
    assert "| route | -50.0" in fx.effects_table("flc", cells, fx.FLC_FACTORS)


def test_the_density_geometry_of_a_c_and_of_a_ring(example):
    dc = example("density_causes")
    c = [[1000, 1000], [2000, 1000], [2000, 1250], [1250, 1250], [1250, 1750], [2000, 1750],
         [2000, 2000], [1000, 2000]]
    ring_out = [[2500, 2500], [3200, 2500], [3200, 3200], [2500, 3200]]
    scene = {"world": {"width_m": 3500, "height_m": 3500}, "obstacles": [{"vertices": c}],
             "start": {"x": 100, "y": 100, "heading_deg": 0, "speed_mps": 10},
             "targets": [{"x": 400, "y": 500}]}
    g = dc.geometry(fp.Scenario.from_json(json.dumps(scene)))
    # The C's pocket: 750 x 500 m, open, reachable; nothing enclosed.
    assert g["clusters"] == 1
    assert g["concave_pct"] == pytest.approx(100 * 750 * 500 / 3500 ** 2)
    assert g["enclosed_pct"] == pytest.approx(0.0, abs=1e-9)
    assert g["straight_m"] == pytest.approx(500.0)
    # Four walls enclosing a 500 m square: enclosed free area, counted once.
    walls = [[[2500, 2500], [3200, 2500], [3200, 2600], [2500, 2600]],
             [[2500, 3100], [3200, 3100], [3200, 3200], [2500, 3200]],
             [[2500, 2500], [2600, 2500], [2600, 3200], [2500, 3200]],
             [[3100, 2500], [3200, 2500], [3200, 3200], [3100, 3200]]]
    scene["obstacles"] = [{"vertices": w} for w in walls]
    g = dc.geometry(fp.Scenario.from_json(json.dumps(scene)))
    assert g["clusters"] == 1
    assert g["enclosed_pct"] == pytest.approx(100 * 500 * 500 / 3500 ** 2)
    hull = shapely.unary_union([Polygon(w) for w in walls]).convex_hull
    assert hull.area == pytest.approx(Polygon(ring_out).area)
    assert g["concave_pct"] == pytest.approx(0.0, abs=1e-9)  # the hull's hole is not reachable


def test_a_generated_scenario_counts_its_rejected_draws():
    counts = [fp.generate("complex", s).rejected_draws for s in range(12)]
    assert all(isinstance(c, int) and c >= 0 for c in counts)
    assert any(c > 0 for c in counts)  # the complex band rejects draws below 50 %
    assert fp.c_pocket(60.0, 100.0).rejected_draws is None
    assert list(itertools.islice(counts, 3)) == [fp.generate("complex", s).rejected_draws for s in range(3)]


def test_effects_on_shared_environments_have_the_clustered_error(example):
    fx = example("factorial")
    # Only the generator matters: the four flight cells of a generator cell fly alike, so
    # they are one measurement, not four. The clustered error is then twice the independent
    # cells' (times sqrt(n / (n - 1)) for the sample variance), n = 60 environments per cell.
    cells = synthetic(fx, fx.FLC_FACTORS, lambda lv, i: (i < 10 and lv["family"] < 0) or i % 7 == 0)
    table = {}
    for lv, df in cells:
        f = fx.failed(df, None)
        table[tuple(lv[k] for k in fx.FLC_FACTORS)] = (sum(f.values()), len(f))
    plain = {r["effect"]: r for r in fp.stats.factorial_effects(table, fx.FLC_FACTORS)}
    _, rows = fx.effects(cells, fx.FLC_FACTORS, None)
    e = {r["effect"]: r for r in rows}
    assert list(e) == list(plain)  # the same effects, mains first, in the same order
    for name, r in plain.items():  # a contrast of the cells' rates, however it is grouped
        assert e[name]["value"] == pytest.approx(r["value"], abs=1e-12)
    assert e["family"]["half_width"] == pytest.approx(2 * (60 / 59) ** 0.5 * plain["family"]["half_width"])
    assert e["route"]["value"] == 0.0 and e["route"]["p"] == 1.0


def run_example(name, *args):
    import subprocess

    return subprocess.run([sys.executable, str(EXAMPLES / f"{name}.py"), *args],
                          capture_output=True, text=True, timeout=600)


def test_paired_compares_configs_on_the_same_worlds_and_refuses_others(tmp_path):
    p = run_example("paired", "--runs", "2", "--seed", "31", "default", str(EXAMPLES / "tuned_flc.toml"))
    assert p.returncode == 0, p.stderr
    rows = [l for l in p.stdout.splitlines() if l.startswith("| ")]
    assert rows[1].startswith("| default |") and "p " not in rows[1]
    # The reference against itself: nothing broken, nothing fixed.
    p = run_example("paired", "--runs", "2", "--seed", "31", "default", "default")
    assert "(+0 -0, p 1)" in p.stdout
    wide = tmp_path / "wide.toml"
    wide.write_text("[generator]\nroute_clearance_m = 50.0\n")
    p = run_example("paired", "--runs", "2", "--seed", "31", "default", str(wide))
    assert p.returncode == 1 and "flies other environments than default: not paired" in p.stderr


def test_traps_follows_every_failure_into_the_long_flight():
    p = run_example("traps", "--runs", "2", "--seed", "31")
    assert p.returncode == 0, p.stderr
    assert p.stdout.count("after 3 hours") == 2
    lines = p.stdout.splitlines()
    for planner in ("FLC", "APF"):
        k = next(i for i, l in enumerate(lines) if l.startswith(planner + ":"))
        failures, flights = int(lines[k].split()[1]), int(lines[k].split()[4])
        assert flights == 6
        if failures:
            # The table's margin counts every failure once, by mode and by its long flight.
            total = next(l for l in lines[k + 1:] if l.startswith("all"))
            assert int(total.split()[-1]) == failures
