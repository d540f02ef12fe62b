#pragma once
// Loading a scene or object file for a command: object files become a one-body scene. Every `path` may
// also be the short name of a shipped scene or object (`table`, `cube`: poise/base/data_files.h).
#include <string>

#include "poise/base/diagnostics.h"
#include "poise/scene/scene_spec.h"

namespace poise::cli {

struct Document {
  std::string kind;  ///< "poise-scene" or "poise-object"
  SceneSpec scene;   ///< for an object file: one movable body, the object
  Diagnostics diagnostics;
};

/// Loads whatever Poise document `path` is; diagnostics hold every problem (unknown format included).
Document loadDocument(const std::string& path);
/// Same, but throws InputError (exit 2) if the file has errors; warnings are kept in diagnostics.
Document requireDocument(const std::string& path);
/// requireDocument, and the file must be of `kind` ("poise-scene" / "poise-object"), else InputError
/// "<file>: is a poise-scene file, expected an object file (...)"
Document requireKind(const std::string& path, const std::string& kind);

}  // namespace poise::cli
