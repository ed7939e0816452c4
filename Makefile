# quietstep — the two commands a new user needs: `make run` and `make test`.
PRESET ?= release
BUILD_DIR := build/$(PRESET)
ARGS ?=

.PHONY: all deps configure build run test bench clean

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

bench: build
	@for b in $(BUILD_DIR)/bench/bench_*; do echo "== $$b"; $$b --benchmark_min_time=0.2; done

clean:
	@rm -rf build
