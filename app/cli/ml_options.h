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
#include "poise/placement/planner.h"
#include "poise/placement/settle.h"
#include "poise/placement/validity.h"

namespace poise::cli {

std::uint64_t seedOption(const CommandLine& cl, const std::string& name);
/// --device cpu|cuda
void applyDevice(ml::DiffusionModel& model, const CommandLine& cl);
/// the sampler's steps may not exceed the diffusion steps the model was trained with (UsageError naming the file)
void requireSteps(const ml::DiffusionModel& model, int steps, const std::string& modelFile);
/// --count, --threads and the sampler's settings (samplerConfigFrom)
ml::SampleOptions batchOptions(const CommandLine& cl, const std::string& defaultPreset = "poise");
/// --preset (else `defaultPreset`), --config FILE, --set KEY=VALUE and the settings with options of their own
/// (--steps, --guidance, --guidance-every), validated; UsageError naming the option, InputError the file
ml::SamplerConfig samplerConfigFrom(const CommandLine& cl, const std::string& defaultPreset);
/// the help rows of samplerConfigFrom
std::vector<OptionSpec> samplerRows(const std::string& defaultPreset = "poise");
/// every sampler setting as --help lists it after the options (key, both presets' values, range, help)
std::string samplerEpilogue(const std::string& defaultPreset = "poise");
/// every sampler setting as a Markdown table (docs/model.md holds it; test_sampler_config checks it does)
std::string samplerMarkdown();
/// a JSON object of settings ("preset" first: it replaces `base`; then the keys) applied onto `base`;
/// std::invalid_argument prefixed by `where` for an unknown key or a bad value. Not validated.
ml::SamplerConfig samplerFromJson(const Json& j, ml::SamplerConfig base, const std::string& where);
/// every setting, with the preset it started from and the keys changed from it (a --config file as it is)
Json samplerJson(const ml::SamplerConfig& c);
/// the help rows of settleValues: --settle-max, --settle-tilt
std::vector<OptionSpec> settleRows();
std::vector<OptionSpec> joined(std::initializer_list<std::vector<OptionSpec>> parts);
/// --settle-max M, --settle-tilt DEG
SettleOptions settleValues(const CommandLine& cl);
/// --settle [--settle-max M] [--settle-tilt DEG]: the settling options, or none without --settle
std::optional<SettleOptions> settleOptions(const CommandLine& cl);
Json settleJson(const SettleOptions& o);

/// the candidates of a proposal as `sample` (and `serve`) report them: per candidate its pose (+ sampled_pose
/// and settle when settled), then the validity fields
Json candidatesJson(const ml::Proposal& proposal);

}  // namespace poise::cli
