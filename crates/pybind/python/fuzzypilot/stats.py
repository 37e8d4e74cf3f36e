"""Paired comparisons of planners flown on the same environments (docs/results.md).

Two planners that flew the same environments are compared environment by environment, not by
their failure rates' intervals: McNemar's exact test counts the environments where exactly one
of them reached the target. With ``n01`` environments that ``a`` reached and ``b`` did not and
``n10`` the other way, the two-sided p-value is that of ``min(n01, n10)`` successes in
``n01 + n10`` fair coin tosses.

    import fuzzypilot as fp
    from fuzzypilot import stats
    st = fp.montecarlo(runs=300, seed=5000, planners=["flc", "vfh"])
    stats.mcnemar(st.runs, "flc", "vfh")        # {'n01': ..., 'n10': ..., 'p': ...}
    stats.paired(st.runs, "flc")                  # one row per other planner and density

:func:`factorial_effects` gives the main effects and interactions of a two-level factorial
design on a rate (examples/factorial.py, docs/reproduction.md).
"""

from __future__ import annotations

import itertools
import math
from typing import Any, Dict, List, Optional, Sequence, Tuple


def _binom_two_sided(k: int, n: int) -> float:
    """P(X <= k) + P(X >= n - k) for X ~ Binomial(n, 1/2), k <= n / 2 (capped at 1)."""
    if n == 0:
        return 1.0
    k = min(k, n - k)
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2.0 ** n
    return min(1.0, 2.0 * tail)


def mcnemar_p(n01: int, n10: int) -> float:
    """McNemar's exact two-sided p-value for ``n01`` pairs where only the first succeeded and
    ``n10`` where only the second did."""
    if n01 < 0 or n10 < 0:
        raise ValueError(f"discordant counts must not be negative, got {n01} and {n10}")
    return _binom_two_sided(min(n01, n10), n01 + n10)


def factorial_effects(cells: Dict[Tuple[int, ...], Tuple[int, int]], names: Sequence[str],
                      order: int = 2) -> List[Dict[str, Any]]:
    """Effects of a two-level full factorial on a rate. ``cells`` maps each combination of
    levels (a tuple of -1 / +1, one per name) to ``(events, trials)``; every combination must
    be there. For each set of up to ``order`` factors, the effect is the mean rate where the
    product of their levels is +1 minus the mean where it is -1 (for one factor: the rate's
    change from its low to its high level, averaged over the others). ``half_width`` is the
    95 % normal half-width treating the cells as independent binomials, ``p`` its two-sided
    normal p-value. Returns one dict per effect, mains first."""
    k = len(names)
    need = set(itertools.product((-1, 1), repeat=k))
    if set(cells) != need:
        missing = sorted(need - set(cells))
        raise ValueError(f"a 2^{k} design needs all {2 ** k} cells; missing {missing[:3]}")
    scale = 2.0 / 2 ** k
    out = []
    for m in range(1, order + 1):
        for combo in itertools.combinations(range(k), m):
            eff, var = 0.0, 0.0
            for levels, (events, trials) in cells.items():
                if trials <= 0:
                    raise ValueError(f"cell {levels} has no trials")
                r = events / trials
                sign = math.prod(levels[i] for i in combo)
                eff += sign * r * scale
                var += scale ** 2 * r * (1.0 - r) / trials
            se = math.sqrt(var)
            p = 1.0 if se == 0.0 else math.erfc(abs(eff) / se / math.sqrt(2.0))
            out.append({"effect": " x ".join(names[i] for i in combo), "value": eff,
                        "half_width": 1.96 * se, "p": p})
    return out


def _group(runs) -> str:
    """The column that groups a runs table: `density` for a study, `map` for a map run."""
    return "density" if "density" in runs else "map"


def _outcomes(runs, planner: str, groups: Optional[Sequence[str]]) -> Dict[tuple, bool]:
    """(density, env_index) or (map, problem) -> reached, for one planner."""
    g = _group(runs)
    index = runs["env_index"] if g == "density" else runs["problem"]
    out = {}
    for d, i, p, o in zip(runs[g], index, runs["planner"], runs["outcome"]):
        if p == planner and (groups is None or d in groups):
            out[(d, int(i))] = o == "reached"
    return out


def compare_outcomes(reached_a: Dict[Any, bool], reached_b: Dict[Any, bool]) -> Dict[str, Any]:
    """McNemar's exact test of two sets of flights, each a map from what identifies a world
    (for example ``(density, env_index)``) to whether the flight there reached its targets, over
    the worlds both have: ``n`` worlds, ``n01`` reached by ``a`` only, ``n10`` by ``b`` only, each
    one's failure rate, and the two-sided ``p``. Raises ``ValueError`` when they share none."""
    keys = sorted(set(reached_a) & set(reached_b))
    if not keys:
        raise ValueError("the two sets of flights share no world")
    ra, rb = reached_a, reached_b
    n01 = sum(1 for k in keys if ra[k] and not rb[k])
    n10 = sum(1 for k in keys if rb[k] and not ra[k])
    n = len(keys)
    return {
        "n": n,
        "n01": n01,
        "n10": n10,
        "fail_a": sum(1 for k in keys if not ra[k]) / n,
        "fail_b": sum(1 for k in keys if not rb[k]) / n,
        "p": mcnemar_p(n01, n10),
    }


def mcnemar(runs, a: str, b: str, densities: Optional[Sequence[str]] = None) -> Dict[str, Any]:
    """McNemar's exact test of planners ``a`` and ``b`` over the environments both flew (of
    ``densities``, default all; for the runs of ``fuzzypilot maps``, the problems of the maps
    named): :func:`compare_outcomes` with the planners' names ``a`` and ``b``. Raises
    ``ValueError`` when they share none."""
    try:
        r = compare_outcomes(_outcomes(runs, a, densities), _outcomes(runs, b, densities))
    except ValueError:
        raise ValueError(f"planners `{a}` and `{b}` share no environment in this table") from None
    return {"a": a, "b": b, **r}


def paired(runs, planner: str, others: Optional[Sequence[str]] = None) -> List[Dict[str, Any]]:
    """``planner`` against each of ``others`` (default: every other planner in the table but
    ``optimal``), per density (per map for map runs) and over all: the rows of
    :func:`mcnemar`, with ``density`` (the map's name for map runs)."""
    names = list(dict.fromkeys(runs["planner"]))
    others = [p for p in (others or names) if p not in (planner, "optimal")]
    densities = list(dict.fromkeys(runs[_group(runs)]))
    rows = []
    for o in others:
        for d in [*densities, None]:
            r = mcnemar(runs, planner, o, None if d is None else [d])
            rows.append({"density": d or "all", **r})
    return rows


def table(rows: List[Dict[str, Any]]) -> str:
    """:func:`paired`'s rows as a Markdown table."""
    out = ["| a | b | density | n | a fails | b fails | a only reached | b only reached | p |",
           "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        out.append(f"| {r['a']} | {r['b']} | {r['density']} | {r['n']} | {100 * r['fail_a']:.1f} % | "
                   f"{100 * r['fail_b']:.1f} % | {r['n01']} | {r['n10']} | {r['p']:.3g} |")
    return "\n".join(out)
