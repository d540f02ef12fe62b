#include "poise/scene/scene_spec.h"

#include <filesystem>

namespace poise {

ShapePart partFromShape(const ShapeSpec& shape, const Pose& X_BP) {
  ShapePart part;
  part.mesh = shape.kind == ShapeSpec::Kind::Mesh;
  part.size = shape.size;
  part.meshFile = shape.meshFile;
  part.scale = shape.scale;
  part.X_BP = X_BP;
  return part;
}

ShapeSpec shapeFromPart(const ShapePart& part) {
  ShapeSpec shape;
  shape.kind = part.mesh ? ShapeSpec::Kind::Mesh : ShapeSpec::Kind::Box;
  shape.size = part.size;
  shape.meshFile = part.meshFile;
  shape.scale = part.scale;
  return shape;
}

bool ShapePart::operator==(const ShapePart& o) const {
  if (mesh != o.mesh || X_BP.position != o.X_BP.position || X_BP.orientation.coeffs() != o.X_BP.orientation.coeffs()) {
    return false;
  }
  return mesh ? meshFile == o.meshFile && scale == o.scale : size == o.size;
}

bool ShapeSpec::operator==(const ShapeSpec& o) const {
  if (kind != o.kind) return false;
  if (kind == Kind::Box) return size == o.size;
  if (kind == Kind::Compound) return parts == o.parts;
  return meshFile == o.meshFile && scale == o.scale;
}

bool BodySpec::operator==(const BodySpec& o) const {
  return name == o.name && shape == o.shape && X_WB == o.X_WB && mass == o.mass && density == o.density &&
         material == o.material && fixed == o.fixed && color == o.color;
}

bool FrictionPair::operator==(const FrictionPair& o) const {
  return materialA == o.materialA && materialB == o.materialB && mu == o.mu;
}

double SceneSettings::friction(const std::string& a, const std::string& b) const {
  for (const auto& p : frictionPairs) {
    if ((p.materialA == a && p.materialB == b) || (p.materialA == b && p.materialB == a)) return p.mu;
  }
  return defaultFriction;
}

bool SceneSettings::operator==(const SceneSettings& o) const {
  return gravity == o.gravity && defaultFriction == o.defaultFriction && frictionPairs == o.frictionPairs &&
         contactTolerance == o.contactTolerance && penetrationTolerance == o.penetrationTolerance &&
         placementOnFixed == o.placementOnFixed;
}

int SceneSpec::findBody(const std::string& n) const {
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    if (bodies[i].name == n) return static_cast<int>(i);
  }
  return -1;
}

bool SceneSpec::operator==(const SceneSpec& o) const {
  return name == o.name && description == o.description && settings == o.settings && bodies == o.bodies &&
         object == o.object;
}

std::string resolvePath(const std::string& baseDirectory, const std::string& file) {
  if (file.empty() || file.front() == '/' || baseDirectory.empty() || baseDirectory == ".") return file;
  return baseDirectory + "/" + file;
}

void rebaseMeshPaths(std::vector<BodySpec*> bodies, const std::string& oldBaseDirectory,
                     const std::string& newBaseDirectory) {
  namespace fs = std::filesystem;
  const fs::path from = fs::weakly_canonical(fs::absolute(oldBaseDirectory.empty() ? "." : oldBaseDirectory));
  const fs::path to = fs::weakly_canonical(fs::absolute(newBaseDirectory.empty() ? "." : newBaseDirectory));
  if (from == to) return;
  const auto rebase = [&](std::string& file) {
    if (file.empty() || file.front() == '/') return;
    file = fs::weakly_canonical(from / file).lexically_relative(to).generic_string();
  };
  for (BodySpec* b : bodies) {
    if (b->shape.kind == ShapeSpec::Kind::Mesh) rebase(b->shape.meshFile);
    for (ShapePart& part : b->shape.parts) {
      if (part.mesh) rebase(part.meshFile);
    }
  }
}

}  // namespace poise
