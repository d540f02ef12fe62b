#pragma once
// Where Poise's shipped data (benchmark scenes, objects, models) is, and short names for it:
// `table` for the Table scene, `cube` for the cube object, `all` for the model trained on every scene.
#include <string>
#include <vector>

namespace poise {

/// The data folder, by one rule: $POISE_DATA_DIR if set and not empty; else <executable's folder>/../share/poise
/// if it has a scenes folder (an installed Poise, wherever its prefix is); else the source tree the
/// executable was built from (a build folder). Empty if none of them exists.
std::string dataDirectory();

enum class DataKind { Scene, Object, SceneOrObject, Model };

/// `given` unchanged if it names an existing file or folder, or if it is not a short name (it has a '/' or a
/// '.'); a short name becomes the shipped file it names: scenes/<name>.json, scenes/objects/<name>.json or
/// models/<name>.pt in dataDirectory(). A short name that names nothing shipped throws InputError naming
/// it, the folder searched and the names there.
std::string resolveDataFile(const std::string& given, DataKind kind);

/// The short names of `kind` in dataDirectory(), sorted (for messages and shell completion).
std::vector<std::string> shippedNames(DataKind kind);

}  // namespace poise
