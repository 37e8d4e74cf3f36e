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


EXAMPLES = __import__("pathlib").Path(
    __import__("os").environ.get("FUZZYLITE_EXAMPLES")
    or __import__("pathlib").Path(__file__).resolve().parents[3] / ".." / "shared" / "fuzzylite-examples")


def _examples():
    if not EXAMPLES.is_dir():
        return []
    return sorted(EXAMPLES.rglob("*.fll"))


@pytest.mark.skipif(not EXAMPLES.is_dir(), reason=f"fuzzylite examples not found at {EXAMPLES}")
def test_fuzzylite_reads_what_we_write_of_its_39_examples_and_evaluates_it_the_same():
    files = _examples()
    assert len(files) == 39
    for f in files:
        ours = fp.Fis.load(str(f)).to_string("fll")
        e1 = fl.FllImporter().from_string(f.read_text())
        e2 = fl.FllImporter().from_string(ours)
        rows = np.loadtxt(f.with_suffix(".fld"), skiprows=1, ndmin=2)[::32]
        for r in rows:
            for e in (e1, e2):
                for k, v in enumerate(e.input_variables):
                    v.value = r[k]
                e.process()
            for a, b in zip(e1.output_variables, e2.output_variables):
                assert (np.isnan(a.value) and np.isnan(b.value)) or a.value == b.value, (f.name, r)


@pytest.mark.skipif(not EXAMPLES.is_dir(), reason=f"fuzzylite examples not found at {EXAMPLES}")
def test_fuzzylite_mode_reproduces_a_dataset_through_python_and_the_cli(cli, tmp_path):
    f = EXAMPLES / "mamdani" / "Laundry.fll"
    data = np.loadtxt(f.with_suffix(".fld"), skiprows=1, ndmin=2)
    fis = fp.Fis.load(str(f))
    out = fis.evaluate_batch(data[:, :2], mode="fuzzylite")
    assert np.nanmax(np.abs(out - data[:, 2:])) < 1e-9
    # Exact mode reads MeanOfMaximum over every maximum, fuzzylite over the first plateau.
    assert np.nanmax(np.abs(fis.evaluate_batch(data[:, :2]) - data[:, 2:])) > 1.0
    row = {"Load": float(data[7, 0]), "Dirt": float(data[7, 1])}
    assert fis.evaluate(row, mode="fuzzylite")["Detergent"] == pytest.approx(data[7, 2], abs=1e-9)
    with pytest.raises(fp.ParameterError, match="unknown mode `matlab`"):
        fis.evaluate(row, mode="matlab")
    csv = tmp_path / "rows.csv"
    csv.write_text("Load,Dirt\n" + "\n".join(f"{float(a)!r},{float(b)!r}" for a, b in data[:50, :2]) + "\n")
    p = cli("fis", "eval", f, "--input", csv, "--mode", "fuzzylite")
    got = np.loadtxt(p.stdout.splitlines()[1:], delimiter=",", ndmin=2)
    assert np.nanmax(np.abs(got - data[:50, 2:])) < 1e-9
    bad = cli("fis", "eval", f, "--input", csv, "--mode", "nope", check=False)
    assert bad.returncode != 0 and "--mode: unknown mode `nope`" in bad.stderr
