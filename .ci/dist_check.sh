#!/usr/bin/env bash
# The check of `make dist`'s wheel (issue 30, docs/cluster.md): at most 3 MiB, its extension
# needs no glibc symbol newer than 2.17, and it installs and runs in a fresh venv on a PATH
# without any Rust toolchain: import, the paper's controller, a two-environment study, a plot.
set -euo pipefail
cd "$(dirname "$0")/.."
whl=$(ls dist/fuzzypilot-*-cp39-abi3-*manylinux2014_x86_64*.whl)
ls dist/fuzzypilot-*.tar.gz > /dev/null
size=$(stat -c %s "$whl")
echo "wheel: $whl, $size bytes"
if [ "$size" -gt $((3 * 1024 * 1024)) ]; then
    echo "error: the wheel is over 3 MiB" >&2
    exit 1
fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 - "$whl" "$tmp" <<'PY'
import sys, zipfile
with zipfile.ZipFile(sys.argv[1]) as z:
    so = [n for n in z.namelist() if n.endswith(".so")]
    assert len(so) == 1, so
    open(sys.argv[2] + "/core.so", "wb").write(z.read(so[0]))
PY
newest=$(objdump -T "$tmp/core.so" | grep -o 'GLIBC_[0-9.]*' | sort -uV | tail -1)
echo "newest glibc symbol version: $newest"
if [ "$(printf '%s\nGLIBC_2.17\n' "$newest" | sort -V | tail -1)" != "GLIBC_2.17" ]; then
    echo "error: the extension needs $newest, newer than GLIBC_2.17" >&2
    exit 1
fi
python3 -m venv "$tmp/venv"
"$tmp/venv/bin/python" -m pip install --quiet "$whl" matplotlib
version=$(sed -n 's/^version = "\(.*\)"/\1/p' Cargo.toml | head -1)
# No Rust on PATH: nothing can compile, so the wheel must be complete.
env -i HOME="$HOME" PATH="$tmp/venv/bin:/usr/bin:/bin" MPLBACKEND=Agg MPLCONFIGDIR="$tmp" \
    EXPECTED_VERSION="$version" OUT="$tmp" "$tmp/venv/bin/python" - <<'PY'
import os, shutil
assert shutil.which("cargo") is None and shutil.which("rustc") is None, "Rust is on PATH"
import fuzzypilot as fp
from fuzzypilot import plot
from importlib.metadata import version

assert fp.__version__ == os.environ["EXPECTED_VERSION"] == version("fuzzypilot"), fp.__version__
out = fp.Fis.paper().evaluate({"obstacle_distance": 20.0, "obstacle_angle": 30.0,
                               "target_distance": 500.0, "target_angle": 10.0})
assert set(out) == {"heading_change", "speed"} and all(abs(v) < 1e3 for v in out.values()), out
st = fp.montecarlo(runs=2, densities=["simple"])
assert list(st.runs["planner"]) == ["optimal", "flc", "apf"] * 2, st.runs["planner"]
s = fp.generate("simple", 1)
plot.trajectory(s, fp.simulate(s, "flc")).savefig(os.environ["OUT"] + "/t.png")
assert os.path.getsize(os.environ["OUT"] + "/t.png") > 10_000
print(f"wheel smoke: fuzzypilot {fp.__version__} imports, evaluates, flies and plots without Rust")
PY
