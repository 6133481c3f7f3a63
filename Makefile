# Quick start: `make demo` and `make test`. Both install what is missing, then build.
BUILD ?= build
BUILD_TYPE ?= Release
WERROR ?= OFF
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all deps configure build cli test test-asan demo reproduce bench bench-smoke clean format

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DANPC_WERROR=$(WERROR) $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS) -- --no-print-directory

# The command-line tool alone: what the demo and `make reproduce` run (no tests, benchmarks or
# examples to compile).
cli: configure
	@cmake --build $(BUILD) -j $(JOBS) --target anpc_cli -- --no-print-directory

test: build
	@ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

# AddressSanitizer and UBSan build of everything, tests run under it.
test-asan:
	@$(MAKE) --no-print-directory test BUILD=build-asan BUILD_TYPE=RelWithDebInfo \
	  CMAKE_FLAGS="-DANPC_SANITIZE=ON -DANPC_BUILD_BENCH=OFF -DANPC_BUILD_EXAMPLES=OFF"

demo: cli
	@bash scripts/demo.sh $(BUILD)

# The paper's section IV in one command: figures, out/reproduce/report.html and results.json.
reproduce: cli
	@$(BUILD)/anpc reproduce --out out/reproduce

bench: build
	@$(BUILD)/anpc_bench

# Runs every benchmark once, briefly, so that they keep compiling and running.
bench-smoke: build
	@$(BUILD)/anpc_bench --benchmark_min_time=0.001 >/dev/null

format:
	@clang-format -i $$(git ls-files '*.cpp' '*.hpp')

clean:
	@rm -rf build build-asan
