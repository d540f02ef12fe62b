#pragma once
// The options the model commands (train, sample, evaluate, reproduce) share: parsing and JSON forms.
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <string>
#include <vector>

#include "cli/command_line.h"
#include "cli/json_output.h"
#include "poise/ml/diffusion_model.h"
#include "poise/ml/proposal.h"
#include "poise/planner.h"
#include "poise/settle.h"
#include "poise/validity.h"

namespace poise::cli {

std::uint64_t seedOption(const CommandLine& cl, const std::string& name);
/// --device cpu|cuda
void applyDevice(ml::DiffusionModel& model, const CommandLine& cl);
/// --steps may not exceed the diffusion steps the model was trained with (UsageError naming the file)
void requireSteps(const ml::DiffusionModel& model, const CommandLine& cl, const std::string& modelFile);
/// --count, --steps, --guidance-every, --guide-on, --threads
ml::SampleOptions batchOptions(const CommandLine& cl);
/// --d-max, --robustness-cap, --guidance-k, --full-sum, --penetration-weight, … (on ml::withSamplerSteps with
/// --sampler-steps: the options given still win)
ml::GuidanceOptions guidanceOptions(const CommandLine& cl);
/// --guidance: γ (0.1; 0.03 with --sampler-steps)
double gammaOption(const CommandLine& cl);
/// the help rows of guidanceOptions and the sampler's own (--eta, --guidance-iterations, --guide-on)
std::vector<OptionSpec> guidanceRows();
/// the help rows of settleValues: --settle-max, --settle-tilt
std::vector<OptionSpec> settleRows();
std::vector<OptionSpec> joined(std::initializer_list<std::vector<OptionSpec>> parts);
/// --settle-max M, --settle-tilt DEG
SettleOptions settleValues(const CommandLine& cl);
/// --settle [--settle-max M] [--settle-tilt DEG]: the settling options, or none without --settle
std::optional<SettleOptions> settleOptions(const CommandLine& cl);
/// the guidance settings of a run (with its γ first when given)
Json guidanceJson(const ml::SampleOptions& so, std::optional<double> gamma = std::nullopt);
Json settleJson(const SettleOptions& o);

/// the candidates of a proposal as `sample` (and `serve`) report them: per candidate its pose (+ sampled_pose
/// and settle when settled), then the validity fields
Json candidatesJson(const ml::Proposal& proposal);

}  // namespace poise::cli
