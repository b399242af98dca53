# netpen: the two commands the README gives.
#   make demo   install missing deps, build, run the paper-tank experiment
#   make test   install missing deps, build, run the whole test suite
# Developer targets (README, "Developer notes"; docs/fuzzing.md):
#   make asan        the whole suite under AddressSanitizer + UBSan (build/asan)
#   make tsan        the threaded modules' tests (video, DVL, vehicle, MAVLink) under ThreadSanitizer
#   make fuzz-smoke  each libFuzzer target for FUZZ_TIME seconds (clang, build/fuzz)
PRESET ?= release
ifeq ($(CI),true)
PRESET := ci
endif
BUILD := build/$(PRESET)
JOBS ?= 2
# Per-test limit (s). The sanitizer build runs the integration survey several times slower.
TEST_TIMEOUT ?= 900

FUZZ_TIME ?= 5
# The ctest labels `make tsan` runs: the modules with threads of their own (the camera capture thread,
# the DVL client, the vehicle runtime, the simulated vehicle), the MAVLink links between them, and the
# SIL runner's camera pipeline (threads).
TSAN_LABELS ?= video|dvl|vehicle|mavlink|simvehicle|threads

.PHONY: all deps configure build demo test bench asan tsan fuzz-build fuzz-smoke clean

all: build

deps:
	@bash scripts/install-deps.sh

configure: deps
	@cmake --preset $(PRESET) >/dev/null

build: configure
	@cmake --build $(BUILD) -j $(JOBS)
	@ln -sfn $(PRESET)/netpen build/netpen

demo: build
	@$(BUILD)/netpen experiment paper-tank --out results/paper-tank

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout $(TEST_TIMEOUT)

bench: build
	@for b in $(BUILD)/bench/bench_*; do echo "== $$b"; $$b; done

asan:
	@ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp UBSAN_OPTIONS=print_stacktrace=1 \
	  $(MAKE) test PRESET=asan TEST_TIMEOUT=3600

tsan: deps
	@cmake --preset tsan >/dev/null
	@cmake --build build/tsan -j $(JOBS)
	@cd build/tsan && TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1 suppressions=$(CURDIR)/tests/tsan.supp" \
	  ctest --output-on-failure -j $(JOBS) --timeout 1800 -L '$(TSAN_LABELS)'

fuzz-build: deps
	@cmake --preset fuzz >/dev/null
	@cmake --build build/fuzz -j $(JOBS) --target fuzzers

fuzz-smoke: fuzz-build
	@bash scripts/fuzz.sh -- -max_total_time=$(FUZZ_TIME)

clean:
	rm -rf build
