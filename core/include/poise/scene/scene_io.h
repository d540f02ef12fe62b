#pragma once
// Reading and writing scene and object files (format "poise-scene" / "poise-object", version 1;
// documented in docs/scene-format.md). Loading validates everything and reports every problem.
#include <optional>
#include <string>

#include "poise/base/diagnostics.h"
#include "poise/scene/scene_spec.h"

namespace poise {

inline constexpr int kSceneFormatVersion = 1;

template <typename T>
struct LoadResult {
  std::optional<T> value;   ///< set when there is no error (warnings allowed)
  Diagnostics diagnostics;  ///< all problems found, errors and warnings
  bool ok() const { return value.has_value(); }
};

/// Parse scene JSON text. `file` names the source in diagnostics; `baseDirectory` resolves mesh paths.
/// With checkMeshFiles, every mesh file is opened and imported to report unreadable or broken meshes.
LoadResult<SceneSpec> parseScene(const std::string& text, const std::string& file, const std::string& baseDirectory,
                                 bool checkMeshFiles = true);
/// Read and parse a scene file.
LoadResult<SceneSpec> loadScene(const std::string& path, bool checkMeshFiles = true);

LoadResult<ObjectSpec> parseObject(const std::string& text, const std::string& file, const std::string& baseDirectory,
                                   bool checkMeshFiles = true);
LoadResult<ObjectSpec> loadObject(const std::string& path, bool checkMeshFiles = true);

/// A scene or an object file, read and parsed once: its "format" decides which; anything else is read as a
/// scene, so that a broken file gets the scene's full diagnostics.
struct SceneOrObject {
  std::string format;             ///< "poise-scene" or "poise-object"
  LoadResult<SceneSpec> scene;    ///< when format is "poise-scene"
  LoadResult<ObjectSpec> object;  ///< when format is "poise-object"
};
SceneOrObject loadSceneOrObject(const std::string& path, bool checkMeshFiles = true);

/// What kind of Poise document a file is ("poise-scene", "poise-object"), or "" if unknown/unreadable.
std::string detectFormat(const std::string& path);

/// Serialise to pretty JSON (2-space indent, shortest round-trip doubles).
std::string sceneToJson(const SceneSpec& scene);
std::string objectToJson(const ObjectSpec& object);

/// Save atomically (temporary file in the same folder, then rename). Throws InputError on failure.
void saveScene(const SceneSpec& scene, const std::string& path);
void saveObject(const ObjectSpec& object, const std::string& path);

}  // namespace poise
