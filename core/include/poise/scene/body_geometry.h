#pragma once
// Geometry and mass properties of every body of a scene, resolved from the spec (meshes imported).
#include <optional>
#include <string>
#include <vector>

#include "poise/base/diagnostics.h"
#include "poise/geometry/geometry.h"
#include "poise/geometry/mass_properties.h"
#include "poise/scene/scene_spec.h"

namespace poise {

/// One body's shape in its own frame B plus what follows from it.
struct BodyGeometry {
  std::string name;
  bool fixed = false;
  TriangleMesh surface_B;  ///< the surface to draw and sample (box: 12 triangles; mesh: as imported × scale)
  TriangleMesh hull_B;     ///< convex hull: a one-shape body's contact shape, a compound body's outline
  /// a compound body's convex parts (contacts are found part by part); empty for a one-shape body
  std::vector<TriangleMesh> parts_B;
  bool closedSurface = true;
  MassProperties mass;  ///< in frame B; mass = 0 for fixed bodies without mass or density
  Pose X_WB;
};

/// Build the geometry of one body; mesh paths resolve against `baseDirectory`.
/// Problems (unreadable mesh, non-closed mesh) are reported to `diag` at "/bodies/<index>/shape".
std::optional<BodyGeometry> makeBodyGeometry(const BodySpec& body, const std::string& baseDirectory, Diagnostics& diag,
                                             const std::string& diagFile = {}, const std::string& diagPath = {});

/// A rigid union of convex parts (each the convex hull of its vertices, in frame B; parts may touch, not
/// overlap) with a total mass, or a density, or neither (a fixed body). Its surface is the parts' surfaces.
/// Throws std::invalid_argument for fewer than two parts or a part that spans no volume.
BodyGeometry compoundBodyGeometry(const std::string& name, const std::vector<std::vector<Eigen::Vector3d>>& parts_B,
                                  const Pose& X_WB, bool fixed, std::optional<double> mass,
                                  std::optional<double> density);

/// All bodies of a scene, in spec order. Throws InputError listing every problem.
std::vector<BodyGeometry> makeSceneGeometry(const SceneSpec& scene);

/// World-frame bounding box of one body.
Aabb worldBoundingBox(const BodyGeometry& body);

}  // namespace poise
