#include "poise/base/parameters.h"

#include <limits>
#include <stdexcept>

namespace poise {

const std::vector<ParameterInfo>& sceneParameters() {
  static const std::vector<ParameterInfo> params = {
      {"default_friction", 0.5, 0.0, 10.0, false, "",
       "Coulomb friction coefficient for material pairs not listed in friction_pairs"},
      {"contact_tolerance", 1e-2, 0.0, 1.0, true, "m", "surfaces closer than this are in contact"},
      {"penetration_tolerance", 5e-3, 0.0, 1.0, true, "m", "interpenetration deeper than this is a collision"},
  };
  return params;
}

const ParameterInfo& sceneParameter(const std::string& key) {
  for (const auto& p : sceneParameters()) {
    if (key == p.key) return p;
  }
  throw std::out_of_range("unknown scene parameter '" + key + "'");
}

}  // namespace poise
