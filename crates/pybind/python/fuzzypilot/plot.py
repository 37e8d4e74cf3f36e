"""Plots of scenarios, flights, fuzzy systems and studies (matplotlib). Every function
returns a matplotlib Figure."""

from __future__ import annotations

import json
from typing import Any, Iterable, Optional, Sequence

import numpy as np

from . import _core

#: Each planner's colour in every figure, from the Rust planner registry (one place).
PLANNER_COLORS = dict(_core.planners())


def _plt():
    import matplotlib

    matplotlib.use(matplotlib.get_backend() if matplotlib.get_backend() else "Agg")
    import matplotlib.pyplot as plt

    return plt


def _results(result: Any) -> list:
    if result is None:
        return []
    if isinstance(result, (list, tuple)):
        return list(result)
    return [result]


def trajectory(scenario, result=None, *, sensor_every: Optional[float] = None,
               redefined: Optional[np.ndarray] = None, ax=None, title: Optional[str] = None):
    """Obstacles, start, targets and one or more flights (``result`` a Result or a list).

    ``sensor_every`` draws the ±90° sensor footprint every so many seconds of the first
    flight; ``redefined`` (from ``fp.redefined_cells``) marks cells added by redefinition.
    """
    plt = _plt()
    from matplotlib.patches import Polygon as MplPolygon, Wedge

    fig = ax.figure if ax is not None else plt.figure(figsize=(7, 7))
    ax = ax or fig.add_subplot(1, 1, 1)
    from matplotlib.collections import PatchCollection

    # One collection: a map scenario holds thousands of rectangles.
    obstacles = scenario.obstacles
    many = len(obstacles) > 200
    ax.add_collection(PatchCollection(
        [MplPolygon(v, closed=True) for v in obstacles], facecolor="0.55",
        edgecolor="none" if many else "0.2", lw=0 if many else 0.6, alpha=0.8))
    if redefined is not None and len(redefined):
        ax.scatter(redefined[:, 0], redefined[:, 1], s=0.3, c="tab:red", label="redefined", zorder=3)
    colors = PLANNER_COLORS
    for r in _results(result):
        tr = r.trajectory
        ax.plot(tr["x"], tr["y"], lw=1.2, color=colors.get(r.planner), label=f"{r.planner} ({r.outcome})", zorder=4)
    rs = _results(result)
    if sensor_every and rs:
        uav = json.loads(scenario.to_json()).get("uav", {})
        r_s, fov = uav.get("r_s", 50.0), uav.get("fov_half_deg", 90.0)
        tr = rs[0].trajectory
        dt = tr["t"][1] - tr["t"][0] if len(tr["t"]) > 1 else 1.0
        k = max(1, int(round(sensor_every / dt)))
        for i in range(0, len(tr["t"]), k):
            h = tr["heading_deg"][i]
            ax.add_patch(Wedge((tr["x"][i], tr["y"][i]), r_s, h - fov, h + fov, color="tab:cyan", alpha=0.15, lw=0))
    _threat_tracks(ax, scenario, rs)
    sx, sy, _, _ = scenario.start
    ax.plot([sx], [sy], "k^", ms=8, label="start", zorder=5)
    t = scenario.targets
    ax.plot(t[:, 0], t[:, 1], "r*", ms=12, label="target", zorder=5)
    w, h = scenario.size
    ax.set_xlim(0, w)
    ax.set_ylim(0, h)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.legend(loc="best", fontsize=8)
    if title:
        ax.set_title(title)
    return fig


def _moving(scenario) -> list:
    """The scenario's moving obstacles as written in its JSON."""
    return json.loads(scenario.to_json()).get("moving", [])


def _threat_patch(m: dict, x: float, y: float, **kw):
    from matplotlib.patches import Circle, Polygon as MplPolygon

    if m.get("circle_m") is not None:
        return Circle((x, y), m["circle_m"], **kw)
    return MplPolygon(np.asarray(m["vertices"]) + [x, y], closed=True, **kw)


