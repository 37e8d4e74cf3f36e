import importlib.util
import os
import subprocess
import sys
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


@pytest.fixture(scope="session")
def example():
    """Imports a script of examples/ by name (they are not a package), as a module."""

    def load(name):
        spec = importlib.util.spec_from_file_location(name, ROOT / "examples" / f"{name}.py")
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
        return mod

    return load


@pytest.fixture(autouse=True)
def _mpl(tmp_path, monkeypatch):
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.setenv("MPLCONFIGDIR", str(tmp_path / "mpl"))
