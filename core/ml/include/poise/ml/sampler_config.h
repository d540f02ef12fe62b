#pragma once
// The sampler's configuration (docs/model.md, "Sampler settings"): the denoising settings, the paper's
// guidance and Poise's corrections, each field declared once in samplerFields() — its key, kind, range,
// unit, help and its value in each preset. The CLI (--preset, --config, --set), serve, the workbench's form
// and every JSON report read that one declaration.
#include <string>
#include <vector>

#include "poise/ml/guidance.h"

namespace poise::ml {

struct SamplerConfig {
  /// the `poise` preset: the best the project has measured
  SamplerConfig();
  /// a whole configuration by name: "poise" (the default) or "paper" (the paper's method); throws
  /// std::invalid_argument naming the presets for any other name
  static SamplerConfig preset(const std::string& name);
  /// the preset names, the default first
  static const std::vector<std::string>& presetNames();

  int steps = 0;          ///< strided DDPM steps
  double eta = 0;         ///< the sampler's noise: 1 = DDPM (the paper's), below 1 DDIM with η² its variance
  double guidance = 0;    ///< γ; 0 = no gradient step (the corrections still act)
  int guidanceEvery = 0;  ///< guide every n-th step
  /// where ∇J is taken and applied: false = the paper's, on the sample (x_{t−1} ← x_{t−1} − γ ∇J(x_{t−1}));
  /// true (beyond the paper) = on the network's clean estimate (x̂0 ← x̂0 − γ ∇J(x̂0) before the posterior
  /// step); its every n-th step counts back from the last one, whose estimate is the output
  bool guideCleanEstimate = false;
  int guidanceIterations = 0;       ///< on the estimate: gradient steps per guided step, J re-evaluated after each
  GuidanceOptions guidanceOptions;  ///< the loss (the paper's terms and Poise's) and the corrections
  /// the preset this configuration started from (what reports name; the fields say what was changed)
  std::string presetName = "poise";

  /// any correction on (contact, level, support or load step)
  bool corrections() const;
  /// the same configuration with the four corrections and the drop off (the A/B's "corrections off")
  SamplerConfig withoutCorrections() const;
  /// the network alone: γ = 0 and no corrections (the evaluation's "without guidance")
  SamplerConfig unguided() const;

  /// the rules between fields; throws std::invalid_argument naming the field, its value and the fix, e.g.
  /// "drop_gate = 3: the drop is part of the contact step; set contact_step above 0 (or drop_gate = 0)"
  void validate() const;
  /// one field by its key from text ("0.03", "estimate", "true"); throws std::invalid_argument
  /// "<key> = <text>: expected …", or for an unknown key one naming the nearest known one
  void set(const std::string& key, const std::string& text);
  /// one field's value as text (a number in full precision, "true"/"false", a choice's name)
  std::string text(const std::string& key) const;
  /// one field's value as a number (Flag 0 or 1, Choice the index of its name)
  double value(const std::string& key) const;
  /// the keys whose values differ from presetName's
  std::vector<std::string> changedFromPreset() const;
};

enum class SamplerFieldKind { Real, Integer, Flag, Choice };

/// One field of SamplerConfig as every surface shows it.
struct SamplerField {
  std::string key;  ///< JSON key, --set key and serve key; a CLI option "--key-with-dashes" when `option`
  SamplerFieldKind kind = SamplerFieldKind::Real;
  std::string group;  ///< "sampler", "paper's guidance", "beyond the paper: loss", "beyond the paper: corrections"
  std::string unit;   ///< "m", "N", "deg", "1/m²" or "" (dimensionless)
  double min = 0, max = 0;           ///< range (Real, Integer)
  std::vector<std::string> choices;  ///< Choice: its names, value i ↔ choices[i]
  std::string help;
  bool option = false;  ///< also an option of its own on the command line (--steps, --guidance, --guidance-every)
  double paper = 0, poise = 0;  ///< its value in each preset (Flag: 0/1; Choice: the index)
};

/// Every field, in the order the help, the docs, the form and the reports list them.
const std::vector<SamplerField>& samplerFields();
/// the field of that key, or nullptr
const SamplerField* samplerField(const std::string& key);
/// The declared key nearest to `key` (edit distance), for "did you mean" messages.
std::string nearestSamplerKey(const std::string& key);
/// A value of field `f` as text, as SamplerConfig::text gives it: a number in the shortest form that reads
/// back the same, "true"/"false" for a Flag, the choice's name for a Choice (v its index).
std::string samplerValueText(const SamplerField& f, double v);

}  // namespace poise::ml
