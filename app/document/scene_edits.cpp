#include "scene_edits.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>

#include "poise/placement/settle.h"
#include "poise/placement/validity.h"
#include "poise/scene/body_geometry.h"
#include "poise/scene/scene_io.h"

namespace poise::app {

namespace {

bool nameTaken(const SceneSpec& scene, const std::string& name) {
  if (scene.findBody(name) >= 0) return true;
  return scene.object && scene.object->name == name;
}

void checkIndex(const SceneSpec& scene, int index) {
  if (index < 0 || index >= static_cast<int>(scene.bodies.size()))
    throw std::out_of_range("body index " + std::to_string(index) + " out of range (scene has " +
                            std::to_string(scene.bodies.size()) + " bodies)");
}

// the highest top (z) of a body's bounding box containing (x, y), among all but `skip`
double surfaceBelow(const std::vector<BodyGeometry>& geometry, const Eigen::Vector2d& xy, double below, int skip) {
  double best = 0;
  bool found = false;
  for (int i = 0; i < static_cast<int>(geometry.size()); ++i) {
    if (i == skip) continue;
    const Aabb box = worldBoundingBox(geometry[static_cast<std::size_t>(i)]);
    if (xy.x() < box.min.x() || xy.x() > box.max.x() || xy.y() < box.min.y() || xy.y() > box.max.y()) continue;
    if (box.max.z() > below + 1e-9) continue;
    if (!found || box.max.z() > best) best = box.max.z();
    found = true;
  }
  return best;
}

}  // namespace

std::string uniqueBodyName(const SceneSpec& scene, const std::string& base) {
  if (!nameTaken(scene, base)) return base;
  for (int n = 2;; ++n) {
    const std::string candidate = base + " " + std::to_string(n);
    if (!nameTaken(scene, candidate)) return candidate;
  }
}

BodySpec makeDefaultBox(const SceneSpec& scene) {
  BodySpec box;
  box.name = uniqueBodyName(scene, "box");
  box.shape.kind = ShapeSpec::Kind::Box;
  box.shape.size = Eigen::Vector3d::Constant(0.5);
  box.density = 500;
  box.color = Eigen::Vector3d(0.85, 0.55, 0.25);
  double top = 0;
  try {
    top = surfaceBelow(makeSceneGeometry(scene), Eigen::Vector2d::Zero(), std::numeric_limits<double>::infinity(), -1);
  } catch (const std::exception&) {
  }
  box.X_WB.position = Eigen::Vector3d(0, 0, top + 0.25);
  return box;
}

SceneSpec withPartAdded(SceneSpec scene, int index) {
  checkIndex(scene, index);
  BodySpec& body = scene.bodies[static_cast<std::size_t>(index)];
  // the top of the body's outline in its own frame (a unit box when its mesh cannot be read)
  Aabb outline{Eigen::Vector3d::Constant(-0.5), Eigen::Vector3d::Constant(0.5)};
  Diagnostics diag;
  BodySpec atOrigin = body;
  atOrigin.X_WB = Pose{};
  if (const auto g = makeBodyGeometry(atOrigin, scene.baseDirectory, diag)) outline = boundingBox(g->surface_B);
  if (body.shape.kind != ShapeSpec::Kind::Compound) {
    const ShapePart first = partFromShape(body.shape);
    body.shape = ShapeSpec{};
    body.shape.kind = ShapeSpec::Kind::Compound;
    body.shape.parts.push_back(first);
  }
  ShapePart added;
  added.size = Eigen::Vector3d::Constant(0.3);
  const Eigen::Vector3d centre = 0.5 * (outline.min + outline.max);
  added.X_BP.position = Eigen::Vector3d(centre.x(), centre.y(), outline.max.z() + 0.15);
  body.shape.parts.push_back(added);
  return scene;
}

SceneSpec withPartRemoved(SceneSpec scene, int index, int part) {
  checkIndex(scene, index);
  BodySpec& body = scene.bodies[static_cast<std::size_t>(index)];
  if (body.shape.kind != ShapeSpec::Kind::Compound || part < 0 || part >= static_cast<int>(body.shape.parts.size()))
    throw std::out_of_range("body \"" + body.name + "\" has no part " + std::to_string(part));
  body.shape.parts.erase(body.shape.parts.begin() + part);
  if (body.shape.parts.size() == 1) {
    const ShapePart last = body.shape.parts.front();
    body.shape = shapeFromPart(last);
    body.X_WB = body.X_WB * last.X_BP;
  }
  return scene;
}

BodySpec makeMeshBody(const SceneSpec& scene, const std::string& meshFile) {
  BodySpec body;
  std::string stem = meshFile.substr(meshFile.find_last_of("/\\") + 1);
  stem = stem.substr(0, stem.find_last_of('.'));
  body.name = uniqueBodyName(scene, stem.empty() ? "mesh" : stem);
  body.shape.kind = ShapeSpec::Kind::Mesh;
  body.shape.meshFile = meshFile;
  if (!scene.baseDirectory.empty()) {
    const std::string prefix = scene.baseDirectory.back() == '/' ? scene.baseDirectory : scene.baseDirectory + "/";
    if (meshFile.rfind(prefix, 0) == 0) body.shape.meshFile = meshFile.substr(prefix.size());
  }
  body.density = 500;
  body.color = Eigen::Vector3d(0.55, 0.6, 0.8);
  return body;
}

SceneSpec withBodyAdded(SceneSpec scene, BodySpec body) {
  scene.bodies.push_back(std::move(body));
  return scene;
}

SceneSpec withBodyDuplicated(SceneSpec scene, int index, const Eigen::Vector3d& offset) {
  checkIndex(scene, index);
  BodySpec copy = scene.bodies[static_cast<std::size_t>(index)];
  copy.name = uniqueBodyName(scene, copy.name + " copy");
  copy.X_WB.position += offset;
  scene.bodies.insert(scene.bodies.begin() + index + 1, std::move(copy));
  return scene;
}

SceneSpec withBodyRemoved(SceneSpec scene, int index) {
  checkIndex(scene, index);
  scene.bodies.erase(scene.bodies.begin() + index);
  return scene;
}

SceneSpec withBodyReplaced(SceneSpec scene, int index, BodySpec body) {
  checkIndex(scene, index);
  scene.bodies[static_cast<std::size_t>(index)] = std::move(body);
  return scene;
}

SceneSpec withBodyPose(SceneSpec scene, int index, const Pose& X_WB) {
  checkIndex(scene, index);
  scene.bodies[static_cast<std::size_t>(index)].X_WB = X_WB;
  return scene;
}

Pose poseAboveScene(const SceneSpec& scene, const BodySpec& object) {
  Aabb movable, all;
  Diagnostics diag;
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    const auto g = makeBodyGeometry(scene.bodies[i], scene.baseDirectory, diag);
    if (!g) continue;
    const Aabb box = worldBoundingBox(*g);
    all.extend(box);
    if (!g->fixed) movable.extend(box);
  }
  Pose X = object.X_WB;
  const auto og = makeBodyGeometry(object, scene.baseDirectory, diag);
  if (!og || !all.valid()) return X;
  const Aabb focus = movable.valid() ? movable : all;
  Pose rotated;
  rotated.orientation = object.X_WB.orientation;
  const Aabb own = boundingBox(og->surface_B.transformed(rotated.isometry()));
  const double height = own.size().z();
  X.position.x() = focus.center().x() - own.center().x();
  X.position.y() = focus.center().y() - own.center().y();
  X.position.z() = all.max.z() + 0.1 * height - own.min.z();
  return X;
}

