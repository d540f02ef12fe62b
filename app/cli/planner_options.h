#pragma once
// Planner options shared by `plan` and `dataset` (defined in plan_command.cpp).
#include <vector>

#include "cli/command_line.h"
#include "poise/planner.h"

namespace poise::cli {

/// `options` followed by --variant, --max-iterations, --scene-points, --object-points, --cloud-seed and the
/// statics options
std::vector<OptionSpec> plannerOptions(std::vector<OptionSpec> options);
PlannerOptions plannerOptionsFrom(const CommandLine& cl);

}  // namespace poise::cli
