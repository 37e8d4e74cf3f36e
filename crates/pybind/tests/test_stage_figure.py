"""examples/stage_figure.py: the stage_costs tables it reads and the picture it draws."""
import pytest

# Three stage rows as `cargo run --release --example stage_costs` prints them, and its total.
TABLE = """| stage | time (1 thread) | share | per unit |
|---|---|---|---|
| generation (draws, reachability, rasterising) | 0.95 s | 13 % | 1.05 ms per environment |
| flc flights (with their failure classification) | 3.75 s | 52 % | 6404638 steps, 0.59 µs per step, 1.71 M steps/s |
| optimal flights (with their failure classification) | 0.84 s | 12 % | 4908249 steps, 0.17 µs per step, 5.82 M steps/s |
| total | 7.21 s | 100 % | 900 environments |
"""


def test_the_table_is_read_row_by_row(example):
    rows = example("stage_figure").parse("cargo's own lines first\n" + TABLE)
    assert [r["stage"].split(" (")[0] for r in rows] == [
        "generation", "flc flights", "optimal flights", "total"]
    gen, flc, opt, total = rows
    assert (gen["seconds"], gen["share"]) == (0.95, 13) and "us_per_step" not in gen
    assert (flc["planner"], flc["steps"], flc["us_per_step"]) == ("flc", 6404638, 0.59)
    assert opt["planner"] == "optimal" and total["seconds"] == 7.21


def test_no_table_is_an_error_that_says_how_to_make_one(example):
    with pytest.raises(ValueError, match="stage_costs"):
        example("stage_figure").parse("error: could not compile\n")


def test_the_figure_is_drawn(tmp_path, example):
    pytest.importorskip("matplotlib")
    sf = example("stage_figure")
    rows = sf.parse(TABLE)
    out = tmp_path / "stages.png"
    sf.figure(rows, rows, out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and out.stat().st_size > 10_000