def _threat_tracks(ax, scenario, results: list) -> None:
    """Each threat's track (dashed) in the longest flight (a pursuer's track depends on the
    flight), and its shape where that flight ended."""
    moving = _moving(scenario)
    flown = [r for r in results if r.moving]
    tracks = max(flown, key=lambda r: len(r.trajectory["t"])).moving if flown else []
    for k, (m, tr) in enumerate(zip(moving, tracks)):
        ax.plot(tr["x"], tr["y"], ls="--", lw=0.8, color="tab:olive", zorder=3,
                label="threat tracks" if k == 0 else None)
        ax.add_patch(_threat_patch(m, tr["x"][-1], tr["y"][-1], color="tab:olive", alpha=0.45, lw=0))


def animation(scenario, results, path, *, fps: int = 20, every: float = 1.0, tail: float = 30.0):
    """Writes a GIF of the flights (``results``: a Result or a list), with each vehicle's
    sensor sector and the threats where they are (as in the longest flight), one frame per
    ``every`` seconds of flight (matplotlib's animation with the Pillow writer). Returns the
    Figure."""
    plt = _plt()
    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.patches import Wedge

    rs = _results(results)
    if not rs:
        raise ValueError("animation needs at least one flight")
    fig = trajectory(scenario, None)
    ax = fig.axes[0]
    uav = json.loads(scenario.to_json()).get("uav", {})
    r_s, fov = uav.get("r_s", 50.0), uav.get("fov_half_deg", 90.0)
    t0 = rs[0].trajectory["t"]
    dt = t0[1] - t0[0] if len(t0) > 1 else 1.0
    step = max(1, int(round(every / dt)))
    n = max(len(r.trajectory["t"]) for r in rs)
    frames = list(range(0, n, step)) + [n - 1]
    moving = _moving(scenario)
    artists: list = []

    def draw(k):
        for a in artists:
            a.remove()
        artists.clear()
        lo = max(0, k - int(tail / dt))
        for r in rs:
            tr, i = r.trajectory, min(k, len(r.trajectory["t"]) - 1)
            c = PLANNER_COLORS.get(r.planner)
            artists.extend(ax.plot(tr["x"][lo:i + 1], tr["y"][lo:i + 1], color=c, lw=1.2))
            h = tr["heading_deg"][i]
            artists.append(ax.add_patch(Wedge((tr["x"][i], tr["y"][i]), r_s, h - fov, h + fov,
                                              color=c, alpha=0.15, lw=0)))
        flown = [r for r in rs if r.moving]
        tracks = max(flown, key=lambda r: len(r.trajectory["t"])).moving if flown else []
        for m, tr in zip(moving, tracks):
            i = min(k, len(tr["x"]) - 1)
            artists.append(ax.add_patch(_threat_patch(m, tr["x"][i], tr["y"][i],
                                                      color="tab:olive", alpha=0.6, lw=0)))
        ax.set_title(f"t = {t0[min(k, len(t0) - 1)]:.0f} s")
        return artists

    FuncAnimation(fig, draw, frames=frames, blit=False).save(str(path), writer=PillowWriter(fps=fps))
    return fig


def _variables(fis) -> list:
    d = json.loads(fis.to_json())
    return [("input", v) for v in d["inputs"]] + [("output", v) for v in d["outputs"]]


def membership(fis, *, n: int = 801):
    """Every variable's membership functions (the paper's Figures 4-9), one panel each."""
    plt = _plt()
    vs = _variables(fis)
    cols = 2
    rows = (len(vs) + 1) // 2
    fig, axes = plt.subplots(rows, cols, figsize=(11, 3 * rows), squeeze=False)
    for ax, (kind, v) in zip(axes.flat, vs):
        x = np.linspace(v["min"], v["max"], n)
        for t in v["terms"]:
            ax.plot(x, fis.membership(v["name"], t["name"], x), label=t["name"])
        ax.set_title(f"{kind}: {v['name']}")
        ax.set_ylim(-0.02, 1.05)
        ax.set_ylabel("membership")
        ax.legend(fontsize=7, loc="best")
    for ax in list(axes.flat)[len(vs):]:
        ax.set_visible(False)
    fig.tight_layout()
    return fig


