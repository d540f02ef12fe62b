#include "poise/limits.h"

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

std::string aboveLimit(std::size_t value, std::size_t limit, std::size_t raised, const std::string& unit) {
  std::string text = std::to_string(value) + " " + unit + " is above the limit of " + std::to_string(limit) + " " + unit;
  if (limit < raised) text += "; pass --raise-limits to allow up to " + std::to_string(raised);
  return text;
}

}  // namespace poise
