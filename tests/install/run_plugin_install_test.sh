#!/usr/bin/env bash
# Installs the octane build tree into a scratch prefix, builds examples/plugin_quadrotor against
# the installed package (find_package(octane) + octane_add_plugin) and uses it with the installed
# `octane`: the experiment (every controller in the table), its sweep on 2 workers, the sweep
# again (it resumes: nothing runs), and the sweep after a rebuild of the plug-in with another
# default mass (new point ids: the old folder refuses them, a new one runs every point);
# metadata.json and sweep.json carry the plug-in's SHA-256.
set -euo pipefail
build_dir="$1"
source_dir="$2"
cxx_flags="${3:-}"  # the build tree's CMAKE_CXX_FLAGS (e.g. -fsanitize=... in a sanitizer build)
scratch="$(mktemp -d)"
trap 'rm -rf "$scratch"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

cmake --install "$build_dir" --prefix "$scratch/prefix" >/dev/null
octane="$scratch/prefix/bin/octane"
# The example as a user has it: its folder, the plug-in built into build-quadrotor/ beside the
# experiment files (which name it relative to their folder).
cp -r "$source_dir/examples/plugin_quadrotor" "$scratch/quadrotor"
example="$scratch/quadrotor"
build_plugin() {
  cmake -S "$example" -B "$example/build-quadrotor" -DCMAKE_PREFIX_PATH="$scratch/prefix" \
    -DCMAKE_BUILD_TYPE=Release "-DCMAKE_CXX_FLAGS=$cxx_flags" "$@" >/dev/null
  cmake --build "$example/build-quadrotor" -j 2 >/dev/null
}
build_plugin
plugin="$example/build-quadrotor/libquadrotor.so"
[ -f "$plugin" ] || fail "no $plugin"
sha() { sha256sum "$1" | cut -d' ' -f1; }

"$octane" types --plugin "$plugin" > "$scratch/types.txt"
grep -q "planar_quadrotor   (from plug-in $plugin)" "$scratch/types.txt" \
  || fail "octane types does not list the plug-in's model: $(cat "$scratch/types.txt")"

cd "$scratch"
"$octane" run "$example/quadrotor.toml" --quiet --output "$scratch/results" > "$scratch/run.txt"
for controller in "LQR" "qLPV-NMPC" "qLPV-NMPC-RTI" "DMS-Ipopt" "PD"; do
  grep -q "^| $controller " "$scratch/run.txt" || fail "no row $controller in: $(cat "$scratch/run.txt")"
done
grep -q "tilt" "$scratch/run.txt" || fail "no tilt_peak column: $(cat "$scratch/run.txt")"
metadata="$scratch/results/quadrotor_compare/LQR/metadata.json"
grep -q "\"sha256\": \"$(sha "$plugin")\"" "$metadata" \
  || fail "$metadata does not record the plug-in's SHA-256"

sweep_dir="$scratch/sweep"
sweep() { "$octane" sweep "$example/quadrotor_sweep.toml" --jobs 2 --quiet --output "$sweep_dir"; }
sweep > "$scratch/sweep1.txt"
grep -q "sweep: 4 points, 4 complete, 0 failed, 0 pending; 4 ran here" "$scratch/sweep1.txt" \
  || fail "first sweep: $(cat "$scratch/sweep1.txt")"
grep -q "\"sha256\": \"$(sha "$plugin")\"" "$sweep_dir/sweep.json" \
  || fail "sweep.json does not record the plug-in's SHA-256"
ids() { grep -o '"id": "[0-9a-f]*"' "$sweep_dir/sweep.json" | sort -u; }
first_ids="$(ids)"
sweep > "$scratch/sweep2.txt"
grep -q "sweep: 4 points, 4 complete, 0 failed, 0 pending (" "$scratch/sweep2.txt" \
  || fail "the unchanged sweep did not resume: $(cat "$scratch/sweep2.txt")"

old_sha="$(sha "$plugin")"
build_plugin -DQUADROTOR_MASS=0.6
[ "$(sha "$plugin")" != "$old_sha" ] || fail "the rebuilt plug-in has the same SHA-256"
# Its points are new: the old folder does not hold them (refused), a new one runs them all.
if sweep > "$scratch/sweep3.txt" 2>&1; then fail "the old folder took the rebuilt plug-in's points"; fi
grep -q "holds a different sweep" "$scratch/sweep3.txt" || fail "$(cat "$scratch/sweep3.txt")"
sweep_dir="$scratch/sweep_rebuilt"
sweep > "$scratch/sweep4.txt"
grep -q "sweep: 4 points, 4 complete, 0 failed, 0 pending; 4 ran here" "$scratch/sweep4.txt" \
  || fail "the sweep after a rebuild: $(cat "$scratch/sweep4.txt")"
[ -z "$(comm -12 <(echo "$first_ids") <(ids))" ] || fail "a rebuilt plug-in kept point ids"
grep -q "\"sha256\": \"$(sha "$plugin")\"" "$sweep_dir/sweep.json" \
  || fail "sweep.json does not record the rebuilt plug-in's SHA-256"
grep -q "\"sha256\": \"$(sha "$plugin")\"" "$sweep_dir"/points/*/quadrotor_sweep/NMPC/metadata.json \
  || fail "the points' metadata.json do not record the rebuilt plug-in's SHA-256"
echo "plug-in install test: ok"
