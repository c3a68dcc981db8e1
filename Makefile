# uniat — the two commands a user needs: `make demo`, `make test`.
# Builds with Ninja into build/ (Release), -j2 by default.

BUILD ?= build
JOBS ?= 2
CMAKE_FLAGS ?=
UNIAT := $(BUILD)/apps/uniat
DEMO := data/synthetic/frame-block/project.json
COMPARE_DEMO := data/synthetic/frame-demo/project.json

.PHONY: all deps bench-deps configure build test demo bench clean lint test-sanitize fuzz fuzz-build \
  fuzz-smoke

all: build

deps:
	@scripts/install-deps.sh

bench-deps:
	@scripts/install-bench-deps.sh

configure: deps
	@if [ ! -f $(BUILD)/build.ninja ]; then \
	  cmake -S . -B $(BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS); \
	fi

build: configure
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)
	$(MAKE) --no-print-directory fuzz-smoke

# libFuzzer targets, one per reader (fuzz/README.md), in their own build
# folder: clang, ASan + UBSan, only the libraries the readers need.
FUZZ_BUILD ?= build-fuzz
FUZZ_SECONDS ?= 600
FUZZ_SMOKE_SECONDS ?= 5

fuzz-build: deps
	@if [ ! -f $(FUZZ_BUILD)/build.ninja ]; then \
	  cmake -S . -B $(FUZZ_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
	    -DCMAKE_CXX_COMPILER=clang++ -DUNIAT_FUZZ=ON; \
	fi
	cmake --build $(FUZZ_BUILD) -j $(JOBS)

# Every target for FUZZ_SECONDS (default 10 min each; 14 targets).
fuzz: fuzz-build
	scripts/fuzz.sh $(FUZZ_BUILD) $(FUZZ_SECONDS)

# Part of `make test`: every target a few seconds from its seeds, so that a
# reader that crashes on the shipped examples or a past reproducer (or within
# seconds of them) fails CI.
fuzz-smoke: fuzz-build
	scripts/fuzz.sh $(FUZZ_BUILD) $(FUZZ_SMOKE_SECONDS) --scratch

demo: build
	$(UNIAT) compare $(COMPARE_DEMO)
	$(UNIAT) adjust $(DEMO) --out=$(BUILD)/demo

bench: build bench-deps
	@mkdir -p $(BUILD)/bench
	$(BUILD)/bench/projection_benchmark --benchmark_out=$(BUILD)/bench/projection.json \
	  --benchmark_out_format=json
	$(BUILD)/bench/object_systems_benchmark --benchmark_out=$(BUILD)/bench/object_systems.json \
	  --benchmark_out_format=json
	$(BUILD)/bench/sensor_benchmark --benchmark_out=$(BUILD)/bench/sensor.json \
	  --benchmark_out_format=json
	$(BUILD)/bench/precision_benchmark --benchmark_out=$(BUILD)/bench/precision.json \
	  --benchmark_out_format=json
	UNIAT=$(UNIAT) BUILD=$(BUILD) scripts/bench-bal.sh

# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer
# (gcc, -O1, assertions on), in its own build folder; any report fails the
# test that made it. Not part of `make test` (a full build: ~20 min here).
SANITIZE_BUILD ?= build-sanitize
SANITIZE_FLAGS := -O1 -g1 -fno-omit-frame-pointer -fsanitize=address,undefined \
  -fno-sanitize-recover=undefined
SANITIZE_ENV := ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1 \
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1

# Tests whose expectation is a timed choice (table or chain, and how many
# segments could pay): under the sanitizers' instrumentation they time the
# sanitizer, not uniat. They run in `make test`; memory and UB reports of
# their code paths come from the other tests that take them.
SANITIZE_EXCLUDE := EvaluationChoice\.AutoBuildsOnlyWhatCouldPay|EvaluationChoice\.AutoTabulatesAMapProjection

test-sanitize: deps
	@if [ ! -f $(SANITIZE_BUILD)/build.ninja ]; then \
	  cmake -S . -B $(SANITIZE_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Sanitize \
	    -DCMAKE_CXX_FLAGS_SANITIZE="$(SANITIZE_FLAGS)" \
	    -DCMAKE_EXE_LINKER_FLAGS_SANITIZE="-fsanitize=address,undefined" \
	    -DCMAKE_SHARED_LINKER_FLAGS_SANITIZE="-fsanitize=address,undefined" \
	    -DCMAKE_MODULE_LINKER_FLAGS_SANITIZE="-fsanitize=address,undefined" \
	    -DUNIAT_BUILD_BENCHMARKS=OFF $(CMAKE_FLAGS); \
	fi
	cmake --build $(SANITIZE_BUILD) -j $(JOBS)
	cd $(SANITIZE_BUILD) && $(SANITIZE_ENV) ctest --output-on-failure -j $(JOBS) \
	  -E '$(SANITIZE_EXCLUDE)'

# clang-tidy's readability-function-size: no function in src/ or apps/ over
# LINT_LINES lines (scripts/lint.sh). Not part of `make test`.
LINT_LINES ?= 120

lint: configure
	@scripts/install-lint-deps.sh
	JOBS=$(JOBS) scripts/lint.sh $(BUILD) $(LINT_LINES)

clean:
	rm -rf $(BUILD)
