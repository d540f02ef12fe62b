#!/usr/bin/env python3
"""One row of a guidance experiment: every leave-one-out model on its unseen scene, 10 variations x 10.

usage: scripts/guidance_sweep.py LABEL [evaluate options ...]
  e.g. scripts/guidance_sweep.py "gamma 1" --guidance 1
The models come from models/ or from the folder in the environment variable POISE_MODELS.

Runs `poise --no-gui evaluate <scene> --model models/<scene>-out.pt --settle --seed 2025` (the
reproduction report's variations) for the four scenes with the given options and prints one Markdown row:
as-sampled valid / penetration-free with guidance (and without), settled valid (per scene with guidance), and the mean over the
scenes of the median minimum robustness after placing (settled), guided / guidance-free.
"""
import json
import os
import subprocess
import sys
import tempfile

SCENES = ["cantilever", "table", "shelf", "balance"]


def main(label, extra):
    root = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
    poise = os.path.join(root, "build", "poise")
    models = os.environ.get("POISE_MODELS", os.path.join(root, "models"))
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for s in SCENES:
            out = os.path.join(tmp, s + ".json")
            subprocess.run([poise, "--no-gui", "evaluate", f"scenes/{s}.json", "--object", "scenes/objects/cube.json",
                            "--model", os.path.join(models, f"{s}-out.pt"), "--settle", "--seed", "2025", "--out", out] + extra,
                           cwd=root, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            with open(out) as f:
                rows.append(json.load(f))
    def total(setting, key, settled=False):
        return sum((r[setting]["settled"] if settled else r[setting])[key] for r in rows)
    def mean_robustness(setting):
        v = [r[setting]["settled"]["median_min_robustness_N"] for r in rows]
        v = [x for x in v if isinstance(x, (int, float))]
        return sum(v) / len(v) if v else float("nan")
    n = total("with_guidance", "candidates")
    g, u = "with_guidance", "without_guidance"
    per_scene_robustness = " / ".join(
        f"{r[g]['settled']['median_min_robustness_N']:.2f}:{r[u]['settled']['median_min_robustness_N']:.2f}" for r in rows)
    per_scene = " / ".join(str(r[g]["valid"]) for r in rows)
    per_scene_settled = " / ".join(str(r[g]["settled"]["valid"]) for r in rows)
    print(f"| {label} | {100 * total(g, 'valid') / n:.1f} ({per_scene}) | {100 * total(g, 'penetration_free') / n:.1f} | "
          f"{100 * total(u, 'valid') / n:.1f} | {100 * total(g, 'valid', True) / n:.1f} ({per_scene_settled}) | "
          f"{100 * total(u, 'valid', True) / n:.1f} | "
          f"{mean_robustness(g):.2f} / {mean_robustness(u):.2f} ({per_scene_robustness}) |")


if __name__ == "__main__":
    if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        sys.exit(0 if len(sys.argv) >= 2 else 2)
    main(sys.argv[1], sys.argv[2:])
