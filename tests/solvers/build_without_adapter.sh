#!/usr/bin/env bash
# A build of octane with one optional adapter switched off (-DOCTANE_WITH_<NAME>=OFF: as on a
# machine without its Debian package) configures, reports the adapter as a stub, builds it, and a
# program linked against the stub (tests/solvers/<adapter>/unavailable_check.cpp) gets the "not
# available in this build" error. Only the check program and the octane libraries it links are
# built, in WORK_DIR, through the small project in without_adapter/.
# Usage: build_without_adapter.sh ADAPTER SOURCE_DIR WORK_DIR [CMAKE_ARGS...]
#   ADAPTER: nlopt, sparse or sundials (the folder under solvers/); CMAKE_ARGS are passed to the
#   configure step (e.g. -DCMAKE_CXX_COMPILER=..., -DCMAKE_CXX_COMPILER_LAUNCHER=ccache).
set -euo pipefail
usage="usage: build_without_adapter.sh ADAPTER SOURCE_DIR WORK_DIR [CMAKE_ARGS...]"
adapter=${1:?$usage}
src=${2:?$usage}
work=${3:?$usage}
shift 3
case "$adapter" in
  nlopt) option=OCTANE_WITH_NLOPT ;;
  sparse) option=OCTANE_WITH_SUITESPARSE ;;
  sundials) option=OCTANE_WITH_SUNDIALS ;;
  *) echo "build_without_adapter: unknown adapter '$adapter' (nlopt, sparse, sundials)"; exit 2 ;;
esac
mkdir -p "$work"
cmake -S "$src/tests/solvers/without_adapter" -B "$work/build" -DOCTANE_SOURCE_DIR="$src" \
  -DOCTANE_ADAPTER="$adapter" -D"$option"=OFF -DCMAKE_BUILD_TYPE=Release \
  -DOCTANE_BUILD_TESTS=OFF -DOCTANE_BUILD_BENCHMARKS=OFF -DOCTANE_BUILD_EXAMPLES=OFF "$@" \
  > "$work/configure.log" 2>&1 || { cat "$work/configure.log"; exit 1; }
grep -q "octane::$adapter: .* not used (${option}=OFF.*the adapter is a stub" "$work/configure.log" || {
  echo "build_without_adapter: the configure step did not report the $adapter stub"
  cat "$work/configure.log"
  exit 1
}
cmake --build "$work/build" --target unavailable_check -j 2 > "$work/build.log" 2>&1 ||
  { tail -50 "$work/build.log"; exit 1; }
"$work/build/unavailable_check"
