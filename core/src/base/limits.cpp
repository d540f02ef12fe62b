#include "poise/base/limits.h"

#include <cstdio>

namespace poise {
namespace {

InputLimits raisedValues() {
  const InputLimits d;
  InputLimits r;
  r.jsonDepth = d.jsonDepth * 4;
  r.bodies = d.bodies * 100;
  r.meshVertices = d.meshVertices * 100;
  r.meshTriangles = d.meshTriangles * 100;
  r.fieldPoints = d.fieldPoints * 100;
  r.cloudPoints = d.cloudPoints * 100;
  r.networkPoints = d.networkPoints * 100;
  r.candidates = d.candidates * 100;
  r.fileBytes = d.fileBytes * 16;
  r.documentBytes = d.documentBytes * 100;
  r.meshImportSeconds = d.meshImportSeconds * 100;
  r.meshImportMegabytes = d.meshImportMegabytes * 16;
  return r;
}

InputLimits current;

}  // namespace

const InputLimits& inputLimits() { return current; }

const InputLimits& raisedInputLimits() {
  static const InputLimits raised = raisedValues();
  return raised;
}

void raiseInputLimits() { current = raisedInputLimits(); }

void setInputLimits(const InputLimits& limits) { current = limits; }

std::string aboveLimit(std::size_t value, std::size_t limit, std::size_t raised, const std::string& unit) {
  std::string text =
      std::to_string(value) + " " + unit + " is above the limit of " + std::to_string(limit) + " " + unit;
  if (limit < raised) text += "; pass --raise-limits to allow up to " + std::to_string(raised);
  return text;
}

// 2.2 GB, 64 MiB: decimal for a size found, binary for a limit (limits are powers of two)
std::string sizeText(double bytes, bool binary) {
  const double unit = binary ? 1024.0 : 1000.0;
  const char* names[] = {"bytes", binary ? "KiB" : "kB", binary ? "MiB" : "MB", binary ? "GiB" : "GB",
                         binary ? "TiB" : "TB"};
  int i = 0;
  while (bytes >= unit && i < 4) bytes /= unit, ++i;
  char text[48];
  if (i == 0)
    std::snprintf(text, sizeof text, "%.0f bytes", bytes);
  else
    std::snprintf(text, sizeof text,
                  bytes < 10 && bytes != static_cast<double>(static_cast<long>(bytes)) ? "%.1f %s" : "%.0f %s", bytes,
                  names[i]);
  return text;
}

std::string sizeAboveLimit(std::size_t bytes, std::size_t limit, std::size_t raised, const std::string& what) {
  std::string text = "is " + sizeText(static_cast<double>(bytes), false) + ", above the limit of " +
                     sizeText(static_cast<double>(limit), true) + " for " + what;
  if (limit < raised) text += "; pass --raise-limits to allow up to " + sizeText(static_cast<double>(raised), true);
  return text;
}

}  // namespace poise
