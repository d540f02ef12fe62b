#!/usr/bin/env bash
# Hardening checks, run by CI after the README's test command:
#   1. a clang build with AddressSanitizer + UndefinedBehaviorSanitizer and the libFuzzer targets
#      (./build-asan: GUI and benchmarks off), whose core, app and CLI test suites must pass;
#   2. every fuzz target for a fixed number of executions from seed corpora made of the repository's
#      own files, failing on any crash, leak, timeout or sanitizer report.
# usage: scripts/hardening.sh [--fuzz-only] [--runs-scale F] [--jobs N]
#   --fuzz-only      skip the sanitizer test suites (the build still happens)
#   --runs-scale F   multiply every target's execution count by F (default 1; CI uses 1; the scheduled long
#                    run, docs/deployment.md, uses 20)
#   --jobs N         run N fuzz targets at a time (default 1; each is one process on one core)
# A crash leaves its input in build-asan/fuzz-artifacts/ (rerun: build-asan/fuzz/<target> <file>).
set -euo pipefail
cd "$(dirname "$0")/.."
fuzz_only=0
scale=1
parallel=1
while (($#)); do
  case $1 in
    --fuzz-only) fuzz_only=1 ;;
    --runs-scale) scale=$2; shift ;;
    --jobs) parallel=$2; shift ;;
    *) echo "hardening: unknown argument '$1' (--fuzz-only, --runs-scale F, --jobs N)" >&2; exit 2 ;;
  esac
  shift
done

build=build-asan
mkdir -p "$build"
# the "asan" preset of CMakePresets.json: clang, -O1 with line tables (the usual sanitizer setting, and a
# quicker build than -O2 -g), the fuzz targets, no workbench
cmake --preset asan > "$build/configure.log" || { cat "$build/configure.log"; exit 1; }
labels="core|app|cli"
# only what runs here: the binary, the suites of those labels and the fuzz targets
mapfile -t suites < <(ctest --test-dir "$build" -N -L "$labels" | sed -n 's/^ *Test *#[0-9]*: *//p')
start=$SECONDS
targets=(fuzz_scene fuzz_cloud fuzz_mesh fuzz_dataset fuzz_model fuzz_serve fuzz_lines fuzz_placement)
cmake --build "$build" -j2 --target poise "${suites[@]}" "${targets[@]}"
echo "hardening: sanitizer build done in $((SECONDS - start)) s"

# every report is fatal; leaks in third-party libraries that Poise cannot fix are listed in fuzz/lsan.supp
export ASAN_OPTIONS=abort_on_error=0:halt_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=0
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export LSAN_OPTIONS=suppressions=$PWD/fuzz/lsan.supp:print_suppressions=0

if ((fuzz_only == 0)); then
  start=$SECONDS
  ctest --test-dir "$build" -L "$labels" -j2 --output-on-failure
  echo "hardening: sanitizer test suites passed in $((SECONDS - start)) s"
fi

work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
seeds=$work/seeds
mkdir -p "$seeds"/{scene,cloud,mesh,dataset,model,serve,lines,placement}
poise=$build/poise
# prefix writes file $2 to $3 with the selector byte $1 in front (the targets' first byte picks a format)
prefix() { { printf "\\x$1"; cat "$2"; } > "$3"; }

