#!/usr/bin/env python3
"""Per denoising step, how far the guidance moves the candidates against the denoising update and the noise.

usage: scripts/guidance_diagnosis.py trace.json [trace.json ...]   (from `poise --no-gui sample ... --trace`)

Prints a Markdown table with one row per step (t descending): the median over every candidate of all the
traces of the denoising update's position move, the guidance step's position move γ|∇J| (guided steps),
their ratio, and the noise's standard deviation per coordinate (all in mm).
"""
import json
import statistics
import sys


def main(paths):
    rows = {}
    for path in paths:
        with open(path) as f:
            trace = json.load(f)
        if trace.get("format") != "poise-sampling-trace":
            sys.exit(f"{path}: not a poise-sampling-trace file")
        for step in trace["steps"]:
            if "denoise_move_m" not in step:
                sys.exit(f"{path}: written by a Poise without the per-step moves; sample it again with --trace")
            r = rows.setdefault(step["t"], {"guided": step["guided"], "denoise": [], "guidance": [], "ratio": [],
                                            "sigma": step["noise_sigma_m"]})
            for d, g in zip(step["denoise_move_m"], step["guidance_move_m"]):
                r["denoise"].append(d)
                if step["guided"]:
                    r["guidance"].append(g)
                    r["ratio"].append(g / d if d > 0 else float("inf"))
    print("| t | guided | denoising update (mm) | guidance step (mm) | guidance / update | noise σ (mm) |")
    print("|---|---|---|---|---|---|")
    med = lambda v: statistics.median(v) if v else float("nan")
    for t in sorted(rows, reverse=True):
        r = rows[t]
        guidance = f"{1000 * med(r['guidance']):.3g}" if r["guided"] else ""
        ratio = f"{med(r['ratio']):.3g}" if r["guided"] else ""
        print(f"| {t} | {'yes' if r['guided'] else ''} | {1000 * med(r['denoise']):.3g} | {guidance} | {ratio} | "
              f"{1000 * r['sigma']:.3g} |")

if __name__ == "__main__":
    if len(sys.argv) < 2 or sys.argv[1] in ("-h", "--help"):
        print(__doc__)
        sys.exit(0 if len(sys.argv) >= 2 else 2)
    main(sys.argv[1:])
