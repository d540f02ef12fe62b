#pragma once
// Every scene knob defined once: key, default, range, unit and help. The JSON loader, the CLI help,
// the GUI editors and docs/scene-format.md read these definitions.
#include <string>
#include <vector>

namespace poise {

struct ParameterInfo {
  const char* key;      ///< JSON key under "settings"
  double defaultValue;
  double minValue;      ///< inclusive unless minExclusive
  double maxValue;
  bool minExclusive;
  const char* unit;     ///< "m", "" for dimensionless
  const char* help;
};

/// The numeric scene settings (friction default, contact and penetration tolerances).
const std::vector<ParameterInfo>& sceneParameters();
const ParameterInfo& sceneParameter(const std::string& key);

}  // namespace poise
