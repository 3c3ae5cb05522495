# Thin wrapper over scripts/install-deps.sh, CMake presets and the quatcheck
# CLI (as neovim's Makefile wraps CMake). Every target installs what is missing.
PRESET ?= default
BUILD := build/$(PRESET)
QUATCHECK := $(BUILD)/tools/quatcheck
FUZZ_SECONDS ?= 30
FUZZ_WORKERS ?= 1

.PHONY: all deps build test report fuzz bench clean

all: build

deps:
	@bash scripts/install-deps.sh

build: deps
	cmake --preset $(PRESET)
	cmake --build --preset $(PRESET)

test: build
	ctest --preset $(PRESET)

report: build
	$(QUATCHECK) report --out reports

fuzz: deps
	bash fuzz/campaign.sh --seconds $(FUZZ_SECONDS) --workers $(FUZZ_WORKERS)

bench: build
	mkdir -p build/bench
	$(BUILD)/bench/quatcheck_bench --benchmark_out=build/bench/bench.json --benchmark_out_format=json \
	  --qc_md=reports/performance.md
	python3 scripts/perf_accuracy.py build/bench/bench.json reports/results.json reports/performance.md

clean:
	rm -rf build
