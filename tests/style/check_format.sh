#!/usr/bin/env bash
# Every C++ source of the tree is formatted as .clang-format says (clang-format 14, Debian 12's).
# Prints the files that are not, with the command that formats them, and exits 1; exits 77
# (skipped) when clang-format is not installed.
# Usage: check_format.sh SOURCE_DIR
set -euo pipefail
root=${1:?usage: check_format.sh SOURCE_DIR}
cd "$root"
command -v clang-format > /dev/null || { echo "check_format: clang-format not found"; exit 77; }
mapfile -t files < <(find core models solvers formulations experiments benchmarks tests examples \
  -type f \( -name '*.cpp' -o -name '*.hpp' -o -name '*.h' \) -not -path 'tests/fuzz/corpus/*' | sort)
bad=()
for f in "${files[@]}"; do
  clang-format --style=file --dry-run --Werror "$f" > /dev/null 2>&1 || bad+=("$f")
done
echo "check_format: ${#files[@]} files, ${#bad[@]} not formatted"
if ((${#bad[@]} > 0)); then
  printf '  %s\n' "${bad[@]}"
  echo "format them with: clang-format -i --style=file FILE..."
  exit 1
fi