cp scenes/*.json scenes/objects/*.json "$seeds/scene/"
"$poise" --no-gui cloud scenes/table.json --points 64 --seed 0 --ascii --out "$work/c.ply" 2> /dev/null
"$poise" --no-gui cloud scenes/table.json --points 64 --seed 0 --out "$work/b.ply" 2> /dev/null
"$poise" --no-gui cloud scenes/cantilever.json --points 64 --seed 0 --ascii --out "$work/c.pcd" 2> /dev/null
"$poise" --no-gui cloud scenes/cantilever.json --points 64 --seed 0 --out "$work/b.pcd" 2> /dev/null
for f in c.ply b.ply; do prefix 00 "$work/$f" "$seeds/cloud/$f"; done
for f in c.pcd b.pcd; do prefix 01 "$work/$f" "$seeds/cloud/$f"; done
for f in fuzz/corpus/mesh/* scenes/meshes/*; do
  case ${f##*.} in obj) b=00 ;; stl) b=01 ;; ply) b=02 ;; gltf) b=03 ;; glb) b=04 ;; off) b=05 ;; *) continue ;; esac
  prefix "$b" "$f" "$seeds/mesh/$(basename "$f")"
done
# a two-scene dataset of one placement each: the target replaces one of its files per input
"$poise" --no-gui dataset --scenes scenes/table.json,scenes/balance.json --object scenes/objects/cube.json \
  --per-scene 1 --seed 0 --out "$work/dataset" > /dev/null 2>&1
export POISE_FUZZ_DATASET=$work/dataset
prefix 00 "$work/dataset/manifest.json" "$seeds/dataset/manifest"
prefix 01 "$work/dataset/config.json" "$seeds/dataset/config"
for u in "$work"/dataset/units/*.jsonl; do prefix 02 "$u" "$seeds/dataset/$(basename "$u")"; done
# serve: request lines over the target's scratch folder (table.json, cube.json, bracket.json, bad.json)
cat > "$seeds/serve/requests" <<'REQUESTS'
{"id":1,"command":"ping"}
{"id":2,"command":"validate","scene":"table.json","object":"cube.json","pose":[0,0,2.93,0,0,0,1]}
{"id":3,"command":"robustness","scene":"table.json","point":[0,0,2.3],"direction":[0,0,-1]}
{"id":4,"command":"validate","scene":"table.json","object":"bracket.json","pose":{"position":[0,0,3],"quaternion":[0,0,0,1]},"robustness_points":16,"seed":3}
{"id":5,"command":"robustness","scene":"bad.json","point":[0,0,2.3],"direction":[0,0,-1]}
REQUESTS
printf '%s\n' '{"id":"p","command":"plan","scene":"table.json","object":"cube.json","seed":2}' > "$seeds/serve/plan"
printf '%s\n' '{"command":"validate","scene":"missing.json","object":"cube.json","pose":[0,0,1,0,0,0,1]}' '[1,2' > "$seeds/serve/errors"
# --poses and --queries lines (first byte 00 / 01)
{ printf '\x00'; printf '%s\n' '[0,0,2.93,0,0,0,1]' '{"position":[1,0,3],"quaternion":[0,0,0.7071,0.7071]}' \
    '{"pose":{"position":[0,0,1],"rpy_deg":[0,0,90]}}' '[0,0,1,0,0,0,0]'; } > "$seeds/lines/poses"
{ printf '\x01'; printf '%s\n' '[0,0,2.3,0,0,-1]' '{"point":[0.5,0,2.3],"direction":[1,0,0]}' '[0,0,0,0,0,0]'; } > "$seeds/lines/queries"
# --placement files: a pose, plan's output, a sample output's shape (first byte: the candidate, 00 = best)
"$poise" --no-gui plan scenes/table.json --object scenes/objects/cube.json --seed 1 --scene-points 128 \
  --object-points 128 --out "$work/plan.json" > /dev/null 2>&1
prefix 00 "$work/plan.json" "$seeds/placement/plan"
printf '\x02{"candidates":[{"pose":{"position":[0,0,2.93],"quaternion":[0,0,0,1]}},{"pose":[1,0,2.93,0,0,0,1]}],"best":1}' \
  > "$seeds/placement/sample"
printf '\x00{"position":[0,0,2.93],"quaternion":[0,0,0,1]}' > "$seeds/placement/pose"
prefix 00 models/all.pt "$seeds/model/model"
prefix 01 models/all.pt "$seeds/model/as-checkpoint"

artifacts=$build/fuzz-artifacts
mkdir -p "$artifacts"
# name, executions, longest input (bytes); its summary line goes to $work/summary-<name>
fuzz() {
  local name=$1 runs=$(($2 * scale)) max_len=$3
  local found=$work/found-$name
  mkdir -p "$found"
  local log=$build/fuzz-$name.log
  local start=$SECONDS
  # new inputs go to a scratch folder (the first), the seeds are read only
  if ! "$build/fuzz/$name" -runs="$runs" -seed=1 -max_len="$max_len" -timeout=20 -rss_limit_mb=2560 \
      -malloc_limit_mb=2048 -artifact_prefix="$artifacts/$name-" -print_final_stats=1 \
      "$found" "$seeds/${name#fuzz_}" > "$log" 2>&1; then
    tail -60 "$log"
    echo "hardening: $name FAILED (input in $artifacts/, log $log)" >&2
    return 1
  fi
  local executed
  executed=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  echo "$name: ${executed:-?} executions in $((SECONDS - start)) s, no crash, leak or sanitizer report" > "$work/summary-$name"
}
failed=0
# one target, or with --jobs N in the background once fewer than N run
launch() {
  if ((parallel <= 1)); then
    fuzz "$@" || exit 1
    return
  fi
  while (($(jobs -rp | wc -l) >= parallel)); do wait -n || failed=1; done
  fuzz "$@" &
}
launch fuzz_scene 100000 65536
launch fuzz_cloud 20000 65536
launch fuzz_mesh 10000 65536
launch fuzz_dataset 3000 65536
launch fuzz_model 600 7000000
launch fuzz_serve 10000 16384
launch fuzz_lines 100000 16384
launch fuzz_placement 100000 16384
while (($(jobs -rp | wc -l) > 0)); do wait -n || failed=1; done
((failed == 0)) || exit 1
for t in "${targets[@]}"; do printf 'hardening: %s\n' "$(cat "$work/summary-$t")"; done
