#pragma once
// SceneSpec: the editable description of a scene (what the JSON file holds). compile() turns it into a
// StaticsModel later; nothing here is derived or cached.
#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "poise/base/parameters.h"
#include "poise/geometry/geometry.h"

namespace poise {

/// One convex part of a compound shape, placed in the body frame B: a box (centred at the part's origin)
/// or a mesh, which counts by its convex hull.
struct ShapePart {
  bool mesh = false;
  Eigen::Vector3d size = Eigen::Vector3d::Ones();   ///< box: full size along x, y, z in m
  std::string meshFile;                             ///< mesh: path as written (relative to the scene file)
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();  ///< mesh: per-axis scale applied to the file's vertices
  Pose X_BP;                                        ///< pose of the part in the body frame
  bool operator==(const ShapePart& o) const;
};

/// Shape of a body, in its own frame B (box centred at the origin; mesh vertices as in the file × scale; a
/// compound shape: a rigid union of convex parts that may touch, not overlap).
struct ShapeSpec {
  enum class Kind { Box, Mesh, Compound };
  Kind kind = Kind::Box;
  Eigen::Vector3d size = Eigen::Vector3d::Ones();   ///< box: full size along x, y, z in m
  std::string meshFile;                             ///< mesh: path as written (relative to the scene file)
  Eigen::Vector3d scale = Eigen::Vector3d::Ones();  ///< mesh: per-axis scale applied to the file's vertices
  std::vector<ShapePart> parts;                     ///< compound: its parts (two or more)
  bool operator==(const ShapeSpec& o) const;
};

/// A one-shape body's shape (box or mesh) as a compound part at X_BP, and back (a part's pose not included).
ShapePart partFromShape(const ShapeSpec& shape, const Pose& X_BP = {});
ShapeSpec shapeFromPart(const ShapePart& part);

/// One rigid body.
struct BodySpec {
  std::string name;
  ShapeSpec shape;
  Pose X_WB;                      ///< pose of the body frame in the world (scene) frame
  std::optional<double> mass;     ///< kg; exactly one of mass / density for movable bodies
  std::optional<double> density;  ///< kg/m^3
  std::string material = "default";
  bool fixed = false;
  Eigen::Vector3d color = Eigen::Vector3d(0.7, 0.7, 0.7);  ///< display (sRGB) colour, r, g, b in [0, 1]
  bool operator==(const BodySpec& o) const;
};

/// Friction coefficient for one unordered pair of materials.
struct FrictionPair {
  std::string materialA, materialB;
  double mu = 0.5;
  bool operator==(const FrictionPair& o) const;
};

/// Scene-wide physics settings (defaults and ranges in poise/base/parameters.h).
struct SceneSettings {
  Eigen::Vector3d gravity = Eigen::Vector3d(0, 0, -9.81);  ///< m/s^2
  double defaultFriction = sceneParameter("default_friction").defaultValue;
  std::vector<FrictionPair> frictionPairs;
  double contactTolerance = sceneParameter("contact_tolerance").defaultValue;          ///< m
  double penetrationTolerance = sceneParameter("penetration_tolerance").defaultValue;  ///< m
  bool placementOnFixed = false;  ///< may a placement rest on fixed bodies only?

  /// μ for two materials: the pair's value if listed (either order), else the default.
  double friction(const std::string& a, const std::string& b) const;
  bool operator==(const SceneSettings& o) const;
};

/// A scene: bodies, settings and optionally the object to place.
struct SceneSpec {
  std::string name;
  std::string description;
  SceneSettings settings;
  std::vector<BodySpec> bodies;
  std::optional<BodySpec> object;  ///< the object to place, if the file names one
  std::string baseDirectory;       ///< where relative mesh paths resolve (the file's folder); not saved

  int findBody(const std::string& name) const;  ///< index or -1
  bool operator==(const SceneSpec& o) const;    ///< compares saved content (baseDirectory ignored)
};

/// An object file holds just the object to place (same body form as a scene body).
struct ObjectSpec {
  BodySpec body;
  std::string baseDirectory;
  bool operator==(const ObjectSpec& o) const { return body == o.body; }
};

/// Resolve a mesh path of the spec against a base directory (absolute paths stay as they are).
std::string resolvePath(const std::string& baseDirectory, const std::string& file);

/// Rewrite relative mesh paths so they resolve from `newBaseDirectory` (used when saving elsewhere).
void rebaseMeshPaths(std::vector<BodySpec*> bodies, const std::string& oldBaseDirectory,
                     const std::string& newBaseDirectory);

}  // namespace poise
