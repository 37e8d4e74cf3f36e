"""fuzzypilot: fuzzy-logic UAV motion planning from Python.

>>> import fuzzypilot as fp
>>> fis = fp.Fis.paper()
>>> out = fis.evaluate({"obstacle_distance": 100, "obstacle_angle": 0,
...                     "target_distance": 3000, "target_angle": 0})
>>> round(out["heading_change"], 9)
0.0
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Union

import numpy as np

from . import _core
from ._core import (
    Fis,
    FisFileError,
    FuzzyPilotError,
    InternalError,
    Map,
    ParameterError,
    Scenario,
    ScenarioError,
    c_pocket,
    generate,
    load_map,
    optimal,
    paper_fll,
    redefined_cells,
)

#: The package's version: the workspace's, compiled into the extension (one place:
#: Cargo.toml's `[workspace.package] version`, which the CLI and the wheel's metadata read too).
__version__: str = _core.__version__

__all__ = [
    "__version__",
    "Fis",
    "Scenario",
    "Map",
    "load_map",
    "Result",
    "StudyResult",
    "generate",
    "c_pocket",
    "simulate",
    "optimal",
    "montecarlo",
    "Environments",
    "redefined_cells",
    "paper_fll",
    "FuzzyPilotError",
    "FisFileError",
    "ScenarioError",
    "ParameterError",
    "InternalError",
]

PathLike = Union[str, "os.PathLike[str]"]


def __getattr__(name: str):
    # PEP 562: `fp.plot` (and `fp.tune`) load on first use, so matplotlib stays optional and
    # both `import fuzzypilot.plot` and `fp.plot.trajectory(...)` work.
    if name in ("plot", "tune", "campaign"):
        import importlib

        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module 'fuzzypilot' has no attribute {name!r}")


@dataclass
class Result:
    """One flight: metrics as attributes, ``trajectory`` as numpy float64 columns
    (t, x, y, heading_deg, speed_mps, turn_rate_rad_s, heading_cmd_deg, speed_cmd_mps)."""

    planner: str
    outcome: str
    targets_reached: int
    steps: int
    time_s: float
    distance_m: float
    control_effort: float
    optimal_length_m: Optional[float]
    optimality: Optional[float]
    min_clearance_m: float
    #: Why a failed flight failed (docs/reproduction.md's rules); None when it reached its
    #: targets or is the unjudged optimal reference.
    failure_mode: Optional[str]
    trajectory: Dict[str, np.ndarray] = field(repr=False)
    #: Each moving obstacle's reference point (``x``, ``y`` numpy columns aligned with
    #: ``trajectory["t"]``); empty in a static world.
    moving: List[Dict[str, np.ndarray]] = field(default_factory=list, repr=False)
    #: Closest approach to a moving obstacle (m); None in a static world.
    min_moving_clearance_m: Optional[float] = None


def simulate(scenario: Scenario, planner: str = "flc", config: Optional[PathLike] = None,
             controller: Optional[PathLike] = None) -> Result:
    """Flies ``planner`` ("flc", "apf", "dwa", "vfh", "tangentbug" or "optimal") through ``scenario``.

    ``config`` is a TOML study config (flight, apf, follower sections); ``controller`` a FIS
    file flown instead of the paper's controller.
    """
    d = _core.simulate(scenario, planner,
                       None if config is None else str(config),
                       None if controller is None else str(controller))
    return Result(**d)


@dataclass
class StudyResult:
    """Runs of a Monte Carlo study (a pandas DataFrame when pandas is installed, else a dict
    of numpy columns), its summary (the dict of ``summary.json``) and the printed tables."""

    runs: Any
    summary: Dict[str, Any]
    tables: str
    config: Optional[str] = None

    def __iter__(self):
        return iter((self.runs, self.summary))


def montecarlo(runs: int = 300, seed: int = 0, planners: Optional[Sequence[str]] = None,
               densities: Optional[Sequence[str]] = None, threads: Optional[int] = None,
               config: Optional[PathLike] = None, first: int = 0) -> StudyResult:
    """Runs the paper's study: ``runs`` environments per density, every planner on each.

    The same arguments give the same numbers as ``fuzzypilot montecarlo``. ``first`` starts at
    environment ``first`` of each density (a chunk of a larger study, with the seeds the whole
    study gives those environments).
    """
    cols, summary, tables = _core.montecarlo(
        runs, seed,
        None if planners is None else list(planners),
        None if densities is None else list(densities),
        threads,
        None if config is None else str(config),
        first,
    )
    return _study_result(cols, summary, tables, config)


def _study_result(cols: dict, summary: str, tables: str, config: Optional[PathLike]) -> StudyResult:
    try:
        import pandas as pd
        table: Any = pd.DataFrame(cols)
    except ImportError:
        table = {k: (v if isinstance(v, np.ndarray) else np.asarray(v)) for k, v in cols.items()}
    return StudyResult(table, json.loads(summary), tables, None if config is None else str(config))


class Environments:
    """A study's environments and optimal routes, generated once and held in memory, to fly
    under many configs: ``Environments(300, seed=1000).fly(["flc"], config=c)`` gives the rows
    of ``montecarlo(300, seed=1000, planners=["flc"], config=c)``, without generating the
    worlds again. ``config`` here decides the worlds (its ``[generator]``, ``[uav]`` and
    ``[moving]``); a ``fly`` config that differs in those is a ``ParameterError``. The default
    study's 900 environments hold about 2 GB (2.3 MB each on the default 3500 m map).
    """

    def __init__(self, runs: int = 300, seed: int = 0, densities: Optional[Sequence[str]] = None,
                 threads: Optional[int] = None, config: Optional[PathLike] = None, first: int = 0):
        self._envs = _core.Environments(
            runs, seed, None if densities is None else list(densities), threads,
            None if config is None else str(config), first)

    def __len__(self) -> int:
        return len(self._envs)

    def fly(self, planners: Optional[Sequence[str]] = None, threads: Optional[int] = None,
            config: Optional[PathLike] = None) -> StudyResult:
        """Flies ``planners`` (the paper's three by default) on every environment."""
        cols, summary, tables = self._envs.fly(
            None if planners is None else list(planners), threads,
            None if config is None else str(config))
        return _study_result(cols, summary, tables, config)
