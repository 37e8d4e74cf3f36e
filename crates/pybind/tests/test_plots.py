import json

import fuzzypilot as fp
import fuzzypilot.plot as fplot


def _png(fig, path):
    fig.savefig(path)
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000


def test_trajectory_membership_timeseries_surface_and_hist(tmp_path):
    s = fp.generate("simple", 2)
    rs = [fp.simulate(s, p) for p in ("flc", "apf", "optimal")]
    fig = fplot.trajectory(s, rs, sensor_every=20.0, redefined=fp.redefined_cells(s), title="simple 2")
    ax = fig.axes[0]
    assert ax.get_xlabel() == "x (m)" and ax.get_xlim() == (0.0, 3500.0)
    assert len(ax.lines) >= 5  # three flights, start, target
    _png(fig, tmp_path / "traj.png")
    fig = fplot.membership(fp.Fis.paper())
    assert [a.get_title() for a in fig.axes if a.get_visible()][:2] == ["input: obstacle_distance", "input: obstacle_angle"]
    _png(fig, tmp_path / "mf.png")
    fig = fplot.timeseries(rs[0])
    assert fig.axes[1].get_ylabel() == "turn rate ω (rad/s)"
    _png(fig, tmp_path / "ts.png")
    fig = fplot.control_surface(fp.Fis.paper(), "obstacle_distance", "obstacle_angle", output="heading_change")
    _png(fig, tmp_path / "surf.png")
    study = fp.montecarlo(runs=2, seed=1, densities=["simple"])
    fig = fplot.optimality_hist(study)
    assert fig.axes[0].get_title() == "simple environments"
    _png(fig, tmp_path / "hist.png")


def test_fp_plot_loads_on_first_use_in_a_fresh_interpreter():
    import subprocess
    import sys

    code = ("import sys, fuzzypilot as fp; assert 'fuzzypilot.plot' not in sys.modules; "
            "f = fp.plot.trajectory; assert 'fuzzypilot.plot' in sys.modules; "
            "import fuzzypilot.plot as p; assert p.trajectory is f; "
            "exec('try:\\n fp.nothing\\nexcept AttributeError as e:\\n print(e)')")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "module 'fuzzypilot' has no attribute 'nothing'" in p.stdout
