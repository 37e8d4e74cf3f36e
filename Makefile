# `make test` installs everything the tests need into .venv and runs every check and test.
VENV ?= .venv
PY := $(VENV)/bin/python
PYDEPS := maturin pytest "numpy>=2" scipy networkx matplotlib pandas scikit-fuzzy shapely pyfuzzylite optuna cmaes tomli-w tqdm dask distributed "gymnasium>=1.0"

.PHONY: test venv wheel rust-checks pytest bench results dist dist-check

test: rust-checks pytest dist-check

$(PY):
	python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet $(PYDEPS)

venv: $(PY)

# fuzzylite's example systems are read in place (GPL: never copied here); without them the
# dataset checks say so and pass.
EXAMPLES ?= $(or $(FUZZYLITE_EXAMPLES),../shared/fuzzylite-examples)
# The shared city and indoor maps (read in place, never copied); without them their checks skip.
MAPS ?= $(or $(FUZZYPILOT_MAPS),../shared/maps)

rust-checks:
	@test -d "$(EXAMPLES)" || echo "note: $(EXAMPLES) not found: fuzzylite's 39 dataset checks are skipped (set FUZZYLITE_EXAMPLES)"
	cargo fmt --all --check
	cargo clippy --workspace --all-targets -- -D warnings
	FUZZYLITE_EXAMPLES="$(abspath $(EXAMPLES))" FUZZYPILOT_MAPS="$(abspath $(MAPS))" cargo test --workspace
	RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps

wheel: venv
	$(PY) -m pip install --quiet --no-build-isolation --force-reinstall --no-deps ./crates/pybind

pytest: wheel
	FUZZYLITE_EXAMPLES="$(abspath $(EXAMPLES))" FUZZYPILOT_MAPS="$(abspath $(MAPS))" MPLBACKEND=Agg MPLCONFIGDIR=$$(mktemp -d) $(PY) -m pytest -q -rs crates/pybind/tests

# Criterion benchmarks (rule evaluation latency, one step, one flight); see docs/performance.md.
bench:
	cargo bench --bench rule_eval --bench flight

# Regenerates docs/results.md's numbers and figures (see docs/results.md).
results: wheel
	cargo run --release -- montecarlo --out results
	MPLBACKEND=Agg $(PY) examples/paper_figures.py results docs/img

# An abi3 wheel for glibc 2.17 or newer (manylinux2014: linked by zig, from the `ziglang`
# package), stripped of debug information, and an sdist, both in dist/ (docs/cluster.md).
ZIGLANG ?= ziglang==0.13.0
dist: venv
	$(PY) -m pip install --quiet "$(ZIGLANG)"
	rm -rf dist
	PATH="$(abspath $(VENV))/bin:$$PATH" $(PY) -m maturin build --release --strip --zig --compatibility manylinux2014 -m crates/pybind/Cargo.toml --out dist
	$(PY) -m maturin sdist -m crates/pybind/Cargo.toml --out dist

# The wheel installs and runs in a fresh venv without Rust (.ci/dist_check.sh).
dist-check: dist
	bash .ci/dist_check.sh
