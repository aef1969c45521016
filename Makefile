# The project's commands. `make test` is what CI runs (.ci/run).
PY ?= python3

.PHONY: install test test-rust test-python bench example

install:
	$(PY) -m pip install -q -e ".[test,bench]"

# The whole suite: Rust unit tests, then pytest against the installed package.
test: install
	cargo test -p pushcore --release
	$(PY) -m pytest -q

example: install
	mkdir -p out
	pushsense simulate examples/disk_polygon.json -o out/disk_polygon.json --plot out/disk_polygon.png

bench: install
	cargo bench -p pushcore
	$(PY) benchmarks/bench_simulate.py
	$(PY) benchmarks/bench_locate.py
