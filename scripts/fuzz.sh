#!/bin/bash
# libFuzzer runs of the fuzz targets in tests/fuzz (`make fuzz`; docs/reliability.md).
#
#   scripts/fuzz.sh BUILD_DIR RUNS TARGET...
#
# Builds tests/fuzz/fuzz_<target>.cpp with clang and libFuzzer, AddressSanitizer (with leak
# detection) and UndefinedBehaviorSanitizer. The code under test, the parsers and loaders of the
# experiments layer (experiments/{harness,records,builtin,batch}/src: experiment files, dumps,
# sweeps, --set), is compiled into the fuzz binary with the same instrumentation
# (coverage-guided); the rest of the library (models, solvers, formulations, the rover) is
# linked from BUILD_DIR's normal build, as `make build` made it. Then runs each target for RUNS
# executions (FUZZ_JOBS processes in parallel, RUNS / FUZZ_JOBS each) from its seed corpus
# tests/fuzz/corpus/<target> (new inputs are kept in
# BUILD_DIR/fuzz/corpus/<target>); a crash, leak, timeout or uncaught exception stops with the
# reproducer in BUILD_DIR/fuzz/ and a non-zero exit code.
set -euo pipefail
build=$(realpath "$1")
runs=$2
shift 2
root=$(cd "$(dirname "$0")/.." && pwd)
cxx=${FUZZ_CXX:-clang++-14}
flags=${FUZZ_FLAGS:-"-fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -g -O1"}
out=$build/fuzz
mkdir -p "$out"

# The include roots of the corpus driver's build (every library it links) and the harness's
# generated build_info_config.hpp.
lib_flags=$build/tests/fuzz/CMakeFiles/fuzz_experiment_loader_corpus.dir/flags.make
link_line=$build/tests/fuzz/CMakeFiles/fuzz_experiment_loader_corpus.dir/link.txt
for f in "$lib_flags" "$link_line"; do
  [ -f "$f" ] || { echo "fuzz.sh: $f is missing (build $build first: make build)" >&2; exit 1; }
done
includes="$(sed -n 's/^CXX_INCLUDES = //p' "$lib_flags") -I$build/experiments/harness/generated"
# The libraries of the normal build, as its own corpus driver links them (paths relative to
# BUILD_DIR/tests/fuzz).
libs=$(sed -e 's/.* -o fuzz_experiment_loader_corpus //' "$link_line")

for target in "$@"; do
  echo "== fuzz_$target: building"
  (cd "$build/tests/fuzz" &&
    # shellcheck disable=SC2086
    $cxx -std=c++20 $flags $includes -o "$out/fuzz_$target" \
      "$root/tests/fuzz/fuzz_$target.cpp" "$root"/experiments/{harness,records,builtin,batch}/src/*.cpp \
      $libs)
  mkdir -p "$out/corpus/$target"
  # Inputs up to 8 KiB for the loader (its seeds are at most 3.3 KiB; TOML parsing is linear in
  # the size), 64 KiB for the dump reader (a dump of a long horizon is larger).
  default_len=65536
  [ "$target" = experiment_loader ] && default_len=8192
  max_len=${FUZZ_MAX_LEN:-$default_len}
  # FUZZ_JOBS > 1: that many processes on the shared corpus folder, RUNS / FUZZ_JOBS each.
  jobs=${FUZZ_JOBS:-1}
  per_job=$(( runs / jobs ))
  echo "== fuzz_$target: $runs runs ($jobs x $per_job), inputs up to $max_len bytes"
  pids=()
  for j in $(seq 1 "$jobs"); do
    (cd "$out" && "./fuzz_$target" -runs="$per_job" -timeout=10 -rss_limit_mb=2048 \
        -max_len="$max_len" -print_final_stats=1 "corpus/$target" \
        "$root/tests/fuzz/corpus/$target") > "$out/fuzz_${target}_$j.log" 2>&1 &
    pids+=($!)
  done
  status=0
  for j in $(seq 1 "$jobs"); do
    if ! wait "${pids[$((j - 1))]}"; then status=1; fi
    echo "-- job $j:"; grep -E "^(Done|stat::|==[0-9]+==ERROR|SUMMARY)" "$out/fuzz_${target}_$j.log" || true
  done
  [ "$status" -eq 0 ] || { echo "fuzz.sh: fuzz_$target failed (logs: $out/fuzz_${target}_*.log)" >&2; exit 1; }
done
