# bedload: the whole pipeline, driven by make's dependency graph.
#   make        install what is missing, build, run the paper's case, render, report
#   make test   build everything and run every test
#   make nightly / make bench   the long validation runs / the benchmarks
SHELL := /bin/bash
BUILD ?= build
BIN := $(BUILD)/bin/bedload
OUT ?= out
JOBS ?= 2
ARCH ?= native

.PHONY: all deps build test nightly bench clean FORCE

all: pipeline
	@echo "bedload: report at $(OUT)/report/index.html and $(OUT)/report/report.pdf"

deps:
	@scripts/install-deps

$(BUILD)/CMakeCache.txt: | deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release -DBEDLOAD_ARCH=$(ARCH) >/dev/null

# Always asks cmake; the binary's timestamp changes only when it is relinked.
$(BIN): $(BUILD)/CMakeCache.txt FORCE
	@cmake --build $(BUILD) -j$(JOBS) 2>&1 | grep -v -E '^\[|^Consolidate|^-- ' || true
	@test -x $(BIN)

build: $(BIN)

$(OUT)/table1_single/run.h5: configs/table1_single.yaml $(BIN)
	@mkdir -p $(@D)
	$(BIN) run $< -o $@

$(OUT)/table1_group/run.h5: configs/table1_group.yaml $(BIN)
	@mkdir -p $(@D)
	$(BIN) run $< -o $@

RUNS := $(OUT)/table1_single/run.h5 $(OUT)/table1_group/run.h5
PIPELINE := $(RUNS)
-include mk/*.mk

pipeline: $(PIPELINE)

test: $(BIN)
	cd $(BUILD) && ctest --output-on-failure -j$(JOBS)

# Google Benchmark: items/s = particle-steps/s (frames/s for the renderer).
bench: $(BIN)
	@mkdir -p $(OUT)/bench
	$(BUILD)/bin/bedload_bench --benchmark_out=$(OUT)/bench/bench.json --benchmark_out_format=json

clean:
	rm -rf $(BUILD) $(OUT)

FORCE:
