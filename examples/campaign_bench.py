"""Wall time of the default study on a LocalCluster against fp.montecarlo (docs/performance.md).

    python examples/campaign_bench.py [--runs 300]
"""
import argparse
import time

import fuzzypilot as fp
from fuzzypilot import campaign as fc

if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=300)
    a = ap.parse_args()
    t = time.perf_counter()
    ref = fp.montecarlo(runs=a.runs, seed=0, threads=2).runs
    print(f"fp.montecarlo, 2 threads: {time.perf_counter() - t:.2f} s")
    for workers in (1, 2):
        client = fc.connect(workers=workers, threads_per_worker=2 if workers == 1 else 1)
        client.run(lambda: __import__("fuzzypilot"))  # imports outside the timing
        t = time.perf_counter()
        df = fc.run_study(client, runs=a.runs, seed=0)
        wall = time.perf_counter() - t
        assert df.equals(ref)
        print(f"campaign, {workers} worker(s) x {2 if workers == 1 else 1} thread(s): {wall:.2f} s")
        # Per-chunk overhead: many tiny chunks of one environment each.
        t = time.perf_counter()
        fc.run_study(client, runs=20, seed=0, densities=["simple"], planners=["optimal"], chunk=1)
        small = time.perf_counter() - t
        t = time.perf_counter()
        fp.montecarlo(runs=20, seed=0, densities=["simple"], planners=["optimal"], threads=workers if workers > 1 else 2)
        local = time.perf_counter() - t
        print(f"  20 one-environment chunks: {small:.2f} s against {local:.2f} s in one call: {(small - local) / 20 * 1000:.0f} ms per chunk")
        client.close()
        client.cluster.close()
