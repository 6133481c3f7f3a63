# Quick start: `make demo` and `make test`. Both install what is missing, then build.
BUILD ?= build
BUILD_TYPE ?= Release
WERROR ?= OFF
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all deps deps-tool configure configure-tool build cli test test-asan fuzz demo reproduce \
	bench bench-smoke clean format

all: build

deps:
	@bash scripts/install-deps.sh

# Only what the command-line tool needs to build and run (no test or fuzz tools).
deps-tool:
	@bash scripts/install-deps.sh tool

# Every part; the parts are named because a `make demo` before may have switched them off in the
# same folder (the library's objects are shared between the two).
configure: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DANPC_WERROR=$(WERROR) \
	  -DANPC_BUILD_TESTS=ON -DANPC_BUILD_BENCH=ON -DANPC_BUILD_EXAMPLES=ON $(CMAKE_FLAGS) >/dev/null

# The library and the tool only: configuring finds neither GoogleTest nor Google Benchmark.
configure-tool: deps-tool
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) -DANPC_WERROR=$(WERROR) \
	  -DANPC_BUILD_TESTS=OFF -DANPC_BUILD_BENCH=OFF -DANPC_BUILD_EXAMPLES=OFF $(CMAKE_FLAGS) >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS) -- --no-print-directory

# The command-line tool alone: what the demo and `make reproduce` run (no tests, benchmarks or
# examples to compile).
cli: configure-tool
	@cmake --build $(BUILD) -j $(JOBS) --target anpc_cli -- --no-print-directory

test: build
	@ctest --test-dir $(BUILD) --output-on-failure -j $(JOBS)

# AddressSanitizer and UBSan build of everything, tests run under it; in unity batches as the
# Release build (test_headers_compile_alone checks that every public header compiles alone).
test-asan:
	@$(MAKE) --no-print-directory test BUILD=build-asan BUILD_TYPE=RelWithDebInfo \
	  CMAKE_FLAGS="-DANPC_SANITIZE=ON -DANPC_BUILD_BENCH=OFF -DANPC_BUILD_EXAMPLES=OFF"

# libFuzzer on the readers of user files (scenario, CSV trajectory, both model files), each for
# FUZZ_SECONDS under ASan and UBSan: clang++ in its own build folder (fuzz/README.md).
FUZZ_SECONDS ?= 60
fuzz: deps
	@cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=None \
	  -DANPC_BUILD_FUZZ=ON -DANPC_BUILD_APPS=OFF -DANPC_BUILD_TESTS=OFF -DANPC_BUILD_BENCH=OFF \
	  -DANPC_BUILD_EXAMPLES=OFF $(CMAKE_FLAGS) >/dev/null
	@cmake --build build-fuzz -j $(JOBS) -- --no-print-directory
	@bash scripts/fuzz.sh build-fuzz $(FUZZ_SECONDS)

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
	@rm -rf build build-asan build-fuzz
