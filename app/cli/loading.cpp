#include "cli/loading.h"

#include <fstream>

#include "poise/base/data_files.h"
#include "poise/scene/scene_io.h"
#include "poise/statics/statics_model.h"

namespace poise::cli {

namespace {

// `path` is resolved already
Document loadResolved(const std::string& path) {
  Document doc;
  SceneOrObject file = loadSceneOrObject(path);
  doc.kind = file.format;
  if (file.format == "poise-object") {
    doc.diagnostics = file.object.diagnostics;
    if (file.object.value) {
      doc.scene.name = file.object.value->body.name;
      doc.scene.baseDirectory = file.object.value->baseDirectory;
      doc.scene.bodies.push_back(file.object.value->body);
    }
    return doc;
  }
  doc.diagnostics = file.scene.diagnostics;
  if (file.scene.value) doc.scene = std::move(*file.scene.value);
  return doc;
}

Document requireResolved(const std::string& path) {
  Document doc = loadResolved(path);
  if (doc.diagnostics.hasErrors()) throw InputError(doc.diagnostics);
  return doc;
}

}  // namespace

Document loadDocument(const std::string& given) {
  try {
    return loadResolved(resolveDataFile(given, DataKind::SceneOrObject));
  } catch (const InputError& e) {
    Document doc;
    doc.diagnostics = e.diagnostics();
    return doc;
  }
}

Document requireDocument(const std::string& given) {
  return requireResolved(resolveDataFile(given, DataKind::SceneOrObject));
}

Document requireKind(const std::string& given, const std::string& kind) {
  const std::string path = resolveDataFile(given, kind == "poise-object" ? DataKind::Object : DataKind::Scene);
  Document doc = requireResolved(path);
  if (doc.kind == kind) {
    if (kind == "poise-scene") {
      const Diagnostics d = interpenetrationErrors(compile(doc.scene), path);
      if (d.hasErrors()) throw InputError(d);
    }
    return doc;
  }
  if (kind == "poise-object") {
    throw InputError(path, "is a " + doc.kind +
                               " file, expected an object file (\"format\": \"poise-object\", "
                               "e.g. scenes/objects/cube.json)");
  }
  throw InputError(path, "is a " + doc.kind + " file; this command needs a scene (\"format\": \"poise-scene\")");
}

}  // namespace poise::cli
