#!/usr/bin/env bash
# The code base's habits, checked: every C++ file formatted as .clang-format says (clang-format in check
# mode), and the core's sources clean under .clang-tidy's checks (with build/'s compile_commands.json).
#   usage: scripts/lint.sh [--fix] [--format-only] [--build DIR]
#   --fix          reformat the files in place instead of checking them (clang-tidy is not run)
#   --format-only  the format check alone (seconds; no build needed)
# Exit 1 with the files and findings named when anything is off.
set -euo pipefail
cd "$(dirname "$0")/.."
fix=0 formatOnly=0 build=build
while (($#)); do
  case $1 in
    --fix) fix=1 ;;
    --format-only) formatOnly=1 ;;
    --build) build=$2; shift ;;
    *) echo "lint: unknown argument '$1' (--fix, --format-only, --build DIR)" >&2; exit 2 ;;
  esac
  shift
done
# every tracked C++ file but the test data (files the tests read as they are)
mapfile -t files < <(git ls-files '*.cpp' '*.h' | grep -v '^tests/data/')
if ((fix)); then
  clang-format -i "${files[@]}"
  echo "lint: formatted ${#files[@]} files"
  exit 0
fi
unformatted=()
for f in "${files[@]}"; do
  clang-format --dry-run --Werror "$f" > /dev/null 2>&1 || unformatted+=("$f")
done
if ((${#unformatted[@]})); then
  echo "lint: ${#unformatted[@]} files are not formatted as .clang-format says (scripts/lint.sh --fix):" >&2
  printf '  %s\n' "${unformatted[@]}" >&2
  clang-format --dry-run "${unformatted[0]}" 2>&1 | head -20 >&2
  exit 1
fi
echo "lint: ${#files[@]} files formatted"
((formatOnly)) && exit 0
[ -f "$build/compile_commands.json" ] || { echo "lint: $build/compile_commands.json is missing (build first)" >&2; exit 1; }
mapfile -t sources < <(git ls-files 'core/src/*.cpp' 'core/sim/src/*.cpp')
start=$SECONDS
if ! printf '%s\n' "${sources[@]}" | xargs -P 2 -n 4 clang-tidy -p "$build" --quiet > "$build/clang-tidy.log" 2>&1; then
  grep -E "(warning|error):" "$build/clang-tidy.log" | sort -u >&2 || cat "$build/clang-tidy.log" >&2
  echo "lint: clang-tidy found the above in the core's sources (.clang-tidy)" >&2
  exit 1
fi
echo "lint: clang-tidy clean over ${#sources[@]} core sources in $((SECONDS - start)) s"
