#!/usr/bin/env bash
# A build of octane without NLopt (-DOCTANE_WITH_NLOPT=OFF: as on a machine without
# libnlopt-cxx-dev) configures, builds octane::nlopt as its stub, and a program linked against it
# gets the "not available in this build" error (unavailable_check.cpp). Only the libraries the
# check needs are built (octane::core and octane::nlopt), in WORK_DIR.
# Usage: build_without_nlopt.sh SOURCE_DIR WORK_DIR CXX
set -euo pipefail
src=${1:?usage: build_without_nlopt.sh SOURCE_DIR WORK_DIR CXX}
work=${2:?usage: build_without_nlopt.sh SOURCE_DIR WORK_DIR CXX}
cxx=${3:?usage: build_without_nlopt.sh SOURCE_DIR WORK_DIR CXX}
mkdir -p "$work"
cmake -S "$src" -B "$work/build" -DCMAKE_BUILD_TYPE=Release -DOCTANE_WITH_NLOPT=OFF \
  -DOCTANE_BUILD_TESTS=OFF -DOCTANE_BUILD_BENCHMARKS=OFF -DOCTANE_BUILD_EXAMPLES=OFF \
  > "$work/configure.log" 2>&1 || { cat "$work/configure.log"; exit 1; }
grep -q "octane::nlopt: NLopt not used" "$work/configure.log" || {
  echo "build_without_nlopt: the configure step did not report the NLopt stub"
  cat "$work/configure.log"
  exit 1
}
cmake --build "$work/build" --target octane_nlopt octane_core -j 2 > "$work/build.log" 2>&1 ||
  { tail -50 "$work/build.log"; exit 1; }
nlopt_lib=$(find "$work/build/solvers/nlopt" -name 'liboctane_nlopt.a' | head -1)
core_lib=$(find "$work/build/core" -name 'liboctane_core.a' | head -1)
"$cxx" -std=c++20 -O1 -I "$src/core/include" -I "$src/solvers/nlopt/include" \
  -I /usr/include/eigen3 "$src/tests/solvers/nlopt/unavailable_check.cpp" \
  "$nlopt_lib" "$core_lib" -o "$work/unavailable_check"
"$work/unavailable_check"
