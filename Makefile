# quietstep — the two commands a new user needs: `make run` and `make test`.
PRESET ?= release
BUILD_DIR := build/$(PRESET)
ARGS ?=

.PHONY: all deps configure build run test test-fast bench experiments claims clean

all: build

deps:
	@scripts/setup-deps.sh

configure: deps
	@cmake --preset $(PRESET) > /dev/null

build: configure
	@cmake --build --preset $(PRESET) -j 2

run: build
	@$(BUILD_DIR)/apps/quietstep run $(ARGS)

test: build
	@ctest --preset $(PRESET)

# Every tier but the slow closed-loop tests (tests/CMakeLists.txt): a quick check while working.
test-fast: build
	@ctest --preset $(PRESET) --label-exclude slow

# Every experiment, the claims, the benchmarks, the figures and the generated tables of
# docs/experiments.md (resumable: runs this build finished are kept). About 20 min on 2 cores.
experiments: build
	@$(BUILD_DIR)/apps/quietstep report --bench $(BUILD_DIR)/bench $(ARGS)

# The claims of config/claims.yaml on the report's results (running what they need).
claims: build
	@$(BUILD_DIR)/apps/quietstep claims $(ARGS)

bench: build
	@for b in $(BUILD_DIR)/bench/bench_*; do echo "== $$b"; $$b --benchmark_min_time=0.2; done

clean:
	@rm -rf build
