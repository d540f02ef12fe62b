#include "poise/scene/body_geometry.h"

#include <cstdio>
#include <limits>
#include <stdexcept>

#include "poise/base/parameters.h"
#include "poise/geometry/convex_hull.h"
#include "poise/geometry/convex_polyhedron.h"
#include "poise/geometry/mesh_import.h"

namespace poise {
namespace {

// how deep two convex parts overlap: the least overlap of their projections over the separating axes
// (both parts' face normals and the cross products of their edges), exact for convex polyhedra; 0 if apart
double overlapDepth(const ConvexPolyhedron& A, const ConvexPolyhedron& B) {
  std::vector<Eigen::Vector3d> axes, edgesA, edgesB;
  const auto edges = [](const ConvexPolyhedron& P, std::vector<Eigen::Vector3d>& out) {
    for (const auto& f : P.faces) {
      for (std::size_t k = 0; k < f.vertices.size(); ++k) {
        out.push_back(P.vertices[f.vertices[(k + 1) % f.vertices.size()]] - P.vertices[f.vertices[k]]);
      }
    }
  };
  for (const auto& f : A.faces) axes.push_back(f.normal);
  for (const auto& f : B.faces) axes.push_back(f.normal);
  edges(A, edgesA);
  edges(B, edgesB);
  for (const auto& a : edgesA) {
    for (const auto& b : edgesB) {
      const Eigen::Vector3d c = a.cross(b);
      if (c.norm() > 1e-9 * a.norm() * b.norm()) axes.push_back(c.normalized());
    }
  }
  double depth = std::numeric_limits<double>::infinity();
  for (const auto& u : axes) {
    double loA = 1e300, hiA = -1e300, loB = 1e300, hiB = -1e300;
    for (const auto& v : A.vertices) loA = std::min(loA, v.dot(u)), hiA = std::max(hiA, v.dot(u));
    for (const auto& v : B.vertices) loB = std::min(loB, v.dot(u)), hiB = std::max(hiB, v.dot(u));
    depth = std::min(depth, std::min(hiA - loB, hiB - loA));
    if (depth <= 0) return 0;
  }
  return depth;
}

// a body's mass properties from those at density 1: by its mass, or its density, or none (a fixed body
// without mass or density: geometry only)
MassProperties bodyMass(const MassProperties& unit, std::optional<double> mass, std::optional<double> density) {
  if (mass) return withMass(unit, *mass);
  if (density) return withMass(unit, *density * unit.volume);
  MassProperties none = unit;
  none.mass = 0;
  none.inertia.setZero();
  return none;
}

// the vertices of a part in the body frame: a box's corners or a mesh's (× scale), placed by the part's pose
std::optional<std::vector<Eigen::Vector3d>> partVertices(const ShapePart& part, const std::string& baseDirectory,
                                                         Diagnostics& diag, const std::string& diagFile,
                                                         const std::string& diagPath) {
  TriangleMesh mesh;
  if (part.mesh) {
    Diagnostics meshDiag;
    auto imported = importMesh(resolvePath(baseDirectory, part.meshFile), meshDiag, diagFile, diagPath + "/file");
    diag.append(meshDiag);
    if (!imported) return std::nullopt;
    mesh = imported->mesh.scaled(part.scale);
  } else {
    mesh = boxMesh(part.size);
  }
  std::vector<Eigen::Vector3d> out;
  for (const auto& v : mesh.vertices) out.push_back(part.X_BP * v);
  return out;
}

// a mesh file of several meshes: one convex part per mesh (each the hull of its vertices, × the body's scale)
std::optional<BodyGeometry> meshPartsGeometry(const BodySpec& body, const MeshImport& imported, const std::string& path,
                                              Diagnostics& diag, const std::string& diagFile,
                                              const std::string& diagPath) {
  std::vector<std::vector<Eigen::Vector3d>> parts;
  for (const auto& vertices : imported.meshVertices) {
    auto& part = parts.emplace_back();
    for (const auto& v : vertices) part.push_back(v.cwiseProduct(body.shape.scale));
  }
  try {
    return compoundBodyGeometry(body.name, parts, body.X_WB, body.fixed, body.mass, body.density);
  } catch (const std::invalid_argument& e) {
    diag.error(diagFile, diagPath + "/shape/file",
               "mesh file \"" + path + "\" holds " + std::to_string(parts.size()) +
                   " meshes, the body's convex parts: " + e.what());
    return std::nullopt;
  }
}

}  // namespace

std::optional<BodyGeometry> makeBodyGeometry(const BodySpec& body, const std::string& baseDirectory, Diagnostics& diag,
                                             const std::string& diagFile, const std::string& diagPath) {
  BodyGeometry g;
  g.name = body.name;
  g.fixed = body.fixed;
  g.X_WB = body.X_WB;
  if (body.shape.kind == ShapeSpec::Kind::Compound) {
    std::vector<std::vector<Eigen::Vector3d>> parts;
    for (std::size_t i = 0; i < body.shape.parts.size(); ++i) {
      auto v = partVertices(body.shape.parts[i], baseDirectory, diag, diagFile,
                            diagPath + "/shape/parts/" + std::to_string(i));
      if (!v) return std::nullopt;
      parts.push_back(std::move(*v));
    }
    try {
      return compoundBodyGeometry(body.name, parts, body.X_WB, body.fixed, body.mass, body.density);
    } catch (const std::invalid_argument& e) {
      diag.error(diagFile, diagPath + "/shape/parts", e.what());
      return std::nullopt;
    }
  }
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
    if (imported->meshVertices.size() >= 2)
      return meshPartsGeometry(body, *imported, resolved, diag, diagFile, diagPath);
    g.surface_B = imported->mesh.scaled(body.shape.scale);
    g.hull_B = convexHull(g.surface_B.vertices);
    g.closedSurface = imported->closed;
    unit = meshMassProperties(g.closedSurface ? g.surface_B : g.hull_B, 1.0);
  }
  g.mass = bodyMass(unit, body.mass, body.density);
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
  // parts may touch, not overlap: an overlap would count its volume twice
  const double tolerance = sceneParameter("penetration_tolerance").defaultValue;
  for (std::size_t i = 0; i < g.parts_B.size(); ++i) {
    for (std::size_t k = i + 1; k < g.parts_B.size(); ++k) {
      const double depth =
          overlapDepth(ConvexPolyhedron::fromConvexMesh(g.parts_B[i]), ConvexPolyhedron::fromConvexMesh(g.parts_B[k]));
      if (depth > tolerance) {
        char text[64];
        std::snprintf(text, sizeof text, "%.4g m", depth);
        throw std::invalid_argument(name + ": parts " + std::to_string(i) + " and " + std::to_string(k) +
                                    " overlap by " + text +
                                    "; parts may touch but not overlap (split them along a plane)");
      }
    }
  }
  g.mass = bodyMass(combinedMassProperties(units), mass, density);
  return g;
}

std::vector<BodyGeometry> makeSceneGeometry(const SceneSpec& scene) {
  std::vector<BodyGeometry> out;
  Diagnostics diag;
  for (std::size_t i = 0; i < scene.bodies.size(); ++i) {
    auto g = makeBodyGeometry(scene.bodies[i], scene.baseDirectory, diag, scene.name, "/bodies/" + std::to_string(i));
    if (g) out.push_back(std::move(*g));
  }
  if (diag.hasErrors()) throw InputError(diag);
  return out;
}

Aabb worldBoundingBox(const BodyGeometry& body) {
  return boundingBox(body.surface_B.transformed(body.X_WB.isometry()));
}

}  // namespace poise