def timeseries(result):
    """Acceleration, turn rate, commanded vs actual heading and speed (Figures 12-16)."""
    plt = _plt()
    tr = result.trajectory
    t = tr["t"]
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    dv = np.diff(tr["speed_mps"]) / np.diff(t) if len(t) > 1 else np.array([])
    axes[0, 0].plot(t[:-1], dv, lw=0.8)
    axes[0, 0].set_ylabel("acceleration (m/s²)")
    axes[0, 1].plot(t, tr["turn_rate_rad_s"], lw=0.8)
    axes[0, 1].set_ylabel("turn rate ω (rad/s)")
    unwrap = lambda d: np.rad2deg(np.unwrap(np.deg2rad(d)))  # noqa: E731 - continuous curves
    axes[1, 0].plot(t, unwrap(tr["heading_cmd_deg"]), lw=0.8, label="commanded")
    axes[1, 0].plot(t, unwrap(tr["heading_deg"]), lw=0.8, label="actual")
    axes[1, 0].set_ylabel("heading (deg)")
    axes[1, 0].legend(fontsize=8)
    axes[1, 1].plot(t, tr["speed_cmd_mps"], lw=0.8, label="commanded")
    axes[1, 1].plot(t, tr["speed_mps"], lw=0.8, label="actual")
    axes[1, 1].set_ylabel("speed (m/s)")
    axes[1, 1].legend(fontsize=8)
    for ax in axes[1]:
        ax.set_xlabel("t (s)")
    fig.suptitle(f"{result.planner}: {result.outcome}")
    fig.tight_layout()
    return fig


def optimality_hist(study, *, density: Optional[str] = None, planners: Sequence[str] = ("flc", "apf"),
                    bins: Optional[Iterable[float]] = None):
    """Histogram of the extra distance D / D_o - 1 (%) of reached flights, per planner
    (Figures 17-19); ``density`` selects one density, else one panel per density."""
    plt = _plt()
    runs = study.runs if hasattr(study, "runs") else study
    cols = {k: np.asarray(runs[k]) for k in ("density", "planner", "optimality")}
    dens = [density] if density else [d for d in ("simple", "moderate", "complex") if (cols["density"] == d).any()]
    bins = np.asarray(list(bins) if bins is not None else np.arange(0, 52.5, 2.5))
    fig, axes = plt.subplots(1, len(dens), figsize=(5 * len(dens), 4), squeeze=False)
    for ax, d in zip(axes[0], dens):
        for p in planners:
            sel = (cols["density"] == d) & (cols["planner"] == p)
            j = cols["optimality"][sel].astype(float)
            j = j[np.isfinite(j)]
            ax.hist(np.clip(100 * (j - 1), bins[0], bins[-1]), bins=bins, alpha=0.6, label=f"{p} (n={len(j)})")
        ax.set_title(f"{d} environments")
        ax.set_xlabel(f"extra distance over optimal (%; the last bin holds all >= {bins[-2]:g})")
        ax.set_ylabel("cases")
        ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def control_surface(fis, x: str, y: str, *, output: Optional[str] = None, fixed: Optional[dict] = None, n: int = 41):
    """A 3-D surface of one output over two inputs, the others held at ``fixed`` (default:
    their range midpoints)."""
    plt = _plt()
    vs = {v["name"]: v for _, v in _variables(fis)}
    names = fis.input_names
    output = output or fis.output_names[0]
    base = {k: 0.5 * (vs[k]["min"] + vs[k]["max"]) for k in names}
    base.update(fixed or {})
    xs = np.linspace(vs[x]["min"], vs[x]["max"], n)
    ys = np.linspace(vs[y]["min"], vs[y]["max"], n)
    X, Y = np.meshgrid(xs, ys)
    rows = np.tile([base[k] for k in names], (X.size, 1)).astype(float)
    rows[:, names.index(x)] = X.ravel()
    rows[:, names.index(y)] = Y.ravel()
    Z = fis.evaluate_batch(rows)[:, fis.output_names.index(output)].reshape(X.shape)
    fig = plt.figure(figsize=(7, 5))
    ax = fig.add_subplot(1, 1, 1, projection="3d")
    ax.plot_surface(X, Y, Z, cmap="viridis", linewidth=0)
    ax.set_xlabel(x)
    ax.set_ylabel(y)
    ax.set_zlabel(output)
    return fig


