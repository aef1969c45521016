# The project's commands. `make test` is what CI runs (.ci/run).
PY ?= python3

.PHONY: install lint test test-rust test-python bench example

install:
	$(PY) -m pip install -q -e ".[test,bench]"

# Format and lint: rustfmt, clippy and rustdoc (warnings are errors), ruff.
lint:
	cargo fmt --all -- --check
	cargo clippy --workspace --all-targets --release -- -D warnings
	RUSTDOCFLAGS="-D warnings" cargo doc -p pushcore --no-deps -q
	$(PY) -m ruff check .
	$(PY) -m ruff format --check .

test-rust:
	cargo test -p pushcore --release

test-python: install
	$(PY) -m pytest -q

# The whole suite: format and lint, Rust unit tests and doctests, then pytest
# against the installed package.
test: install lint test-rust
	$(PY) -m pytest -q

example: install
	mkdir -p out
	pushsense simulate examples/disk_polygon.json -o out/disk_polygon.json --plot out/disk_polygon.png

bench: install
	cargo bench -p pushcore
	$(PY) benchmarks/bench_simulate.py
	$(PY) benchmarks/bench_handover.py
	$(PY) benchmarks/bench_locate.py