SceneSpec withObject(SceneSpec scene, std::optional<BodySpec> object) {
  scene.object = std::move(object);
  return scene;
}

SceneSpec withObjectPose(SceneSpec scene, const Pose& X_WO) {
  if (scene.object) scene.object->X_WB = X_WO;
  return scene;
}

SceneSpec withBodyDropped(SceneSpec scene, int index) {
  checkIndex(scene, index);
  std::vector<BodyGeometry> geometry;
  try {
    geometry = makeSceneGeometry(scene);
  } catch (const std::exception&) {
    return scene;
  }
  const Aabb box = worldBoundingBox(geometry[static_cast<std::size_t>(index)]);
  const double support =
      surfaceBelow(geometry, box.center().head<2>(), box.min.z() + 1e-6 * std::max(1.0, box.size().norm()), index);
  scene.bodies[static_cast<std::size_t>(index)].X_WB.position.z() += support - box.min.z();
  return scene;
}

Diagnostics validateScene(const SceneSpec& scene, const std::string& file) {
  for (const BodySpec& body : scene.bodies) {
    // JSON cannot carry NaN or infinity: refuse them here with the loader's style of message
    const auto finite = [](const Eigen::Vector3d& v) { return v.allFinite(); };
    const bool partsFinite = std::all_of(body.shape.parts.begin(), body.shape.parts.end(), [&](const ShapePart& p) {
      return finite(p.size) && finite(p.scale) && finite(p.X_BP.position);
    });
    if (!finite(body.X_WB.position) || !finite(body.shape.size) || !finite(body.shape.scale) || !partsFinite ||
        (body.mass && !std::isfinite(*body.mass)) || (body.density && !std::isfinite(*body.density))) {
      Diagnostics d;
      d.error(file, "/bodies/" + std::to_string(scene.findBody(body.name)), "values must be finite numbers");
      return d;
    }
  }
  try {
    Diagnostics d = parseScene(sceneToJson(scene), file, scene.baseDirectory, false).diagnostics;
    if (d.hasErrors()) return d;
    // the parts of a compound body of boxes, as the geometry sees them (overlaps): no file to import
    for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
      const BodySpec& body = scene.bodies[i];
      if (body.shape.kind != ShapeSpec::Kind::Compound) continue;
      if (std::any_of(body.shape.parts.begin(), body.shape.parts.end(), [](const ShapePart& p) { return p.mesh; }))
        continue;
      makeBodyGeometry(body, scene.baseDirectory, d, file, "/bodies/" + std::to_string(i));
    }
    return d;
  } catch (const std::exception& e) {
    Diagnostics d;
    d.error(file, "", e.what());
    return d;
  }
}

Eigen::Vector3d snapToGrid(const Eigen::Vector3d& p, double step) {
  if (!(step > 0)) return p;
  return (p / step).array().round().matrix() * step;
}

SceneSpec withObjectDropped(SceneSpec scene) {
  if (!scene.object) return scene;
  try {
    SceneSpec without = scene;
    without.object.reset();
    const PlacementEvaluator evaluator(without, *scene.object, scene.baseDirectory);
    Aabb all;
    for (const auto& g : evaluator.sceneGeometry()) all.extend(worldBoundingBox(g));
    SettleOptions o;
    o.maxShift = all.valid() ? all.size().z() + std::abs(scene.object->X_WB.position.z() - all.min.z()) + 1 : 1e3;
    o.maxTiltDegrees = 0;
    const SettleResult r = settleAlongGravity(evaluator, scene.object->X_WB, o);
    if (r.settled) scene.object->X_WB = r.X_WO;
  } catch (const std::exception&) {
    // a mesh that cannot be read: the object stays where it is
  }
  return scene;
}

}  // namespace poise::app
