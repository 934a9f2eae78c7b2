# Two commands do all the set-up on a fresh Debian 12 machine:
#   make paper   install what is missing, build, run the main comparison, write results/
#   make test    install what is missing, build, run the whole test suite (ctest)
# Everything else is plain CMake; this file only strings the steps together.

BUILD_DIR  ?= build
BUILD_TYPE ?= Release
JOBS       ?= $(shell nproc)
CMAKE_ARGS ?=
RESULTS    ?= results
PAPER_CONFIG ?= experiments/configs/cartpole_lqr.toml

.PHONY: all deps configure build test paper install clean

all: build

deps:
	bash scripts/install-deps.sh

configure: deps
	cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) $(CMAKE_ARGS)

build: configure
	cmake --build $(BUILD_DIR) -j $(JOBS)

test: build
	ctest --test-dir $(BUILD_DIR) --output-on-failure -j $(JOBS)

paper: build
	$(BUILD_DIR)/experiments/cli/octane run $(PAPER_CONFIG) --output $(RESULTS)

install: build
	cmake --install $(BUILD_DIR) $(if $(PREFIX),--prefix $(PREFIX),)

clean:
	rm -rf $(BUILD_DIR)
