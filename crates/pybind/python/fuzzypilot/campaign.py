"""Campaigns beyond one machine: studies and sweeps on dask.distributed (docs/cluster.md).

    python -m fuzzypilot.campaign study --runs 300 --seed 0 [--scheduler tcp://HOST:8786]
    python -m fuzzypilot.campaign sweep --grid uav.r_s=40,50,60 --runs 100 [--scheduler ...]

A study is cut into chunks of environments (a density and an index range). Each chunk is one
task: the worker builds every Rust object from the seed and the config text it receives (no
PyO3 object travels), runs ``fp.montecarlo`` on its own thread budget with the GIL released,
and returns the rows. The rows are the ones the whole study gives: the same table as
``fp.montecarlo`` and the CLI's runs.csv, bit for bit, for any number of workers and any chunk
size. With ``out=`` the rows are appended to a file as chunks finish; rerunning with the same
``out`` keeps the complete chunks and computes only the others. Installed by
``pip install "./crates/pybind[cluster]"``.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import sys
import tempfile
import tomllib
import uuid
from pathlib import Path
from typing import Any, Dict, List, Optional, Sequence, Tuple

import fuzzypilot as fp

from . import _core

DENSITIES = tuple(_core.densities())
PLANNERS = tuple(_core.paper_planners())


class CampaignError(fp.FuzzyPilotError):
    """A campaign could not run: no scheduler, a failed chunk (named), bad arguments."""


# --- what travels: config text and the controller's text -----------------------------------

def _bundle(config: Optional[Any]) -> Dict[str, Any]:
    """The config as a TOML table plus the controller file's text, read here once, so that
    workers on other machines need no shared file system."""
    if config is None:
        return {"table": {}, "controller": None, "source": "the default config"}
    if isinstance(config, dict):
        table, base, source = json.loads(json.dumps(config)), Path.cwd(), "the config dict"
    else:
        path = Path(config)
        try:
            table = tomllib.loads(path.read_text())
        except (OSError, tomllib.TOMLDecodeError) as e:
            raise CampaignError(f"{path}: {e}") from None
        base, source = path.parent, str(path)
    controller = None
    if "controller" in table:
        c = Path(table.pop("controller"))
        c = c if c.is_absolute() else base / c
        try:
            controller = (c.name, c.read_text())
        except OSError as e:
            raise CampaignError(f"controller {c}: {e}") from None
    return {"table": table, "controller": controller, "source": source}


def _set_key(table: dict, dotted: str, value: Any) -> None:
    *path, last = dotted.split(".")
    t = table
    for p in path:
        t = t.setdefault(p, {})
        if not isinstance(t, dict):
            raise CampaignError(f"sweep key `{dotted}`: `{p}` is not a section")
    t[last] = value


def _chunk_task(density: str, start: int, stop: int, seed: int, planners: List[str],
                bundle: Dict[str, Any], threads: Optional[int] = None) -> Dict[str, list]:
    """One chunk on a worker: environments ``start..stop`` of ``density``. Returns the rows
    as plain columns (what travels back)."""
    import tomli_w

    # A worker runs as many chunks at once as it has threads, so each chunk gets one rayon
    # thread: the worker's thread budget is never exceeded.
    threads = threads or 1
    cfg = None
    try:
        with tempfile.TemporaryDirectory(prefix="fuzzypilot-chunk-") as d:
            table = json.loads(json.dumps(bundle["table"]))
            if bundle["controller"] is not None:
                name, text = bundle["controller"]
                (Path(d) / name).write_text(text)
                table["controller"] = name
            cfg = Path(d) / "study.toml"
            cfg.write_text(tomli_w.dumps(table))
            st = fp.montecarlo(runs=stop - start, seed=seed, planners=planners,
                               densities=[density], threads=threads, config=str(cfg),
                               first=start)
    except Exception as e:  # the chunk names itself; the campaign stops with this message
        # Errors name the worker's copy of the config: name the user's instead.
        msg = str(e) if cfg is None else str(e).replace(str(cfg), bundle.get("source", "the config"))
        raise CampaignError(
            f"{density} environments {start}..{stop - 1} of seed {seed}: {type(e).__name__}: {msg}"
        ) from None
    return _plain(st.runs)


# --- tables: the rows go through the Rust output module (columns, order, files) -----------

def _plain(table) -> Dict[str, list]:
    """A runs table (DataFrame or dict of columns) as plain lists, what travels."""
    return {c: list(table[c].tolist() if hasattr(table[c], "tolist") else table[c])
            for c in table.keys()}


def _join(parts: List[Dict[str, list]]) -> Dict[str, list]:
    cols: Dict[str, list] = {}
    for part in parts:
        for c, v in part.items():
            cols.setdefault(c, []).extend(v)
    return cols


def _frame(parts: List[Dict[str, list]]):
    """The rows of every part as one DataFrame in the order of runs.csv."""
    import pandas as pd

    cols = _join(parts)
    return pd.DataFrame(_core.sort_runs(cols) if cols else _core.empty_runs())


def tables(df, seed: int = 0, runs: int = 0) -> Tuple[dict, str]:
    """Summary (the dict of summary.json) and the printed tables of a runs table, computed by
    the same code as ``fuzzypilot montecarlo``."""
    summary, text = _core.summarize_runs(_plain(df), seed, runs)
    return json.loads(summary), text


# --- the campaign ----------------------------------------------------------------------------

class _Study:
    """One study's chunks and its ``out`` file."""

    def __init__(self, runs, seed, densities, planners, config, chunk, out, label=None):
        if runs < 1:
            raise CampaignError(f"runs must be at least 1, got {runs}")
        self.runs, self.seed = runs, seed
        self.densities = list(densities or DENSITIES)
        self.planners = list(planners or PLANNERS)
        for d in self.densities:
            if d not in DENSITIES:
                raise CampaignError(f"unknown density `{d}` (expected simple, moderate or complex)")
        self.bundle = _bundle(config)
        self.chunk = max(1, int(chunk))
        self.out = Path(out) if out is not None else None
        self.label = label
        self.parts: List[Dict[str, list]] = []
        self.todo = [(d, s, min(s + self.chunk, runs)) for d in self.densities
                     for s in range(0, runs, self.chunk)]
        if self.out is not None and self.out.exists() and self.out.stat().st_size:
            self._resume()

    def _resume(self):
        old = _core.read_runs(str(self.out))
        have = {}
        for d, i, p in zip(old["density"], old["env_index"], old["planner"]):
            have.setdefault((d, int(i)), set()).add(p)
        complete = {k for k, ps in have.items() if set(self.planners) <= ps}
        done, keep = [], set()
        for d, s, e in self.todo:
            if all((d, i) in complete for i in range(s, e)):
                done.append((d, s, e))
                keep.update((d, i) for i in range(s, e))
        # Rows of chunks that did not finish are dropped and computed again.
        idx = [k for k, (d, i, p) in enumerate(zip(old["density"], old["env_index"], old["planner"]))
               if (d, int(i)) in keep and p in self.planners]
        cols = {c: [v[k] for k in idx] for c, v in _plain(old).items()}
        _core.write_runs(str(self.out), cols)
        self.parts.append(cols)
        self.todo = [t for t in self.todo if t not in done]

    def record(self, cols):
        self.parts.append(cols)
        if self.out is not None:
            _core.append_runs(str(self.out), cols)


