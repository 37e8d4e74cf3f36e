import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]


@pytest.fixture(scope="session")
def cli():
    """Runs the fuzzypilot CLI (debug build, compiled by `cargo test` earlier in `make test`)."""

    def run(*args, input=None, check=True):
        p = subprocess.run(["cargo", "run", "--quiet", "--bin", "fuzzypilot", "--", *map(str, args)],
                           cwd=ROOT, input=input, capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"fuzzypilot {' '.join(map(str, args))} failed: {p.stderr}")
        return p

    return run


@pytest.fixture(autouse=True)
def _mpl(tmp_path, monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("MPLCONFIGDIR", str(tmp_path / "mpl"))
