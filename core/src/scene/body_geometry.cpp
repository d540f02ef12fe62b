#include "poise/body_geometry.h"

#include <stdexcept>

#include "poise/convex_hull.h"
#include "poise/mesh_import.h"

namespace poise {

std::optional<BodyGeometry> makeBodyGeometry(const BodySpec& body, const std::string& baseDirectory,
                                             Diagnostics& diag, const std::string& diagFile,
                                             const std::string& diagPath) {
  BodyGeometry g;
  g.name = body.name;
  g.fixed = body.fixed;
  g.X_WB = body.X_WB;
  MassProperties unit;  // at density 1
  if (body.shape.kind == ShapeSpec::Kind::Box) {
    g.surface_B = boxMesh(body.shape.size);
    g.hull_B = g.surface_B;
    unit = boxMassProperties(body.shape.size, 1.0);
  } else {
    const std::string resolved = resolvePath(baseDirectory, body.shape.meshFile);
    Diagnostics meshDiag;
    auto imported = importMesh(resolved, meshDiag, diagFile, diagPath + "/shape/file");
    diag.append(meshDiag);
    if (!imported) return std::nullopt;
    g.surface_B = imported->mesh.scaled(body.shape.scale);
    g.hull_B = convexHull(g.surface_B.vertices);
    g.closedSurface = imported->closed;
    unit = meshMassProperties(g.closedSurface ? g.surface_B : g.hull_B, 1.0);
  }
  if (body.mass) {
    g.mass = withMass(unit, *body.mass);
  } else if (body.density) {
    g.mass = withMass(unit, *body.density * unit.volume);
  } else {
    g.mass = unit;  // fixed body without mass: geometry only
    g.mass.mass = 0;
    g.mass.inertia.setZero();
  }
  return g;
}

BodyGeometry compoundBodyGeometry(const std::string& name, const std::vector<std::vector<Eigen::Vector3d>>& parts_B,
                                  const Pose& X_WB, bool fixed, std::optional<double> mass,
                                  std::optional<double> density) {
  if (parts_B.size() < 2) throw std::invalid_argument(name + ": a compound body needs at least two parts");
  BodyGeometry g;
  g.name = name;
  g.fixed = fixed;
  g.X_WB = X_WB;
  std::vector<MassProperties> units;  // at density 1
  std::vector<Eigen::Vector3d> all;
  for (std::size_t i = 0; i < parts_B.size(); ++i) {
    TriangleMesh part;
    try {
      part = convexHull(parts_B[i]);
    } catch (const std::invalid_argument&) {
      throw std::invalid_argument(name + ": part " + std::to_string(i) + " spans no volume (flat or collinear)");
    }
    units.push_back(meshMassProperties(part, 1.0));
    const int offset = static_cast<int>(g.surface_B.vertices.size());
    g.surface_B.vertices.insert(g.surface_B.vertices.end(), part.vertices.begin(), part.vertices.end());
    for (const auto& t : part.triangles) g.surface_B.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
    all.insert(all.end(), part.vertices.begin(), part.vertices.end());
    g.parts_B.push_back(std::move(part));
  }
  g.hull_B = convexHull(all);
  const MassProperties unit = combinedMassProperties(units);
  if (mass) {
    g.mass = withMass(unit, *mass);
  } else if (density) {
    g.mass = withMass(unit, *density * unit.volume);
  } else {
    g.mass = unit;
    g.mass.mass = 0;
    g.mass.inertia.setZero();
  }
  return g;
}

std::vector<BodyGeometry> makeSceneGeometry(const SceneSpec& scene) {
  std::vector<BodyGeometry> out;
  Diagnostics diag;
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    auto g = makeBodyGeometry(scene.bodies[i], scene.baseDirectory, diag, scene.name,
                              "/bodies/" + std::to_string(i));
    if (g) out.push_back(std::move(*g));
  }
  if (diag.hasErrors()) throw InputError(diag);
  return out;
}

Aabb worldBoundingBox(const BodyGeometry& body) {
  return boundingBox(body.surface_B.transformed(body.X_WB.isometry()));
}

}  // namespace poise