def _default_chunk(client, runs: int, n_studies: int, n_densities: int) -> int:
    try:
        workers = max(1, len(client.scheduler_info().get("workers", {})))
    except Exception:
        workers = 1
    # About sixteen chunks per worker thread keeps every thread busy to the end (a chunk costs
    # some 5-8 ms of scheduling, docs/performance.md).
    try:
        threads = sum(w.get("nthreads", 1) for w in client.scheduler_info()["workers"].values())
    except Exception:
        threads = workers
    total = runs * n_studies * n_densities
    return max(1, math.ceil(total / (16 * max(1, threads)) / max(1, n_studies * n_densities)))


def _run(client, studies: List[_Study], progress: bool) -> None:
    from distributed import as_completed

    futures = {}
    tag = uuid.uuid4().hex[:8]
    for k, st in enumerate(studies):
        for d, s, e in st.todo:
            f = client.submit(_chunk_task, d, s, e, st.seed, st.planners, st.bundle,
                              key=f"fuzzypilot-{tag}-{k}-{d}-{s}", pure=False)
            futures[f] = st
    bar = None
    if progress and futures:
        from tqdm import tqdm

        bar = tqdm(total=len(futures), desc="chunks", unit="chunk", file=sys.stderr)
    try:
        for f in as_completed(list(futures)):
            try:
                cols = f.result()
            except CampaignError:
                raise
            except Exception as e:  # a worker that kept dying, a lost connection ...
                raise CampaignError(f"chunk {f.key}: {type(e).__name__}: {e}") from None
            futures[f].record(cols)
            if bar is not None:
                bar.update(1)
    finally:
        for f in futures:
            if not f.done():
                f.cancel()
        if bar is not None:
            bar.close()


