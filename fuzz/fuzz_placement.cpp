// simulate --placement files: a pose, plan's output or sample's output (first byte: which candidate, -1 =
// the best); a bad file is an InputError naming it, a good one a pose with a unit quaternion.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "cli/json_input.h"
#include "poise/base/diagnostics.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const long long candidate = static_cast<long long>(data[0] % 5) - 1;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  try {
    const poise::Pose X = poise::cli::placementFromText(text, "placement.json", candidate);
    if (!X.position.allFinite() || std::abs(X.orientation.norm() - 1) > 1e-9) std::abort();
  } catch (const poise::InputError& e) {
    if (std::string(e.what()).rfind("placement.json: ", 0) != 0) std::abort();  // named by its file
    if (std::string(e.what()).find("[json.exception") != std::string::npos) std::abort();
  }
  return 0;
}
