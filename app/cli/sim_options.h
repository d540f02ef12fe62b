#pragma once
// Options and JSON shared by the commands that run MuJoCo: simulate, compare-simulator, and the
// --simulate option of plan and sample.
#include <optional>
#include <string>
#include <vector>

#include "cli/command_line.h"
#include "cli/json_output.h"
#include "poise/sim/simulate.h"

namespace poise::cli {

/// --seconds, --time-step, --tolerance, --rotation-tolerance (each name given a prefix, e.g. "simulate-")
std::vector<OptionSpec> simulationOptions(const std::string& prefix = "");
sim::SimulationOptions simulationOptionsFrom(const CommandLine& cl, const std::string& prefix = "");
/// MuJoCo's version and the settings the run used
Json mujocoSettingsJson(const sim::SimulationOptions& o);
/// verdict, summary, moved body, divergence, warnings, per-body motion (+ frames when recorded)
Json simulationJson(const sim::SimulationReport& r, const sim::SimulationOptions& o);

/// --simulate and its settings (the prefix "simulate-"), for plan and sample
std::vector<OptionSpec> simulateOptions();
/// the settings when --simulate is given, else none (the values are checked either way)
std::optional<sim::SimulationOptions> simulateOptionsFrom(const CommandLine& cl);
/// MuJoCo's verdict on the object at X_WO in the scene, as simulationJson
Json simulatePlacement(const SceneSpec& scene, const BodySpec& object, const std::string& objectBaseDirectory,
                       const Pose& X_WO, const sim::SimulationOptions& o);

/// The pose --placement names: "x,y,z,qx,qy,qz,qw", or a JSON file — a pose, plan's output (its "pose"), or
/// sample's output (candidate `candidate`, or its "best" when `candidate` < 0)
Pose placementFrom(const CommandLine& cl, long long candidate);

}  // namespace poise::cli