def run_study(client, runs: int = 300, seed: int = 0, densities: Optional[Sequence[str]] = None,
              planners: Optional[Sequence[str]] = None, config=None, chunk: Optional[int] = None,
              out=None, progress: bool = False):
    """The study of ``fp.montecarlo(runs, seed, planners, densities, config=config)`` on a
    dask cluster; returns the same runs table (a pandas DataFrame), row for row and bit for
    bit. ``config`` is a TOML path or a dict of its tables; ``chunk`` environments per task
    (default: about four tasks per worker); ``out`` a CSV file that rows are appended to as
    chunks finish, and from which a rerun resumes."""
    chunk = chunk or _default_chunk(client, runs, 1, len(densities or DENSITIES))
    st = _Study(runs, seed, densities, planners, config, chunk, out)
    _run(client, [st], progress)
    return _frame(st.parts)


def run_many(client, studies: Sequence[Dict[str, Any]], chunk: Optional[int] = None,
             progress: bool = False) -> list:
    """Several studies at once (each a dict of ``run_study``'s arguments but ``out``), their
    chunks on the cluster together; returns their runs tables in order. The tuner evaluates a
    population of trials this way."""
    studies = list(studies)
    if not studies:
        return []
    chunk = chunk or _default_chunk(client, max(s.get("runs", 300) for s in studies),
                                    len(studies), len(DENSITIES))
    objs = [_Study(s.get("runs", 300), s.get("seed", 0), s.get("densities"), s.get("planners"),
                   s.get("config"), chunk, None) for s in studies]
    _run(client, objs, progress)
    return [_frame(st.parts) for st in objs]


def run_sweep(client, grid: Dict[str, Sequence[Any]], runs: int = 100, seed: int = 0,
              densities: Optional[Sequence[str]] = None, planners: Optional[Sequence[str]] = None,
              config=None, chunk: Optional[int] = None, out=None, progress: bool = False):
    """One study per point of the product of ``grid`` (config keys such as ``"uav.r_s"`` or
    ``"flight.stuck_window_s"`` to lists of values), all on the same environments, their
    chunks on the cluster at once. Returns one table: a column per swept key, then the runs
    columns. ``out`` is a folder holding one runs file per point (``point_K.csv``, with
    ``points.json`` naming them), from which a rerun resumes."""
    if not grid:
        raise CampaignError("the sweep grid is empty")
    keys = list(grid)
    for k in keys:
        if not list(grid[k]):
            raise CampaignError(f"sweep key `{k}` has no values")
    base = _bundle(config)
    points = list(itertools.product(*(list(grid[k]) for k in keys)))
    outdir = Path(out) if out is not None else None
    if outdir is not None:
        outdir.mkdir(parents=True, exist_ok=True)
        (outdir / "points.json").write_text(json.dumps(
            [{"file": f"point_{i}.csv", **dict(zip(keys, p))} for i, p in enumerate(points)],
            indent=1))
    chunk = chunk or _default_chunk(client, runs, len(points), len(densities or DENSITIES))
    studies = []
    for i, p in enumerate(points):
        table = json.loads(json.dumps(base["table"]))
        for k, v in zip(keys, p):
            _set_key(table, k, v)
        st = _Study(runs, seed, densities, planners, None, chunk,
                    None if outdir is None else outdir / f"point_{i}.csv")
        st.bundle = {"table": table, "controller": base["controller"],
                     "source": f"{base['source']} with " + ", ".join(f"{k} = {v}" for k, v in zip(keys, p))}
        studies.append(st)
    _run(client, studies, progress)
    import pandas as pd

    frames = []
    for p, st in zip(points, studies):
        df = _frame(st.parts)
        for k, v in reversed(list(zip(keys, p))):
            df.insert(0, k, [v] * len(df))
        frames.append(df)
    return pd.concat(frames, ignore_index=True)


