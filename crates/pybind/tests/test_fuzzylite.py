"""What we write loads in fuzzylite itself (pyfuzzylite, installed in the test venv as an
oracle; nothing of it is copied) and evaluates the same to within its discretization."""

import numpy as np
import pytest

import fuzzypilot as fp

fl = pytest.importorskip("fuzzylite")


def worst_difference(text, fis, rows):
    engine = fl.FllImporter().from_string(text)
    worst = 0.0
    for row in rows:
        for k, v in row.items():
            engine.input_variable(k).value = v
        engine.process()
        ours = fis.evaluate(row)
        for o in fis.output_names:
            worst = max(worst, abs(engine.output_variable(o).value - ours[o]))
    return worst


def test_paper_controller_in_fuzzylite_converges_to_our_exact_centroid():
    fis = fp.Fis.paper()
    rng = np.random.default_rng(0)
    rows = [{"obstacle_distance": rng.uniform(0, 60), "obstacle_angle": rng.uniform(-90, 90),
             "target_distance": rng.uniform(0, 4000), "target_angle": rng.uniform(-180, 180)} for _ in range(16)]
    text = fis.to_string("fll")
    assert "defuzzifier: Centroid 1000" in text
    coarse = worst_difference(text, fis, rows)
    fine = worst_difference(text.replace("Centroid 1000", "Centroid 10000"), fis, rows)
    # fuzzylite integrates with the midpoint rule: its error falls with the resolution,
    # towards our closed form.
    assert coarse < 1e-3 * 60
    assert fine < coarse / 20, (coarse, fine)


def test_a_converted_matlab_sugeno_system_agrees_exactly():
    text = """[System]
Name='s'
Type='sugeno'
NumInputs=2
NumOutputs=1
NumRules=2
AndMethod='prod'
OrMethod='probor'
DefuzzMethod='wtaver'
[Input1]
Name='a'
Range=[0 1]
NumMFs=2
MF1='lo':'trapmf',[0 0 0.3 0.8]
MF2='hi':'gaussmf',[0.2 1]
[Input2]
Name='b'
Range=[0 1]
NumMFs=1
MF1='hi':'sigmf',[10 0.5]
[Output1]
Name='z'
Range=[0 10]
NumMFs=2
MF1='c':'constant',[2]
MF2='l':'linear',[1 2 3]
[Rules]
1 -1, 1 (1) : 2
2 1, 2 (0.5) : 1
"""
    fis = fp.Fis.from_string(text, "fis")
    rows = [{"a": a, "b": b} for a in np.linspace(0, 1, 7) for b in np.linspace(0, 1, 5)]
    # fuzzylite skips rules activated below its absolute tolerance; we do not (a rule at
    # 1e-6 still counts here). With its tolerance at zero the two agree to rounding.
    saved = fl.lib.abs_tolerance
    try:
        fl.lib.abs_tolerance = 0.0
        assert worst_difference(fis.to_string("fll"), fis, rows) < 1e-12
    finally:
        fl.lib.abs_tolerance = saved
    assert worst_difference(fis.to_string("fll"), fis, rows) < 1e-4