def failures(study, *, per_mode: int = 3, planner: Optional[str] = None, config=None):
    """A gallery of failed flights: for each failure mode (the ``failure_mode`` column), the
    first ``per_mode`` failed runs (in runs-table order), each environment regenerated from its
    seed and flown again, drawn whole with the failed track. ``planner`` keeps one planner's
    failures; ``config`` defaults to the study's own."""
    import fuzzypilot as fp

    plt = _plt()
    runs = study.runs if hasattr(study, "runs") else study
    cols = {k: list(runs[k]) for k in ("density", "env_index", "env_seed", "planner", "failure_mode")}
    config = config if config is not None else getattr(study, "config", None)
    picked: dict = {}
    for i, mode in enumerate(cols["failure_mode"]):
        # An empty mode is a reached run (pandas reads the empty CSV field as NaN).
        if not isinstance(mode, str) or not mode or (planner is not None and cols["planner"][i] != planner):
            continue
        picked.setdefault(mode, [])
        if len(picked[mode]) < per_mode:
            picked[mode].append(i)
    if not picked:
        raise ValueError("the study has no failed runs" + (f" for planner {planner}" if planner else ""))
    modes = sorted(picked)
    fig, axes = plt.subplots(len(modes), per_mode, figsize=(3.2 * per_mode, 3.2 * len(modes)),
                             squeeze=False)
    for r, mode in enumerate(modes):
        for c in range(per_mode):
            ax = axes[r][c]
            if c >= len(picked[mode]):
                ax.axis("off")
                continue
            i = picked[mode][c]
            s = fp.generate(cols["density"][i], int(cols["env_seed"][i]), config)
            res = fp.simulate(s, cols["planner"][i], config)
            trajectory(s, res, ax=ax, title=f"{mode}: {cols['density'][i]} {cols['env_index'][i]} ({cols['planner'][i]})")
            ax.title.set_fontsize(8)
            ax.legend().remove()
            ax.tick_params(labelsize=6)
            ax.set_xlabel("")
            ax.set_ylabel("")
    fig.tight_layout()
    return fig


def sweep(table, key: str, *, planners: Optional[Sequence[str]] = None, density: Optional[str] = None):
    """Failure rate against a swept config key (a ``fuzzypilot.campaign.run_sweep`` table), one
    line per planner, with Wilson 95 % intervals; ``density`` keeps one density."""
    plt = _plt()
    rows = table if density is None else table[table["density"] == density]
    planners = list(planners or [p for p in ("flc", "apf", "dwa", "vfh", "tangentbug")
                                 if p in set(rows["planner"])])
    z = 1.959963984540054
    fig, ax = plt.subplots(figsize=(6.5, 4))
    for p in planners:
        sel = rows[rows["planner"] == p]
        xs, ys, lo, hi = [], [], [], []
        for x, part in sel.groupby(key, sort=True):
            n = len(part)
            k = int((part["outcome"] != "reached").sum())
            q = k / n
            den = 1 + z * z / n
            c = (q + z * z / (2 * n)) / den
            h = z * ((q * (1 - q) / n + z * z / (4 * n * n)) ** 0.5) / den
            xs.append(x)
            ys.append(100 * q)
            lo.append(100 * max(0.0, c - h))
            hi.append(100 * min(1.0, c + h))
        line, = ax.plot(xs, ys, "o-", label=p)
        ax.fill_between(xs, lo, hi, color=line.get_color(), alpha=0.2)
    ax.set_xlabel(key)
    ax.set_ylabel("failure rate (%)")
    ax.set_title("failure rate with 95 % intervals" + (f" ({density})" if density else ""))
    ax.legend()
    fig.tight_layout()
    return fig
