#!/usr/bin/env bash
# Runs a fixed set of CLI commands with one poise binary and keeps every output (stdout, stderr, files), with
# timings masked, so that two revisions can be compared byte for byte:
#   scripts/equivalence.sh OLD/poise /tmp/old && scripts/equivalence.sh build/poise /tmp/new && diff -r /tmp/old /tmp/new
# Run from the source tree (shipped scenes, objects and models by short name). Takes a few minutes.
set -u
bin=$(realpath "$1")
out=$2
rm -rf "$out" && mkdir -p "$out"
export POISE_DATA_DIR=$(pwd)
n=0
run() {  # run NAME ARGS...: the command's stdout, stderr (timings masked) and exit code under NAME
  local name=$1; shift
  (cd "$out" && "$bin" --no-gui "$@" >"$name.out" 2>"$name.err"; echo "rc $?" >"$name.rc")
  sed -E -i 's/[0-9]+(\.[0-9]+)? ?(ms|s|seconds|min)\b/<time>/g; s/"(time|[a-z_]*time_s|[a-z_]*_ms|[a-z_]*seconds|elapsed[a-z_]*)": [0-9.e+-]+/"\1": <time>/g' \
    "$out/$name.out" "$out/$name.err"
  n=$((n + 1))
}
run scene-info scene info table
run scene-validate scene validate table shelf balance cantilever bracket_stand
run stability-table stability table
run stability-bracket stability bracket_stand
run robustness-point robustness table --point 0,0,2.3 --direction 0,0,-1
run robustness-field robustness table --points 256 --out field.ply --ascii
run robustness-field-decoupled robustness shelf --points 128 --engine decoupled --check lp --out field-decoupled.ply --ascii
run robustness-field-tilt robustness balance --points 128 --tilt 20 --seed 2 --out field-tilt.ply --ascii
run cloud cloud table --points 128 --ascii --out cloud.ply
run validate validate table --pose 1,0,2.93,0,0,0,1 --robustness-points 256
run plan plan table --seed 1 --scene-points 256 --object-points 256 --out plan.json
run plan-shelf plan shelf --seed 2 --count 2 --scene-points 256 --object-points 256 --out plan-shelf.jsonl
run dataset dataset --scenes table,balance --per-scene 4 --unit-size 2 --scene-points 256 --object-points 256 --threads 1 --out dataset
# training (min-SNR weighting, a batch that does not divide the data) and sampling the model it made
run train train --data dataset --epochs 3 --batch 3 --min-snr-gamma 5 --network-points 64 --threads 1 --out m.pt
run sample-trained sample balance --model m.pt --count 4 --seed 3 --steps 10 --scene-points 256 --object-points 256 --out sample-trained.json
run sample sample table --model all --count 8 --seed 0 --scene-points 256 --object-points 256 --out sample.json
run sample-estimate sample table --model all --count 4 --seed 5 --preset paper --steps 12 --set eta=0 --set guide_on=estimate --set guidance_iterations=2 --set contact_step=0.5 --scene-points 256 --object-points 256 --trace trace.json --out sample-estimate.json
run sample-terms sample balance --model all --count 4 --seed 6 --steps 12 --preset paper --guidance 0.5 --guidance-every 1 --set penetration_weight=2 --set lateral_weight=1 --scene-points 256 --object-points 256 --trace trace-terms.json --out sample-terms.json
run sample-full-sum sample cantilever --model all --count 3 --seed 8 --steps 8 --preset paper --guidance 0.3 --set full_sum=true --set lateral_weight=1 --scene-points 128 --object-points 128 --trace trace-full.json --out sample-full.json
run sample-settle sample shelf --model all --count 4 --seed 1 --settle --scene-points 256 --object-points 256 --out sample-settle.json
run evaluate evaluate table --model table-out --variations 2 --count 3 --steps 20 --settle --out evaluate.json
run simulate simulate table --seconds 0.5 --out simulate.json
run simulate-moving simulate table --object cube --placement 1.45,0,2.93,0,0,0,1 --seconds 0.5 --out simulate-moving.json
run compare-simulator compare-simulator table balance --placements 6 --seed 4 --out compare-simulator.json
run export-mjcf export shelf --object cube --placement 0,0,3.5,0,0,0,1 --format mjcf --out shelf.xml
run export-urdf export table --format urdf --out table.urdf
run scene-vary scene vary balance --seed 7 --out balance-7.json
run model-info model info all
run manual manual
run completion completion bash
# a scene that does not stand: the table's top lifted 1 m off its legs
python3 -c "
import json, sys
d = json.load(open('scenes/table.json'))
for b in d['bodies']:
    if b['name'] == 'top': b['pose']['position'][2] += 1.0
json.dump(d, open(sys.argv[1], 'w'), indent=1)" "$out/floating.json"
run robustness-unstable robustness floating.json --points 64 --out never.ply
run plan-unstable plan floating.json --out never.json
run reproduce reproduce --scenes table --variations 1 --count 2 --steps 10 --timing-repetitions 1 --no-charts --out reproduce
run compare-engines compare-engines table --points 64 --runs 1 --out compare.md
# timings and the revision inside JSON/JSONL files and outputs: masked by key, whatever the nesting
python3 - "$out" <<'PY'
import json, pathlib, re, sys
timed = re.compile(r'(^|_)(s|ms|seconds|time|time_s|time_ms)$|^(git_revision|revision|generated|created|host|last_run_s|table_4)$')
def mask(v):
    if isinstance(v, dict):
        return {k: ("<masked>" if timed.search(k) else mask(x)) for k, x in v.items()}
    if isinstance(v, list):
        return [mask(x) for x in v]
    return v
for f in pathlib.Path(sys.argv[1]).rglob('*'):
    if not f.is_file() or f.suffix not in ('.json', '.jsonl', '.out'):
        continue
    text = f.read_text(errors='replace')
    try:
        f.write_text(json.dumps(mask(json.loads(text)), indent=1) + "\n")
        continue
    except ValueError:
        pass
    lines = []
    for line in text.splitlines():
        try:
            lines.append(json.dumps(mask(json.loads(line))))
        except ValueError:
            lines.append(line)
    f.write_text("\n".join(lines) + "\n")
for f in pathlib.Path(sys.argv[1]).rglob('*.log.csv'):  # training logs: the last column is seconds
    f.write_text("\n".join(",".join(l.split(",")[:-1]) for l in f.read_text().splitlines()) + "\n")
for f in [*pathlib.Path(sys.argv[1]).rglob('*.pt'), *pathlib.Path(sys.argv[1]).rglob('*.ckpt')]:  # model files hold the revision and timings: compared via samples
    f.unlink()
for f in pathlib.Path(sys.argv[1]).rglob('*.md'):  # compare-engines: speed-up ratios are timings too
    text = re.sub(r'[0-9.]+×', '<ratio>', f.read_text())
    # the reproduction report's Table IV and its time breakdown are timings in seconds
    text = re.sub(r'(## Table IV[^\n]*\n)(.*?)(\n## )', lambda m: m.group(1) + '<timings>' + m.group(3), text, flags=re.S)
    text = re.sub(r'[0-9.]+ ?(ms|µs|s)\b', '<time>', text)
    text = re.sub(r'[0-9]{4}-[0-9]{2}-[0-9]{2} [0-9]{2}:[0-9]{2} UTC', '<date>', text)
    f.write_text(re.sub(r'\b[0-9a-f]{12}(-dirty)?\b', '<revision>', text))
PY
echo "$n commands; outputs in $out"
