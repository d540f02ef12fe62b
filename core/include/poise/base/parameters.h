#pragma once
// Every scene knob defined once: key, default, range, unit and help. SceneSettings takes its defaults from
// here and the JSON loader its ranges and messages (so does every editor, which validates through it);
// docs/scene-format.md lists the same values.
#include <string>
#include <vector>

namespace poise {

struct ParameterInfo {
  const char* key;  ///< JSON key under "settings"
  double defaultValue;
  double minValue;  ///< inclusive unless minExclusive
  double maxValue;
  bool minExclusive;
  const char* unit;  ///< "m", "" for dimensionless
  const char* help;
};

/// The numeric scene settings (friction default, contact and penetration tolerances).
const std::vector<ParameterInfo>& sceneParameters();
const ParameterInfo& sceneParameter(const std::string& key);

}  // namespace poise
