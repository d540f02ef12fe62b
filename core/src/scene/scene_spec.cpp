#include "poise/scene_spec.h"

#include <filesystem>

namespace poise {

bool ShapeSpec::operator==(const ShapeSpec& o) const {
  if (kind != o.kind) return false;
  if (kind == Kind::Box) return size == o.size;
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
  for (BodySpec* b : bodies) {
    if (b->shape.kind != ShapeSpec::Kind::Mesh || b->shape.meshFile.empty() || b->shape.meshFile.front() == '/') {
      continue;
    }
    b->shape.meshFile = fs::weakly_canonical(from / b->shape.meshFile).lexically_relative(to).generic_string();
  }
}

}  // namespace poise
