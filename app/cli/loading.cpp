#include "cli/loading.h"

#include <fstream>

#include "poise/data_files.h"
#include "poise/scene_io.h"
#include "poise/statics_model.h"

namespace poise::cli {

namespace {

// `path` is resolved already
Document loadResolved(const std::string& path) {
  Document doc;
  const std::string format = detectFormat(path);
  if (format == "poise-object") {
    doc.kind = format;
    auto r = loadObject(path);
    doc.diagnostics = r.diagnostics;
    if (r.value) {
      doc.scene.name = r.value->body.name;
      doc.scene.baseDirectory = r.value->baseDirectory;
      doc.scene.bodies.push_back(r.value->body);
    }
    return doc;
  }
  // everything else is read as a scene, so that a broken file gets the scene's full diagnostics
  doc.kind = "poise-scene";
  auto r = loadScene(path);
  doc.diagnostics = r.diagnostics;
  if (r.value) doc.scene = std::move(*r.value);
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
  const std::string path =
      resolveDataFile(given, kind == "poise-object" ? DataKind::Object : DataKind::Scene);
  Document doc = requireResolved(path);
  if (doc.kind == kind) {
    if (kind == "poise-scene") {
      const Diagnostics d = interpenetrationErrors(compile(doc.scene), path);
      if (d.hasErrors()) throw InputError(d);
    }
    return doc;
  }
  if (kind == "poise-object") {
    throw InputError(path, "is a " + doc.kind + " file, expected an object file (\"format\": \"poise-object\", "
                           "e.g. scenes/objects/cube.json)");
  }
  throw InputError(path, "is a " + doc.kind + " file; this command needs a scene (\"format\": \"poise-scene\")");
}

}  // namespace poise::cli
