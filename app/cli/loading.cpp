#include "cli/loading.h"

#include <fstream>

#include "poise/scene_io.h"
#include "poise/statics_model.h"

namespace poise::cli {

Document loadDocument(const std::string& path) {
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

Document requireDocument(const std::string& path) {
  Document doc = loadDocument(path);
  if (doc.diagnostics.hasErrors()) throw InputError(doc.diagnostics);
  return doc;
}

Document requireKind(const std::string& path, const std::string& kind) {
  Document doc = requireDocument(path);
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
