# uniat — the two commands a user needs: `make demo`, `make test`.
# Builds with Ninja into build/ (Release), -j2 by default.

BUILD ?= build
JOBS ?= 2
CMAKE_FLAGS ?=
UNIAT := $(BUILD)/apps/uniat
DEMO := data/synthetic/frame-block/project.json
COMPARE_DEMO := data/synthetic/frame-demo/project.json

.PHONY: all deps bench-deps configure build test demo bench clean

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
	UNIAT=$(UNIAT) BUILD=$(BUILD) scripts/bench-bal.sh

clean:
	rm -rf $(BUILD)
