#pragma once
// Limits on the size of what outside data and options may ask for: hostile or mistaken input gets a
// clear error instead of a crash, an hour's silence or an out-of-memory kill. `--raise-limits` (headless)
// lifts each to its raised value.
#include <cstddef>
#include <string>

namespace poise {

struct InputLimits {
  std::size_t jsonDepth = 64;                    ///< nesting of a scene or object file (the format needs 5)
  std::size_t bodies = 1000;                     ///< bodies in a scene file
  std::size_t meshVertices = 1000000;            ///< vertices of one mesh file, summed over its meshes
  std::size_t meshTriangles = 2000000;           ///< triangles of one mesh file
  std::size_t fieldPoints = 1000000;             ///< robustness field points (robustness, compare-engines)
  std::size_t cloudPoints = 10000000;            ///< points of a written cloud (cloud)
  std::size_t networkPoints = 100000;            ///< scene and object cloud points of the planner, dataset and model
  std::size_t candidates = 1000;                 ///< candidates of one sample batch, per variation of evaluate
  std::size_t fileBytes = std::size_t{1} << 30;  ///< any file read whole (a model, a dataset's placements)
  std::size_t documentBytes = std::size_t{64} << 20;  ///< a scene or object file (1,000 bodies take ~0.3 MB)
  std::size_t meshImportSeconds = 60;      ///< one mesh file's import (assimp, in a child process), then stopped
  std::size_t meshImportMegabytes = 4096;  ///< memory that import may map beyond what Poise maps already
};

/// The limits in force (the defaults unless raiseInputLimits() was called).
const InputLimits& inputLimits();
/// The raised values: each default × 100, jsonDepth × 4.
const InputLimits& raisedInputLimits();
void raiseInputLimits();
/// Sets every limit (a fuzzer's shorter import time, a test's smaller sizes).
void setInputLimits(const InputLimits& limits);

/// The error text for a value above its limit, e.g. "2000 bodies is above the limit of 1000 bodies; pass
/// --raise-limits to allow up to 100000".
std::string aboveLimit(std::size_t value, std::size_t limit, std::size_t raised, const std::string& unit);
/// A size in bytes for a message: "2.2 GB" (decimal units), or "64 MiB" with `binary`.
std::string sizeText(double bytes, bool binary = false);
/// The same for a file's size, in readable units: "is 2.2 GB, above the limit of 64 MiB for a scene or
/// object file; pass --raise-limits to allow up to 6.4 GiB".
std::string sizeAboveLimit(std::size_t bytes, std::size_t limit, std::size_t raised, const std::string& what);

}  // namespace poise
