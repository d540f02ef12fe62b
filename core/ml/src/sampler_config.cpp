// The sampler's configuration: one table of fields (key, kind, range, unit, help, both presets' values),
// bound to SamplerConfig's members by the same X-macro row, so a field cannot be declared without its
// place in the struct or the struct grow a member no surface sees.
#include "poise/ml/sampler_config.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <variant>

namespace poise::ml {

namespace {

using K = SamplerFieldKind;
using Ref = std::variant<int*, double*, bool*>;

// key, member, kind, group, unit, min, max, paper, poise, option, help
// clang-format off
#define POISE_SAMPLER_FIELDS(X)                                                                                      \
  X("steps", steps, Integer, "sampler", "", 1, 100000, 50, 50, true, "denoising steps (strided DDPM)")               \
  X("eta", eta, Real, "sampler", "", 0, 1, 1, 1, false,                                                              \
    "sampler noise: 1 = the DDPM posterior (the paper's), below 1 DDIM with eta² its variance, 0 = deterministic")  \
  X("guidance", guidance, Real, "sampler", "", 0, 1e6, 0.1, 0.03, true,                                              \
    "robustness guidance weight γ of the gradient step (0 = none; the corrections still act)")                      \
  X("guidance_every", guidanceEvery, Integer, "sampler", "", 1, 100000, 2, 2, true, "guide every n-th step")         \
  X("guide_on", guideCleanEstimate, Choice, "sampler", "", 0, 1, 0, 1, false,                                        \
    "where the guidance acts: the noisy sample (the paper's) or the network's clean estimate (beyond it)")          \
  X("guidance_iterations", guidanceIterations, Integer, "sampler", "", 1, 1000, 1, 1, false,                         \
    "with guide_on = estimate: gradient steps per guided step")                                                     \
  X("d_max", guidanceOptions.dMax, Real, "paper's guidance", "m", 1e-6, 1e3, 0.05, 0.05, false,                      \
    "distance scale of the guidance kernel")                                                                        \
  X("robustness_cap", guidanceOptions.robustnessCap, Real, "paper's guidance", "N", 1e-9, 1e12, 50, 50, false,       \
    "robustness mapped to [0, 1] by min(R, cap) / cap")                                                             \
  X("guidance_k", guidanceOptions.k, Integer, "paper's guidance", "", 1, 100000, 16, 16, false,                      \
    "scene neighbours per object point in the guidance sum")                                                        \
  X("full_sum", guidanceOptions.fullSum, Flag, "paper's guidance", "", 0, 1, 0, 0, false,                            \
    "sum the guidance over every scene-object pair instead of the k nearest")                                       \
  X("penetration_weight", guidanceOptions.penetrationWeight, Real, "beyond the paper: loss", "1/m²", 0, 1e12, 0, 10, \
    false, "penalise object points inside scene bodies (squared depth)")                                            \
  X("lateral_weight", guidanceOptions.lateralWeight, Real, "beyond the paper: loss", "", 0, 1e12, 0, 30, false,      \
    "pull candidates along their support towards higher robustness")                                                \
  X("lateral_sigma", guidanceOptions.lateralSigma, Real, "beyond the paper: loss", "m", 1e-6, 1e3, 0.25, 0.5, false, \
    "width of that pull's robustness average in the support's plane")                                               \
  X("lateral_gate", guidanceOptions.lateralGate, Real, "beyond the paper: loss", "m", 0, 1e3, 0.1, 0.1, false,       \
    "how far along its normal a support may lie from the object point it pulls")                                    \
  X("contact_step", guidanceOptions.contactStep, Real, "beyond the paper: corrections", "", 0, 1, 0, 1, false,       \
    "close this fraction of the gap to the support below (0 = off)")                                                \
  X("contact_target", guidanceOptions.contactTarget, Real, "beyond the paper: corrections", "m", 0, 1, 0.001, 0.001, \
    false, "the gap the contact step aims at")                                                                      \
  X("contact_gate", guidanceOptions.contactGate, Real, "beyond the paper: corrections", "m", 0, 10, 0.1, 0.2, false, \
    "the contact step moves candidates at most this far from their support")                                        \
  X("drop_gate", guidanceOptions.dropGate, Real, "beyond the paper: corrections", "m", 0, 100, 0, 3, false,          \
    "lower a candidate with no support within the contact gate onto the first upward face below, if within this "   \
    "(0 = off; needs the contact step)")                                                                            \
  X("level_step", guidanceOptions.levelStep, Real, "beyond the paper: corrections", "", 0, 1, 0, 1, false,           \
    "turn this fraction of the way to rest flat on the support below (0 = off)")                                    \
  X("level_max_deg", guidanceOptions.levelMaxDegrees, Real, "beyond the paper: corrections", "deg", 0, 90, 10, 10,   \
    false, "the level step turns candidates tilted by at most this")                                                \
  X("support_step", guidanceOptions.supportStep, Real, "beyond the paper: corrections", "", 0, 1, 0, 1, false,       \
    "move this fraction of the way to put the centre of mass over the object's feet (0 = off)")                     \
  X("support_band", guidanceOptions.supportBand, Real, "beyond the paper: corrections", "m", 0, 10, 0.01, 0.01,      \
    false, "object points this close above an upward face count as its feet")                                       \
  X("support_margin", guidanceOptions.supportMargin, Real, "beyond the paper: corrections", "m", 0, 10, 0.3, 0.3,    \
    false, "how far inside the hull of the feet the support step puts the centre of mass")                          \
  X("support_gate", guidanceOptions.supportGate, Real, "beyond the paper: corrections", "m", 0, 100, 1, 1, false,    \
    "the support step moves a candidate at most this far")                                                          \
  X("load_step", guidanceOptions.loadStep, Real, "beyond the paper: corrections", "", 0, 1, 0, 1, false,             \
    "move this fraction of the way to put the centre of mass of what each body under the object carries over "      \
    "that body's support (0 = off)")                                                                                \
  X("load_margin", guidanceOptions.loadMargin, Real, "beyond the paper: corrections", "m", 0, 10, 0.1, 0.1, false,   \
    "how far inside a body's support the load step puts the centre of mass of its load")
// clang-format on

struct Row {
  SamplerField field;
  Ref (*ref)(SamplerConfig&);
};

const std::vector<Row>& rows() {
  static const std::vector<Row> table = [] {
    std::vector<Row> out;
#define POISE_ROW(KEY, MEMBER, KIND, GROUP, UNIT, MIN, MAX, PAPER, POISE, OPTION, HELP) \
  {                                                                                     \
    SamplerField f;                                                                     \
    f.key = KEY;                                                                        \
    f.kind = K::KIND;                                                                   \
    f.group = GROUP;                                                                    \
    f.unit = UNIT;                                                                      \
    f.min = MIN;                                                                        \
    f.max = MAX;                                                                        \
    f.paper = PAPER;                                                                    \
    f.poise = POISE;                                                                    \
    f.option = OPTION;                                                                  \
    f.help = HELP;                                                                      \
    if (f.kind == K::Choice) f.choices = {"sample", "estimate"};                        \
    out.push_back({std::move(f), [](SamplerConfig& c) -> Ref { return &c.MEMBER; }});   \
  }
    POISE_SAMPLER_FIELDS(POISE_ROW)
#undef POISE_ROW
    return out;
  }();
  return table;
}

const Row& rowOf(const std::string& key) {
  for (const auto& r : rows()) {
    if (r.field.key == key) return r;
  }
  const std::string near = nearestSamplerKey(key);
  throw std::invalid_argument("\"" + key + "\": no such sampler setting" +
                              (near.empty() ? std::string() : "; did you mean \"" + near + "\"?") +
                              " (every setting: poise --no-gui sample --help)");
}

// the field's value as a double (Flag 0/1, Choice its index)
double valueOf(const Row& r, const SamplerConfig& c) {
  const Ref ref = r.ref(const_cast<SamplerConfig&>(c));
  if (auto* i = std::get_if<int*>(&ref)) return **i;
  if (auto* d = std::get_if<double*>(&ref)) return **d;
  return *std::get<bool*>(ref) ? 1.0 : 0.0;
}

void assign(const Row& r, SamplerConfig& c, double v) {
  const Ref ref = r.ref(c);
  if (auto* i = std::get_if<int*>(&ref)) {
    **i = static_cast<int>(v);
  } else if (auto* d = std::get_if<double*>(&ref)) {
    **d = v;
  } else {
    *std::get<bool*>(ref) = v != 0;
  }
}

std::string numberText(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e15) return std::to_string(static_cast<long long>(v));
  // the shortest text that reads back the same value (max_digits10 digits always do)
  std::string t;
  for (int p = 1; p <= std::numeric_limits<double>::max_digits10; ++p) {
    std::ostringstream s;
    s << std::setprecision(p) << v;
    t = s.str();
    if (std::strtod(t.c_str(), nullptr) == v) break;
  }
  return t;
}

// "<key> = <shown>: expected a value in [min, max] <unit>", for set() and validate() alike
std::invalid_argument outOfRange(const SamplerField& f, const std::string& shown) {
  return std::invalid_argument(f.key + " = " + shown + ": expected a value in [" + numberText(f.min) + ", " +
                               numberText(f.max) + "]" + (f.unit.empty() ? std::string() : " " + f.unit));
}

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

const std::vector<SamplerField>& samplerFields() {
  static const std::vector<SamplerField> fields = [] {
    std::vector<SamplerField> out;
    for (const auto& r : rows()) out.push_back(r.field);
    return out;
  }();
  return fields;
}

const SamplerField* samplerField(const std::string& key) {
  for (const auto& f : samplerFields()) {
    if (f.key == key) return &f;
  }
  return nullptr;
}

std::string nearestSamplerKey(const std::string& key) {
  std::string best;
  std::size_t bestDistance = std::numeric_limits<std::size_t>::max();
  for (const auto& f : samplerFields()) {
    // a key that contains the typed text (or the reverse) is nearer than its edit distance says
    std::size_t d = editDistance(key, f.key);
    if (!key.empty() && (f.key.find(key) != std::string::npos || key.find(f.key) != std::string::npos))
      d = std::min<std::size_t>(d, 1);
    if (d < bestDistance) {
      bestDistance = d;
      best = f.key;
    }
  }
  // nothing alike: no suggestion
  return bestDistance <= std::max<std::size_t>(3, key.size() / 3) ? best : std::string();
}

SamplerConfig::SamplerConfig() {
  for (const auto& r : rows()) assign(r, *this, r.field.poise);
}

const std::vector<std::string>& SamplerConfig::presetNames() {
  static const std::vector<std::string> names{"poise", "paper"};
  return names;
}

SamplerConfig SamplerConfig::preset(const std::string& name) {
  SamplerConfig c;
  if (name == "poise") return c;
  if (name != "paper") {
    throw std::invalid_argument("preset \"" + name +
                                "\": unknown; the presets are \"poise\" (the default, the best "
                                "measured) and \"paper\" (the paper's method)");
  }
  for (const auto& r : rows()) assign(r, c, r.field.paper);
  c.presetName = "paper";
  return c;
}

bool SamplerConfig::corrections() const {
  const GuidanceOptions& g = guidanceOptions;
  return g.contactStep > 0 || g.levelStep > 0 || g.supportStep > 0 || g.loadStep > 0;
}

SamplerConfig SamplerConfig::withoutCorrections() const {
  SamplerConfig c = *this;
  c.guidanceOptions.contactStep = c.guidanceOptions.levelStep = c.guidanceOptions.supportStep = 0;
  c.guidanceOptions.loadStep = c.guidanceOptions.dropGate = 0;
  return c;
}

SamplerConfig SamplerConfig::unguided() const {
  SamplerConfig c = withoutCorrections();
  c.guidance = 0;
  return c;
}

void SamplerConfig::validate() const {
  for (const auto& r : rows()) {
    const SamplerField& f = r.field;
    const double v = valueOf(r, *this);
    if (!(v >= f.min && v <= f.max)) throw outOfRange(f, numberText(v));
  }
  const GuidanceOptions& g = guidanceOptions;
  if (!guideCleanEstimate) {
    for (const auto& [key, value] : {std::pair{"contact_step", g.contactStep}, std::pair{"level_step", g.levelStep},
                                     std::pair{"support_step", g.supportStep}, std::pair{"load_step", g.loadStep}}) {
      if (value > 0) {
        throw std::invalid_argument(std::string(key) + " = " + numberText(value) +
                                    ": the corrections move the network's clean estimate; set guide_on = estimate "
                                    "(or " +
                                    key + " = 0)");
      }
    }
    if (guidanceIterations > 1) {
      throw std::invalid_argument("guidance_iterations = " + std::to_string(guidanceIterations) +
                                  ": the paper's step on the sample is one step; set guide_on = estimate (or "
                                  "guidance_iterations = 1)");
    }
  }
  if (g.dropGate > 0 && g.contactStep == 0) {
    throw std::invalid_argument("drop_gate = " + numberText(g.dropGate) +
                                ": the drop is part of the contact step; set contact_step above 0 (or drop_gate = 0)");
  }
}

void SamplerConfig::set(const std::string& key, const std::string& text) {
  const Row& r = rowOf(key);
  const SamplerField& f = r.field;
  const std::string shown = key + " = " + text + ": ";
  if (f.kind == K::Choice) {
    const auto it = std::find(f.choices.begin(), f.choices.end(), text);
    if (it == f.choices.end()) throw std::invalid_argument(shown + "expected " + f.choices[0] + " or " + f.choices[1]);
    assign(r, *this, static_cast<double>(it - f.choices.begin()));
    return;
  }
  if (f.kind == K::Flag) {
    if (text != "true" && text != "false") throw std::invalid_argument(shown + "expected true or false");
    assign(r, *this, text == "true" ? 1 : 0);
    return;
  }
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v)) throw std::invalid_argument(shown + "expected a number");
  if (f.kind == K::Integer && v != std::floor(v)) throw std::invalid_argument(shown + "expected a whole number");
  if (!(v >= f.min && v <= f.max)) throw outOfRange(f, text);
  assign(r, *this, v);
}

std::string samplerValueText(const SamplerField& f, double v) {
  if (f.kind == K::Choice) return f.choices[static_cast<std::size_t>(v)];
  if (f.kind == K::Flag) return v != 0 ? "true" : "false";
  return numberText(v);
}

std::string SamplerConfig::text(const std::string& key) const {
  const Row& r = rowOf(key);
  return samplerValueText(r.field, valueOf(r, *this));
}

double SamplerConfig::value(const std::string& key) const { return valueOf(rowOf(key), *this); }

std::vector<std::string> SamplerConfig::changedFromPreset() const {
  const SamplerConfig base = preset(presetName);
  std::vector<std::string> out;
  for (const auto& r : rows()) {
    if (valueOf(r, *this) != valueOf(r, base)) out.push_back(r.field.key);
  }
  return out;
}

}  // namespace poise::ml
