// The line formats of validate --poses and robustness --queries (first byte: which), read as the commands
// read them: bounded lines, JSON, then a pose or a point and direction; every line gets one answer, a
// bad one an error, and a pose that is accepted has a unit quaternion and finite numbers.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <sstream>
#include <string>

#include "cli/json_input.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const bool poses = data[0] % 2 == 0;
  std::istringstream in(std::string(reinterpret_cast<const char*>(data + 1), size - 1));
  std::ostringstream out;
  using poise::cli::Json;
  const auto n = poise::cli::answerLines(
      in, 4096, "line longer than", out,
      [&](const std::string& line, std::size_t number) {
        const Json j = poise::cli::parseLine(line, poses ? "a pose" : "a query");
        if (poses) {
          const poise::Pose X = poise::cli::poseFromJson(j);
          if (!X.position.allFinite() || std::abs(X.orientation.norm() - 1) > 1e-9) std::abort();
          return Json{{"line", number}, {"pose", poise::cli::poseJson(X)}};
        }
        const auto [p, e] = poise::cli::queryFromJson(j);
        if (!p.allFinite() || std::abs(e.norm() - 1) > 1e-9) std::abort();
        return Json{{"line", number}, {"direction", {e.x(), e.y(), e.z()}}};
      },
      [](std::size_t number, const std::string& message) {
        if (message.empty() || message.rfind("[json.exception", 0) == 0) std::abort();  // a user's message
        return Json{{"line", number}, {"error", message}};
      });
  std::size_t lines = 0;
  for (const char c : out.str()) lines += c == '\n';
  if (lines != n.answered + n.failed) std::abort();
  return 0;
}