def connect(scheduler: Optional[str] = None, workers: Optional[int] = None,
            threads_per_worker: int = 1, timeout: float = 5.0):
    """A client: of the scheduler at ``scheduler`` (an error within ``timeout`` seconds when
    it cannot be reached), or of a new LocalCluster of ``workers`` processes (default: one
    per core) of ``threads_per_worker`` threads."""
    from distributed import Client, LocalCluster

    if scheduler:
        try:
            return Client(scheduler, timeout=f"{timeout}s")
        except (OSError, TimeoutError) as e:
            raise CampaignError(
                f"cannot reach the dask scheduler at {scheduler} within {timeout:g} s: {e}"
            ) from None
    n = workers or os.cpu_count() or 1
    # dask's workers set MALLOC_TRIM_THRESHOLD_=65536, which turns off glibc's adaptive mmap
    # threshold: every flight's memory map (megabytes) would then be mapped and faulted in
    # afresh. Our workers keep glibc's default (docs/cluster.md: do the same for remote ones).
    import dask

    environ = dict(dask.config.get("distributed.nanny.pre-spawn-environ", {}))
    environ.pop("MALLOC_TRIM_THRESHOLD_", None)
    dask.config.set({"distributed.nanny.pre-spawn-environ": environ})
    cluster = LocalCluster(n_workers=n, threads_per_worker=threads_per_worker,
                           processes=True, dashboard_address=None)
    return Client(cluster)


def main(argv: Optional[Sequence[str]] = None) -> int:
    p = argparse.ArgumentParser(prog="python -m fuzzypilot.campaign", description=__doc__.split("\n\n")[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    for name in ("study", "sweep"):
        s = sub.add_parser(name)
        s.add_argument("--runs", type=int, default=300 if name == "study" else 100)
        s.add_argument("--seed", type=int, default=0)
        s.add_argument("--densities", default=",".join(DENSITIES))
        s.add_argument("--planners", default=",".join(PLANNERS))
        s.add_argument("--config")
        s.add_argument("--chunk", type=int)
        s.add_argument("--out")
        s.add_argument("--scheduler", help="tcp://HOST:8786 (default: a LocalCluster here)")
        s.add_argument("--workers", type=int, help="LocalCluster workers (default: one per core)")
        if name == "sweep":
            s.add_argument("--grid", action="append", required=True,
                           help="KEY=V1,V2,... (repeat for a product), e.g. uav.r_s=40,50,60")
    a = p.parse_args(argv)
    try:
        client = connect(a.scheduler, a.workers)
    except CampaignError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    try:
        kw = dict(runs=a.runs, seed=a.seed, densities=a.densities.split(","),
                  planners=a.planners.split(","), config=a.config, chunk=a.chunk, out=a.out,
                  progress=True)
        if a.cmd == "study":
            df = run_study(client, **kw)
            print(tables(df, a.seed, a.runs)[1])
        else:
            grid = {}
            for g in a.grid:
                k, _, vs = g.partition("=")
                if not vs:
                    raise CampaignError(f"--grid `{g}`: expected KEY=V1,V2,...")
                grid[k] = [_number(v) for v in vs.split(",")]
            df = run_sweep(client, grid, **kw)
            keys = list(grid)
            for point, part in df.groupby(keys, sort=False):
                point = point if isinstance(point, tuple) else (point,)
                print(", ".join(f"{k} = {v}" for k, v in zip(keys, point)))
                print(tables(part, a.seed, a.runs)[1])
        return 0
    except (CampaignError, fp.FuzzyPilotError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    finally:
        client.close()


def _number(v: str):
    for t in (int, float):
        try:
            return t(v)
        except ValueError:
            pass
    return {"true": True, "false": False}.get(v, v)


if __name__ == "__main__":
    sys.exit(main())
