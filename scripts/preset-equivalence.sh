#!/usr/bin/env bash
# The presets against the flags they replaced: every shipped model samples on every shipped scene with the
# binary of a revision before SamplerConfig (its default, the paper's method, and its --sampler-steps) and
# with this one (--preset paper, and the default poise preset); the candidates (poses and validity) must be
# identical. usage (from the source tree):
#   scripts/preset-equivalence.sh OLD/poise build/poise [COUNT]
# Prints one line per model and scene and exits 1 if any pair differs.
set -u
old=$(realpath "$1")
new=$(realpath "$2")
count=${3:-6}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
POISE_DATA_DIR=$(pwd)
export POISE_DATA_DIR
failed=0
compare() {  # compare A.json B.json LABEL
  python3 - "$1" "$2" "$3" <<'PY' || failed=1
import json, sys
a, b, label = json.load(open(sys.argv[1])), json.load(open(sys.argv[2])), sys.argv[3]
same = a["candidates"] == b["candidates"]
print(f"{label}: {'identical' if same else 'DIFFERENT'} ({b['valid_count']} of {len(b['candidates'])} valid)")
sys.exit(0 if same else 1)
PY
}
for model in models/*.pt; do
  name=$(basename "$model" .pt)
  object=$("$new" --no-gui model info "$model" | python3 -c 'import json,sys; print(json.load(sys.stdin)["metadata"].get("object", "cube"))')
  for scene in table shelf balance cantilever; do
    common=("$scene" --model "$model" --object "$object" --count "$count" --seed 1 --scene-points 512 --object-points 512)
    # exit 1 (no valid candidate) still writes the candidates on stdout: compare those
    "$old" --no-gui sample "${common[@]}" --out "$work/o.json" > "$work/old-paper.json" 2> /dev/null
    "$new" --no-gui sample "${common[@]}" --preset paper --out "$work/n.json" > "$work/new-paper.json" 2> /dev/null
    compare "$work/old-paper.json" "$work/new-paper.json" "$name on $scene: old default = --preset paper"
    "$old" --no-gui sample "${common[@]}" --sampler-steps --out "$work/o.json" > "$work/old-poise.json" 2> /dev/null
    "$new" --no-gui sample "${common[@]}" --out "$work/n.json" > "$work/new-poise.json" 2> /dev/null
    compare "$work/old-poise.json" "$work/new-poise.json" "$name on $scene: old --sampler-steps = default (poise)"
  done
done
exit $failed
