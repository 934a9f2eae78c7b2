# Two commands do all the set-up on a fresh Debian 12 machine:
#   make paper   install what is missing, build, run the main comparison, write results/
#   make test    install what is missing, build, run the whole test suite (ctest)
# Everything else is plain CMake; this file only strings the steps together.

BUILD_DIR  ?= build
BUILD_TYPE ?= Release
JOBS       ?= $(shell nproc)
CMAKE_ARGS ?=
RESULTS    ?= results
# The paper's comparison: docs/system.md's scenario and its heavy-load variant (docs/paper.md).
PAPER_CONFIGS ?= experiments/configs/paper.toml experiments/configs/heavy_load.toml \
                 experiments/configs/paper_horizons.toml
# WITH_DMS=1 adds the DMS-Ipopt "exact NMPC" closed loop (about 2 min; docs/dms_rover.md).
ifneq ($(WITH_DMS),)
PAPER_CONFIGS += experiments/configs/paper_dms.toml
endif
PYTHON_PLOT   ?= /usr/bin/python3
# make paper builds for this machine's CPU (-DOCTANE_NATIVE_ARCH=ON: -march=native) in a tree of
# its own, so that the compute times it reports are this machine's; the tree of make test and
# make install stays portable. NATIVE=0 runs the paper from $(BUILD_DIR) instead.
NATIVE    ?= 1
PAPER_DIR ?= $(if $(filter 1,$(NATIVE)),$(BUILD_DIR)-native,$(BUILD_DIR))
PAPER_CMAKE_ARGS = $(CMAKE_ARGS) $(if $(filter 1,$(NATIVE)),-DOCTANE_NATIVE_ARCH=ON,)

.PHONY: all deps configure build test paper install clean sanitize fuzz

all: build

deps:
	bash scripts/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) $(CMAKE_ARGS)

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

# Only the `octane` program is built for it (not the tests and benchmarks). A file with a [sweep]
# table (paper_horizons.toml) runs as a sweep on $(JOBS) worker processes into
# $(RESULTS)/<name>/ (resumable: an interrupted `make paper` continues where it stopped). A sweep
# folder left by another build (another git revision: its points are not this build's) is moved
# aside to $(RESULTS)/<name>.<revision> and the sweep runs afresh.
paper:
	$(MAKE) configure BUILD_DIR=$(PAPER_DIR) CMAKE_ARGS="$(PAPER_CMAKE_ARGS)"
	cmake --build $(PAPER_DIR) -j $(JOBS) --target octane_cli
	@for config in $(PAPER_CONFIGS); do \
	  name=$$(basename $$config .toml); \
	  if grep -q '^\[sweep\]' $$config; then \
	    out=$(RESULTS)/$$name; \
	    rev=$$($(PAPER_DIR)/experiments/cli/octane --version | sed -n 's/.*(git \([^,]*\),.*/\1/p'); \
	    if [ -f $$out/sweep.json ] && ! grep -q "\"revision\": \"$$rev\"" $$out/sweep.json; then \
	      old=$$(sed -n 's/.*"revision": "\([^"]*\)".*/\1/p' $$out/sweep.json); \
	      aside=$$out.$$old; [ -e $$aside ] && aside=$$aside.$$(date +%Y%m%d%H%M%S); \
	      echo "make paper: $$out holds the sweep of build $$old; moved to $$aside"; \
	      mv $$out $$aside || exit 1; \
	    fi; \
	    $(PAPER_DIR)/experiments/cli/octane sweep $$config --jobs $(JOBS) --output $$out || exit 1; \
	    cat $(RESULTS)/$$name/pivot_*.md; \
	    $(PYTHON_PLOT) scripts/plot_sweep.py $(RESULTS)/$$name $(RESULTS)/$$name/figures || exit 1; \
	  else \
	    $(PAPER_DIR)/experiments/cli/octane run $$config --output $(RESULTS) || exit 1; \
	    $(PYTHON_PLOT) scripts/plot_paper.py $(RESULTS)/$$name $(RESULTS)/$$name/figures || exit 1; \
	  fi; \
	done

# The whole suite under AddressSanitizer (with LeakSanitizer) and UndefinedBehaviorSanitizer, in
# its own build tree. Any report fails the test that triggered it (halt_on_error, no recovery from
# undefined behaviour). The allocation tests still count (tests/support uses the sanitizer's
# allocator hooks in this build). Optimised at -O1 (quicker to build, stacks still readable);
# the benchmarks are not built, they are not part of the suite; time limits are four times the
# normal build's (the paper's heavy-load closed loops take minutes there).
SANITIZE_DIR   ?= build-sanitize
SANITIZE_FLAGS ?= -fsanitize=address,undefined -fno-sanitize-recover=undefined \
                  -fno-omit-frame-pointer -g1
SANITIZE_ENV   ?= ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:abort_on_error=0:check_initialization_order=1:strict_init_order=1 \
                  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
sanitize: deps
	cmake -S . -B $(SANITIZE_DIR) -DCMAKE_BUILD_TYPE=Release -DOCTANE_BUILD_BENCHMARKS=OFF \
	  -DOCTANE_TEST_TIMEOUT_SCALE=4 \
	  "-DCMAKE_CXX_FLAGS_RELEASE=-O1 -DNDEBUG" "-DCMAKE_C_FLAGS_RELEASE=-O1 -DNDEBUG" $(CMAKE_ARGS) \
	  "-DCMAKE_CXX_FLAGS=$(SANITIZE_FLAGS)" "-DCMAKE_C_FLAGS=$(SANITIZE_FLAGS)"
	cmake --build $(SANITIZE_DIR) -j $(JOBS)
	$(SANITIZE_ENV) ctest --test-dir $(SANITIZE_DIR) --output-on-failure -j $(JOBS)

install: build
	cmake --install $(BUILD_DIR) $(if $(PREFIX),--prefix $(PREFIX),)

# libFuzzer runs of the fuzz targets in tests/fuzz (docs/reliability.md): clang with libFuzzer,
# AddressSanitizer and UndefinedBehaviorSanitizer over the harness's parsers and loaders, the rest
# linked from $(BUILD_DIR); each target runs FUZZ_RUNS executions from its seed corpus, in
# FUZZ_JOBS parallel processes.
FUZZ_RUNS    ?= 1000000
FUZZ_TARGETS ?= experiment_loader replay_reader sweep_expansion
FUZZ_JOBS    ?= 1
fuzz: build
	bash scripts/install-deps.sh scripts/debian-packages-fuzz.txt
	FUZZ_JOBS=$(FUZZ_JOBS) bash scripts/fuzz.sh $(BUILD_DIR) $(FUZZ_RUNS) $(FUZZ_TARGETS)

clean:
	rm -rf $(BUILD_DIR) $(BUILD_DIR)-native
