#pragma once
// serve's extension point: poise-full adds the model's commands (sample) to the server of the core's.
#include <functional>
#include <initializer_list>
#include <map>
#include <string>
#include <vector>

#include "cli/json_input.h"
#include "cli/json_output.h"
#include "poise/placement/planner.h"

namespace poise::cli {

/// answers one request (validated by the command itself) with the scene-object problem the server keeps
using ServeCommand =
    std::function<Json(const Json& request, const PlacementProblem& problem, const PlannerOptions& options)>;
/// the extra commands, by name (registered by poise_app's static initialisation)
std::map<std::string, ServeCommand>& extensions();
/// a request's field checks, with the messages serve answers: a required string; an integer in [lo, hi]
/// (fallback when absent); a number in [lo, hi]; only the listed fields present
std::string requestText(const Json& r, const char* key);
long long requestInteger(const Json& r, const char* key, long long fallback, long long lo, long long hi);
double requestReal(const Json& r, const char* key, double fallback, double lo, double hi);
void requestFields(const Json& r, const std::vector<std::string>& keys);
/// serve's request loop: one answer line on `out` for each request line of `in` (parsing, loading and caching
/// files, every command), until `in` ends; what `serve` runs on stdin, and what the fuzzer drives
LineCounts serveRequests(std::istream& in, std::ostream& out, const PlannerOptions& planner, int robustnessPoints);
/// a file's identity for a cache: path, size and modification time (an edited file is loaded again)
std::string fileSignature(const std::string& path);

}  // namespace poise::cli
