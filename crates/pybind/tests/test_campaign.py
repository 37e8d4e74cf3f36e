"""fuzzypilot.campaign on a LocalCluster of 2 workers with 1 thread each: equality with
fp.montecarlo, a killed worker, resume, sweeps, errors."""

import os
import signal
import subprocess
import sys
import threading
import time

import pandas as pd
import pytest

import fuzzypilot as fp

distributed = pytest.importorskip("distributed")
from fuzzypilot import campaign as fc  # noqa: E402

EXAMPLES = __import__("pathlib").Path(__file__).resolve().parents[3] / "examples"


@pytest.fixture(scope="module")
def client():
    c = fc.connect(workers=2, threads_per_worker=1)
    yield c
    c.close()
    c.cluster.close()


def test_a_campaign_equals_the_study_for_any_chunk(client):
    ref = fp.montecarlo(runs=5, seed=7).runs
    for chunk in (1, 2, 5):
        pd.testing.assert_frame_equal(fc.run_study(client, runs=5, seed=7, chunk=chunk), ref,
                                      check_exact=True)
    # A config with a controller file travels as text (workers need no shared files).
    cfg = EXAMPLES / "flc_tiebreak.toml"
    ref = fp.montecarlo(runs=3, seed=2, planners=["flc"], densities=["moderate"], config=str(cfg)).runs
    got = fc.run_study(client, runs=3, seed=2, planners=["flc"], densities=["moderate"],
                       config=str(cfg), chunk=2)
    pd.testing.assert_frame_equal(got, ref, check_exact=True)
    # The tables are the CLI's.
    summary, text = fc.tables(got, 2, 3)
    assert "Table 4" in text and summary["cells"][0]["runs"] == 3


def test_a_killed_worker_loses_and_duplicates_nothing(client):
    ref = fp.montecarlo(runs=8, seed=11).runs
    result = {}

    def run():
        result["df"] = fc.run_study(client, runs=8, seed=11, chunk=1)

    t = threading.Thread(target=run)
    t.start()
    time.sleep(1.0)
    pids = client.run(os.getpid)
    victim = sorted(pids.values())[0]
    os.kill(victim, signal.SIGKILL)  # the nanny starts a new worker; its chunks run again
    t.join(timeout=300)
    assert not t.is_alive()
    pd.testing.assert_frame_equal(result["df"], ref, check_exact=True)


def test_a_rerun_with_the_same_out_computes_only_the_missing_chunks(client, tmp_path):
    out = tmp_path / "runs.csv"
    ref = fp.montecarlo(runs=4, seed=3).runs
    full = fc.run_study(client, runs=4, seed=3, chunk=2, out=out)
    pd.testing.assert_frame_equal(full, ref, check_exact=True)
    lines = out.read_text().splitlines(keepends=True)
    assert len(lines) == 1 + len(ref)
    # Kill it after 7 rows and half a line: the complete chunks stay, the rest is redone.
    out.write_text("".join(lines[:8]) + lines[8][:20])
    again = fc.run_study(client, runs=4, seed=3, chunk=2, out=out)
    pd.testing.assert_frame_equal(again, ref, check_exact=True)
    rows = out.read_text().splitlines()
    assert len(rows) == 1 + len(ref) and len(set(rows)) == len(rows)


def test_a_sweep_has_a_column_per_key_and_each_point_is_its_study(client, tmp_path):
    df = fc.run_sweep(client, {"uav.r_s": [40.0, 50.0], "flight.stuck_window_s": [300.0]},
                      runs=2, seed=5, planners=["flc", "apf"], out=tmp_path / "sweep")
    assert list(df.columns[:2]) == ["uav.r_s", "flight.stuck_window_s"]
    assert len(df) == 2 * 3 * 2 * 2
    # r_s = 50 m with a 300 s window is the default study.
    point = df[df["uav.r_s"] == 50.0].drop(columns=["uav.r_s", "flight.stuck_window_s"])
    ref = fp.montecarlo(runs=2, seed=5, planners=["flc", "apf"]).runs
    pd.testing.assert_frame_equal(point.reset_index(drop=True), ref, check_exact=True)
    assert (tmp_path / "sweep" / "points.json").exists()
    fig = fp.plot.sweep(df, "uav.r_s")
    assert len(fig.axes[0].lines) == 2


def test_a_failing_chunk_names_itself_and_a_missing_scheduler_is_an_error(client):
    # Whichever chunk fails first names its density, range and seed, and the user's config.
    with pytest.raises(fc.CampaignError, match=r"(simple|moderate|complex) environments 0\.\.1 of seed 1: "
                       r"ParameterError: the config dict: uav: v_min \(20\) must not exceed v_max"):
        fc.run_study(client, runs=2, seed=1, chunk=2, config={"uav": {"v_min": 20.0}})
    t = time.time()
    with pytest.raises(fc.CampaignError, match="cannot reach the dask scheduler at tcp://127.0.0.1:9"):
        fc.connect("tcp://127.0.0.1:9", timeout=2)
    assert time.time() - t < 10


def test_the_command_line_prints_the_tables():
    p = subprocess.run([sys.executable, "-m", "fuzzypilot.campaign", "study", "--runs", "1",
                        "--workers", "2", "--densities", "simple"], capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    assert "Table 4" in p.stdout and "Failure modes" in p.stdout
    p = subprocess.run([sys.executable, "-m", "fuzzypilot.campaign", "study", "--scheduler",
                        "tcp://127.0.0.1:9"], capture_output=True, text=True, timeout=60)
    assert p.returncode == 1 and "cannot reach the dask scheduler" in p.stderr


def test_the_tuner_evaluates_its_population_on_the_cluster_and_draws_the_same_trials(client, tmp_path):
    from fuzzypilot import tune as ft

    local = ft.tune(trials=6, runs=1, seed=1009, out=str(tmp_path / "local"), progress=False)
    remote = ft.tune(trials=6, runs=1, seed=1009, out=str(tmp_path / "remote"), progress=False,
                     client=client)
    assert (tmp_path / "remote" / "trials.csv").read_text() == (tmp_path / "local" / "trials.csv").read_text()
    assert remote["best_trial"] == local["best_trial"]
