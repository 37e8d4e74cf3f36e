import numpy as np
import pytest
from scipy import stats as sps

import fuzzypilot as fp
from fuzzypilot import stats


def test_the_exact_mcnemar_p_value_is_scipy_s_binomial_test():
    for k, n in [(0, 0), (0, 5), (3, 10), (7, 10), (12, 40), (50, 100), (1, 200)]:
        want = 1.0 if n == 0 else sps.binomtest(min(k, n - k), n, 0.5).pvalue
        assert stats._binom_two_sided(k, n) == pytest.approx(want, rel=1e-12, abs=1e-300)


def test_a_hand_built_table_counts_the_discordant_environments():
    # Five environments: a reaches 0-3, b reaches 2-4. a only: 0, 1; b only: 4.
    runs = {"density": ["simple"] * 10, "env_index": [0, 1, 2, 3, 4] * 2,
            "planner": ["a"] * 5 + ["b"] * 5,
            "outcome": ["reached"] * 4 + ["stuck"] + ["stuck", "collision"] + ["reached"] * 3}
    r = stats.mcnemar(runs, "a", "b")
    assert (r["n"], r["n01"], r["n10"]) == (5, 2, 1)
    assert (r["fail_a"], r["fail_b"]) == (0.2, 0.4)
    assert r["p"] == pytest.approx(1.0)  # one of three discordant pairs: no evidence
    with pytest.raises(ValueError, match="share no environment"):
        stats.mcnemar(runs, "a", "c")


def test_paired_rows_of_a_study_agree_with_its_rates():
    st = fp.montecarlo(runs=4, seed=11, planners=["flc", "apf"])
    rows = stats.paired(st.runs, "flc")
    assert [r["density"] for r in rows] == ["simple", "moderate", "complex", "all"]
    every = rows[-1]
    df = st.runs
    fails = {p: np.mean(df[df.planner == p].outcome != "reached") for p in ("flc", "apf")}
    assert every["n"] == 12
    assert every["fail_a"] == pytest.approx(fails["flc"]) and every["fail_b"] == pytest.approx(fails["apf"])
    assert "| flc | apf | all | 12 |" in stats.table(rows)


def test_map_runs_pair_by_map_and_problem():
    runs = {"map": ["berlin"] * 4 + ["denver"] * 4, "problem": [0, 1, 0, 1, 0, 1, 0, 1],
            "planner": ["a", "a", "b", "b"] * 2,
            "outcome": ["reached", "stuck", "stuck", "stuck", "reached", "reached", "reached", "stuck"]}
    rows = stats.paired(runs, "a")
    assert [r["density"] for r in rows] == ["berlin", "denver", "all"]
    assert (rows[-1]["n"], rows[-1]["n01"], rows[-1]["n10"]) == (4, 2, 0)


def test_mcnemar_p_is_the_binomial_tail_and_refuses_negative_counts():
    assert stats.mcnemar_p(2, 1) == pytest.approx(1.0)
    assert stats.mcnemar_p(0, 6) == pytest.approx(sps.binomtest(0, 6, 0.5).pvalue)
    with pytest.raises(ValueError, match="negative"):
        stats.mcnemar_p(-1, 3)


def test_factorial_effects_by_hand_on_a_two_by_two():
    # Rates: (-,-) 0.1, (+,-) 0.3, (-,+) 0.2, (+,+) 0.6 over 100 trials each.
    cells = {(-1, -1): (10, 100), (1, -1): (30, 100), (-1, 1): (20, 100), (1, 1): (60, 100)}
    e = {r["effect"]: r for r in stats.factorial_effects(cells, ["a", "b"])}
    assert e["a"]["value"] == pytest.approx((0.3 + 0.6) / 2 - (0.1 + 0.2) / 2)
    assert e["b"]["value"] == pytest.approx((0.2 + 0.6) / 2 - (0.1 + 0.3) / 2)
    assert e["a x b"]["value"] == pytest.approx((0.1 + 0.6) / 2 - (0.3 + 0.2) / 2)
    var = sum(r * (1 - r) / 100 for r in (0.1, 0.3, 0.2, 0.6)) / 4
    assert e["a"]["half_width"] == pytest.approx(1.96 * np.sqrt(var))
    with pytest.raises(ValueError, match="needs all 4 cells"):
        stats.factorial_effects({(-1, -1): (1, 2)}, ["a", "b"])


def test_factorial_effects_are_twice_the_coded_regression_coefficients():
    rng = np.random.default_rng(4)
    names = ["a", "b", "c", "d"]
    levels = list(__import__("itertools").product((-1, 1), repeat=4))
    cells = {lv: (int(rng.integers(0, 50)), 50) for lv in levels}
    x = np.array(levels, dtype=float)
    cols = [np.ones(16)] + [x[:, i] for i in range(4)]
    pairs = [(i, j) for i in range(4) for j in range(i + 1, 4)]
    cols += [x[:, i] * x[:, j] for i, j in pairs]
    y = np.array([cells[lv][0] / 50 for lv in levels])
    beta, *_ = np.linalg.lstsq(np.column_stack(cols), y, rcond=None)
    got = [r["value"] for r in stats.factorial_effects(cells, names)]
    assert got == pytest.approx(list(2 * beta[1:]), abs=1e-12)


def test_compare_outcomes_counts_discordant_worlds_over_the_shared_ones():
    a = {("simple", 0): True, ("simple", 1): True, ("simple", 2): False, ("simple", 3): True}
    b = {("simple", 0): False, ("simple", 1): True, ("simple", 2): False, ("simple", 9): False}
    r = fp.stats.compare_outcomes(a, b)
    # Worlds 0, 1 and 2 are shared: 0 reached by a only, none by b only, 2 failed by both.
    assert (r["n"], r["n01"], r["n10"]) == (3, 1, 0)
    assert r["fail_a"] == pytest.approx(1 / 3) and r["fail_b"] == pytest.approx(2 / 3)
    assert r["p"] == 1.0  # one discordant world: the exact two-sided p is 1
    with pytest.raises(ValueError, match="share no world"):
        fp.stats.compare_outcomes(a, {("complex", 0): True})
