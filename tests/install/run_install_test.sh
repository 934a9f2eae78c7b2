#!/usr/bin/env bash
# Installs the octane build tree into a scratch prefix, then configures, builds and runs
# examples/external_driver against the installed package with find_package(octane).
set -euo pipefail
build_dir="$1"
source_dir="$2"
cxx_flags="${3:-}"  # the build tree's CMAKE_CXX_FLAGS (e.g. -fsanitize=... in a sanitizer build)
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
cmake --install "$build_dir" --prefix "$scratch/prefix" >/dev/null
cmake -S "$source_dir/examples/external_driver" -B "$scratch/driver" \
  -DCMAKE_PREFIX_PATH="$scratch/prefix" -DCMAKE_BUILD_TYPE=Release \
  "-DCMAKE_CXX_FLAGS=$cxx_flags" >/dev/null
cmake --build "$scratch/driver" -j 2 >/dev/null
"$scratch/driver/external_driver"
