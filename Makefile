# rotorlab: the two commands a newcomer needs.
#   make demo   installs the dependencies, builds, runs the simulated TRMS under rotorlabd with a live monitor
#   make test   installs the dependencies, builds, runs the whole test suite with ctest
#   make bench  the benchmarks (bench/), each a ratio against a reference from the same run
#   make experiments  the thesis' experiments (experiments/), with metrics and plots
#   make results  the experiments rerun against their committed expectations (ONLY=name,name JOBS=n)
#   make release-builds  a user's plain Release build with GCC 12 and clang 19, and the same warning-free
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: all deps build demo test bench experiments results fuzz release-builds clean

all: build

deps:
	scripts/install-deps.sh

$(BUILD)/build.ninja:
	cmake -S . -B $(BUILD) -G Ninja -DROTORLAB_WERROR=ON $(CMAKE_FLAGS)

build: deps $(BUILD)/build.ninja
	cmake --build $(BUILD) -j $(JOBS)

demo: build
	scripts/demo.sh $(BUILD)

test: build
	scripts/run-tests.sh $(BUILD) $(JOBS)

# Benchmarks print ratios against references measured in the same run (docs/performance.md).
bench: build
	scripts/install-deps.sh --bench
	$(BUILD)/bench/bench_plant_step
	bench/lockstep.sh $(BUILD) 60
	bench/engines.sh $(BUILD) 5
	bench/campaign.sh $(BUILD) 60
	bench/latency.sh --build $(BUILD) --seconds 60
	bench/swap.sh $(BUILD) 5000
	$(BUILD)/bench/bench_plugin_update
	$(BUILD)/bench/bench_json_writer --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
	bench/lqg_synthesis.sh $(BUILD)
	bench/type_reduction.sh $(BUILD)
	bench/preflight.sh $(BUILD) 20
	bench/swap_preflight.py $(BUILD) 5
	bench/peers.sh --build $(BUILD) --seconds 60 --repeats 5

# libFuzzer campaigns on the config loader and the command validator (tests/fuzz/run.sh).
FUZZ_SECONDS ?= 600
fuzz: deps
	tests/fuzz/run.sh $(BUILD) $(FUZZ_SECONDS)

# The thesis experiments (experiments/*.toml) on the whole stack in lockstep; results, metrics and
# plots in $(BUILD)/experiments/NAME (docs/experiments.md, docs/results.md).
experiments: build
	experiments/run_all.sh $(BUILD) $(BUILD)/experiments

# Every scenario with an expectation (experiments/expected/NAME.json) rerun and its figures compared
# (docs/results.md "How the figures are kept"); ONLY=name,name for some. Fails listing every figure
# out of its tolerance. `experiments/results.py update` rewrites the expectations.
ONLY ?=
JOBS ?= 2
results: build
	experiments/results.py check --build $(BUILD) --out $(BUILD)/results --jobs $(JOBS) $(if $(ONLY),--only $(ONLY))

# Release (-O3) with GCC 12 and clang 19, plain and with warnings as errors (scripts/release-builds.sh).
release-builds: deps
	scripts/release-builds.sh

clean:
	rm -rf $(BUILD)
