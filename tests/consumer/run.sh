#!/usr/bin/env bash
# The find_package(Poise) check: install Poise's development files into a fresh prefix, build this consumer
# project against them (nothing from the build tree), and compare its R(p, e) with the poise binary's.
#   run.sh <Poise build dir> <Poise source dir> <poise binary>
set -euo pipefail
build=$1 source=$2 poise=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cmake --install "$build" --prefix "$work/prefix" --component development >"$work/install.log"
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
cmake -S "$source/tests/consumer" -B "$work/build" "${generator[@]}" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_EXPORT_COMPILE_COMMANDS=ON >"$work/configure.log" || { cat "$work/configure.log"; exit 1; }
cmake --build "$work/build" >"$work/build.log" || { cat "$work/build.log"; exit 1; }
# Poise's own warning flags and sanitizers stay inside Poise
if grep -q -- "-Wextra\|-fsanitize" "$work/build/compile_commands.json"; then
  echo "Poise's build options leaked into the consumer:"; cat "$work/build/compile_commands.json"; exit 1
fi
got=$("$work/build/poise_consumer" "$source/scenes/table.json" 3 0 2.3 0 0 -1)
value=$("$poise" --no-gui robustness "$source/scenes/table.json" --point 3,0,2.3 --direction 0,0,-1 |
        python3 -c 'import json, sys; print("%.12g" % json.load(sys.stdin)["robustness"])')
version=$("$poise" --version | cut -d' ' -f2)
expected="poise $version: stable, top, R = $value N"
if [ "$got" != "$expected" ]; then
  echo "consumer: $got"; echo "expected: $expected"; exit 1
fi
echo "find_package(Poise): built against $work/prefix; $got"
