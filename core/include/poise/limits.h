#pragma once
// Limits on the size of what outside data and options may ask for: hostile or mistaken input gets a
// clear error instead of a crash, an hour's silence or an out-of-memory kill. `--raise-limits` (headless)
// lifts each to its raised value.
#include <cstddef>
#include <string>

namespace poise {

struct InputLimits {
  std::size_t jsonDepth = 64;             ///< nesting of a scene or object file (the format needs 5)
  std::size_t bodies = 1000;              ///< bodies in a scene file
  std::size_t meshVertices = 1000000;     ///< vertices of one mesh file, summed over its meshes
  std::size_t meshTriangles = 2000000;    ///< triangles of one mesh file
  std::size_t fieldPoints = 1000000;      ///< robustness field points (robustness, compare-engines)
  std::size_t cloudPoints = 10000000;     ///< points of a written cloud (cloud)
  std::size_t networkPoints = 100000;     ///< scene and object cloud points of the planner, dataset and model
  std::size_t candidates = 1000;          ///< candidates of one sample batch, per variation of evaluate
};

/// The limits in force (the defaults unless raiseInputLimits() was called).
const InputLimits& inputLimits();
/// The raised values: each default × 100, jsonDepth × 4.
const InputLimits& raisedInputLimits();
void raiseInputLimits();

/// The error text for a value above its limit, e.g. "2000 bodies is above the limit of 1000 bodies; pass
/// --raise-limits to allow up to 100000".
std::string aboveLimit(std::size_t value, std::size_t limit, std::size_t raised, const std::string& unit);

}  // namespace poise
