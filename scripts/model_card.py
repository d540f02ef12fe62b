#!/usr/bin/env python3
"""Writes models/NAME.md from the training log and the evaluation JSON (scripts/train_models.sh)."""
import csv, json, os, sys

base, data, excluded, unseen, epochs, wall = sys.argv[1:7]
robustness_cap = float(sys.argv[7]) if len(sys.argv) > 7 else 0.0
# how it was trained, for the card (train_models.sh: one thread beside a second training run)
conditions = sys.argv[8] if len(sys.argv) > 8 and sys.argv[8] else 'one CPU thread, beside a second training run'
# the loss weighting (beyond the paper): min-SNR gamma, 0 = the paper's plain x0 MSE
min_snr = float(sys.argv[9]) if len(sys.argv) > 9 else 0.0
# the object placed (scenes/objects/NAME.json) and the command that reproduces the model
obj = sys.argv[10] if len(sys.argv) > 10 and sys.argv[10] else 'cube'
reproduce = sys.argv[11] if len(sys.argv) > 11 and sys.argv[11] else '`scripts/train_models.sh` (trains all five and writes the cards)'

log = list(csv.DictReader(open(base + '.log.csv')))
ev = json.load(open(base + '.evaluation.json'))
manifest = json.load(open(os.path.join(data, 'manifest.json')))
scenes = [s['name'] for s in manifest['scenes'] if s['name'] != excluded]
count = sum(s['placements'] for s in manifest['scenes'] if s['name'] != excluded)


def pct(x):
    return 'n/a' if x is None else '%.0f %%' % (100 * x)


def newtons(x):
    return 'n/a' if x is None else (x if isinstance(x, str) else '%.2f' % x)


def row(name, s):
    return '| %s | %d / %d (%s) | %d | %s | %s | %s | %.0f ms |' % (
        name, s['valid'], s['candidates'], pct(s['validity_rate']), s['penetration_free'],
        pct(s['valid_over_penetration_free']), newtons(s['median_min_robustness_N']),
        newtons(s['median_median_robustness_N']), 1000 * s['median_batch_s'])


name = os.path.basename(base)
known = 'a known scene' if excluded == 'none' else 'the unseen scene'
with open(base + '.md', 'w') as f:
    f.write('# Model card: %s\n\n' % name)
    f.write('- **Data**: dataset folder made by `poise --no-gui dataset` (object %s, seed 0, 800 planner placements per '
            'scene); trained on %s (%d placements)%s.\n' % ('`scenes/objects/%s.json`' % obj, ', '.join(scenes), count,
                                                          '' if excluded == 'none' else ', **%s left out**' % excluded))
    f.write('- **Network**: default config (1-D U-Net denoiser, KNN context k = 16 of 64 query points, 256 + 256 '
            'network points, 1,024-d latent)%s, float32 weights.\n' % (
                '' if robustness_cap <= 0 else
                '; beyond the paper, each context point\'s robustness min(R, %g N) / %g N as a sixth encoder input '
                '(`train --robustness-feature %g`)' % (robustness_cap, robustness_cap, robustness_cap)))
    f.write('- **Training**: seed 0, %s epochs, batch 32, AdamW lr 1e-3 (5 warm-up epochs, cosine), augmentation '
            'on%s; %s on the 2-core CPU, wall time %s s; final loss %.4f (first epoch %.4f%s).\n' % (
                epochs, '' if min_snr <= 0 else
                '; beyond the paper, each example\'s x0 error weighted by min(SNR_t, %g) / %g (`train '
                '--min-snr-gamma %g`)' % (min_snr, min_snr, min_snr),
                conditions, wall, float(log[-1]['loss']), float(log[0]['loss']),
                '' if min_snr <= 0 else '; the weighted loss'))
    f.write('- **Reproduce**: %s.\n\n' % reproduce)
    f.write('## Validity on %s (%s), 10 seeded variations × 10 samples\n\n' % (known, unseen))
    f.write('| setting | valid | penetration-free | V/PF | median min R (N) | median median R (N) | time per batch of 10 |\n')
    f.write('|---|---|---|---|---|---|---|\n')
    f.write(row('guidance γ = %g every 2 steps' % ev['with_guidance']['guidance'], ev['with_guidance']) + '\n')
    f.write(row('no guidance (γ = 0)', ev['without_guidance']) + '\n')
    if 'settled' in ev['with_guidance']:
        f.write(row('guidance, then settled along gravity', ev['with_guidance']['settled']) + '\n')
        f.write(row('no guidance, then settled along gravity', ev['without_guidance']['settled']) + '\n')
        f.write('\nSettled rows (beyond the paper, `evaluate --settle`): the same candidates moved along gravity '
                '(at most %g m) to rest on the body below and levelled onto their face when tilted by at most %g° '
                '(also when resting on the support\'s edge), then validated; their time includes the settling.\n'
                % (ev['settle']['max_shift_m'], ev['settle'].get('max_tilt_deg', 0)))
    steps = base + '.sampler-steps.evaluation.json'
    if os.path.exists(steps):  # the same variations with the poise preset (evaluate's default)
        st = json.load(open(steps))['with_guidance']
        f.write('\nBeyond the paper, the same variations sampled with the poise preset (`evaluate`\'s default: guidance on the network\'s '
                'estimate, γ %g, with the penetration term, the lateral pull and the contact, drop, level, support '
                'and load steps; `%s.sampler-steps.evaluation.json`):\n\n' % (st['guidance'], name))
        f.write('| setting | valid | penetration-free | V/PF | median min R (N) | median median R (N) | time per batch of 10 |\n')
        f.write('|---|---|---|---|---|---|---|\n')
        f.write(row('the sampler\'s steps, as sampled', st) + '\n')
        if 'settled' in st:
            f.write(row('the sampler\'s steps, then settled along gravity', st['settled']) + '\n')
    f.write('\n')
    if obj == 'cube':
        f.write('Quality target of issue 7: unseen-scene validity with guidance ≥ 85 %, V/PF ≥ 97 %.\n')
