#pragma once
// Planner options shared by `plan` and `dataset` (defined in plan_command.cpp).
#include <cstdint>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli/command_line.h"
#include "poise/placement/planner.h"

namespace poise::cli {

/// `options` followed by --variant, --max-iterations, --scene-points, --object-points, --cloud-seed and the
/// statics options
std::vector<OptionSpec> plannerOptions(std::vector<OptionSpec> options);
PlannerOptions plannerOptionsFrom(const CommandLine& cl);
/// a plan's result as `plan` prints it: success, pose, validity, iterations, failures, time_s
nlohmann::ordered_json planJson(const PlanResult& r, const Planner& planner);
/// {"seed": seed} followed by planJson: one run of `plan --count` and of serve's plan
nlohmann::ordered_json seededPlanJson(std::uint64_t seed, const PlanResult& r, const Planner& planner);

}  // namespace poise::cli
