#pragma once
// StaticsModel: the compiled, immutable physics view of a scene (docs/statics.md): rigid convex bodies in the
// world frame, their mass and centre of mass, and every contact interface as point contacts.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "poise/base/diagnostics.h"
#include "poise/geometry/convex_polyhedron.h"
#include "poise/scene/body_geometry.h"
#include "poise/scene/scene_spec.h"

namespace poise {

struct StaticsBody {
  std::string name;
  bool fixed = false;
  double mass = 0;                                  ///< kg
  Eigen::Vector3d com_W = Eigen::Vector3d::Zero();  ///< centre of mass in the world, m
  ConvexPolyhedron hull_W;                          ///< convex shape in the world frame (a compound body: its outline)
  std::vector<ConvexPolyhedron> parts_W;  ///< a compound body's convex parts in the world; empty: hull_W alone
  /// the convex solids contacts, penetrations and settling meet: the parts, or the hull of a one-shape body
  std::vector<const ConvexPolyhedron*> solids() const;
  std::string material;
  int sceneIndex = -1;  ///< index in SceneSpec::bodies, -1 for an added object
};

/// One point contact of an interface. The force f on body `b` of the interface satisfies f·n >= 0 and the
/// friction cone; body `a` receives −f.
struct PointContact {
  Eigen::Vector3d p_W;  ///< position, m
  Eigen::Vector3d n_W;  ///< unit normal from body a into body b
  double mu = 0.5;
};

/// The contact between two bodies: a polygon, a segment or a point, represented exactly by its vertices.
struct ContactInterface {
  enum class Kind { Point, Segment, Polygon };
  int a = -1, b = -1;  ///< body indices into StaticsModel::bodies
  Kind kind = Kind::Point;
  double gap = 0;  ///< separation of the two surfaces (m), negative when slightly interpenetrating
  std::vector<PointContact> points;
};

/// A penetration deeper than the scene's penetration tolerance.
struct Penetration {
  int a = -1, b = -1;
  double depth = 0;  ///< m
};

struct StaticsModel {
  std::vector<StaticsBody> bodies;
  std::vector<ContactInterface> interfaces;
  std::vector<Penetration> penetrations;
  SceneSettings settings;

  int findBody(const std::string& name) const;
  std::size_t pointContactCount() const;
  std::size_t movableCount() const;
};

/// Builds the model of a scene's bodies (the object, if any, is not included).
StaticsModel compile(const SceneSpec& scene);
/// Builds the model of given geometries (e.g. a scene plus a placed object) with the scene's settings.
StaticsModel compile(const std::vector<BodyGeometry>& bodies, const std::vector<std::string>& materials,
                     const SceneSettings& settings);

/// The scene's interpenetrations deeper than its tolerance as errors of `file` (empty if none): every
/// command that loads a scene refuses them, the same way
Diagnostics interpenetrationErrors(const StaticsModel& model, const std::string& file);

/// One interface between two bodies, or none (also reports deep penetration through `depth`).
/// Exposed for tests; compile() uses it for every pair the broad phase finds.
bool findContact(const ConvexPolyhedron& A, const ConvexPolyhedron& B, double contactTolerance, ContactInterface& out);

/// Adds the contact interface of bodies i and j of `model` and their penetration if it is deeper than the
/// scene's tolerance (the narrow phase of compile()).
void addPairInteractions(StaticsModel& model, int i, int j);

/// Penetration depth of two convex bodies by FCL's signed distance (0 when apart or touching).
double penetrationDepth(const ConvexPolyhedron& A, const ConvexPolyhedron& B);
/// Distance between two convex bodies (FCL's GJK; 0 when they touch or overlap).
double separationDistance(const ConvexPolyhedron& A, const ConvexPolyhedron& B);

}  // namespace poise
