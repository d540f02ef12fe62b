#pragma once
// Options shared by every command that runs statics: engine and friction pyramid.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli/command_line.h"
#include "poise/statics/robustness.h"
#include "poise/statics/robustness_decoupled.h"
#include "poise/statics/scene_robustness.h"
#include "poise/statics/stability.h"

namespace poise::cli {

/// --engine, --pyramid-sides, --circumscribed
std::vector<OptionSpec> pyramidOptions();
/// `options` followed by the statics options
std::vector<OptionSpec> withPyramid(std::vector<OptionSpec> options);
/// the pyramid the options ask for; validates --engine (UsageError naming the available engines)
FrictionPyramid pyramidFrom(const CommandLine& cl);
/// --check flag|lp (decoupled engines only; UsageError for the lp engine or an unknown mode), Off without it
DecoupledOptions::Check checkFrom(const CommandLine& cl);

/// --name x,y,z,qx,qy,qz,qw as a pose (metres; the quaternion normalised, zero refused); UsageError naming
/// the option, with `form` saying what it takes
Pose poseOption(const CommandLine& cl, const std::string& name, const std::string& form = "x,y,z,qx,qy,qz,qw");

/// R(p, e) at a point of a movable body's surface as `robustness --queries` and serve answer it:
/// robustness, body, point, direction; std::invalid_argument for a point on no movable body's surface
nlohmann::ordered_json robustnessAnswer(const StaticsModel& model, RobustnessEngine& engine, const Eigen::Vector3d& p_W,
                                        const Eigen::Vector3d& e_W);

}  // namespace poise::cli
