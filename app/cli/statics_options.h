#pragma once
// Options shared by every command that runs statics: engine and friction pyramid.
#include <vector>

#include "cli/command_line.h"
#include "poise/stability.h"

namespace poise::cli {

/// --engine, --pyramid-sides, --circumscribed
std::vector<OptionSpec> pyramidOptions();
/// `options` followed by the statics options
std::vector<OptionSpec> withPyramid(std::vector<OptionSpec> options);
/// the pyramid the options ask for; validates --engine (UsageError naming the available engines)
FrictionPyramid pyramidFrom(const CommandLine& cl);

}  // namespace poise::cli
