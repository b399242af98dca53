# netpen: the two commands the README gives.
#   make demo   install missing deps, build, run the paper-tank experiment
#   make test   install missing deps, build, run the whole test suite
PRESET ?= release
ifeq ($(CI),true)
PRESET := ci
endif
BUILD := build/$(PRESET)
JOBS ?= 2
# Per-test limit (s). The sanitizer build runs the integration survey several times slower.
TEST_TIMEOUT ?= 900

.PHONY: all deps configure build demo test bench asan clean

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
	@$(MAKE) test PRESET=asan TEST_TIMEOUT=3600

clean:
	rm -rf build
