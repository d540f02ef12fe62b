// compile(): bodies as convex polyhedra in the world, contact interfaces, penetrations (docs/statics.md).
#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "poise/geometry/convex_hull.h"
#include "poise/statics/statics_model.h"

namespace poise {
namespace {

using Vec2 = Eigen::Vector2d;

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// counter-clockwise convex hull; points within eps of each other merged, turns of at most eps² dropped
std::vector<Vec2> hull2d(std::vector<Vec2> pts, double eps) {
  std::sort(pts.begin(), pts.end(),
            [](const Vec2& a, const Vec2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  pts.erase(std::unique(pts.begin(), pts.end(), [&](const Vec2& a, const Vec2& b) { return (a - b).norm() < eps; }),
            pts.end());
  return convexHull2d(std::move(pts), eps * eps);
}

// Sutherland–Hodgman: subject polygon (any convex, or a segment/point as a degenerate polygon) clipped
// by a convex counter-clockwise polygon
std::vector<Vec2> clipConvex(std::vector<Vec2> subject, const std::vector<Vec2>& clip, double eps) {
  for (std::size_t e = 0; e < clip.size() && !subject.empty(); ++e) {
    const Vec2 &a = clip[e], &b = clip[(e + 1) % clip.size()];
    const Vec2 edge = (b - a).normalized();
    auto side = [&](const Vec2& p) { return cross2(edge, p - a); };  // >= 0 inside
    std::vector<Vec2> out;
    const std::size_t n = subject.size();
    if (n == 1) {
      if (side(subject[0]) >= -eps) out.push_back(subject[0]);
    } else if (n == 2) {
      const double s0 = side(subject[0]), s1 = side(subject[1]);
      if (s0 >= -eps && s1 >= -eps) {
        out = subject;
      } else if (s0 >= -eps || s1 >= -eps) {
        const Vec2 x = subject[0] + (subject[1] - subject[0]) * (s0 / (s0 - s1));
        out = s0 >= -eps ? std::vector<Vec2>{subject[0], x} : std::vector<Vec2>{x, subject[1]};
      }
    } else {
      for (std::size_t i = 0; i < n; ++i) {
        const Vec2& p = subject[i];
        const Vec2& q = subject[(i + 1) % n];
        const double sp = side(p), sq = side(q);
        if (sp >= -eps) out.push_back(p);
        if ((sp >= -eps) != (sq >= -eps)) out.push_back(p + (q - p) * (sp / (sp - sq)));
      }
    }
    subject = std::move(out);
  }
  return subject;
}

std::shared_ptr<fcl::Convexd> toFcl(const ConvexPolyhedron& p) {
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>(p.vertices.begin(), p.vertices.end());
  auto faces = std::make_shared<std::vector<int>>();
  for (const auto& f : p.faces) {
    faces->push_back(static_cast<int>(f.vertices.size()));
    faces->insert(faces->end(), f.vertices.begin(), f.vertices.end());
  }
  return std::make_shared<fcl::Convexd>(vertices, static_cast<int>(p.faces.size()), faces);
}

// a collision object whose broad-phase box is grown by the contact tolerance
struct GrownObject : fcl::CollisionObjectd {
  GrownObject(const std::shared_ptr<fcl::CollisionGeometryd>& geometry, double grow) : fcl::CollisionObjectd(geometry) {
    computeAABB();
    aabb.min_ -= fcl::Vector3d::Constant(grow);
    aabb.max_ += fcl::Vector3d::Constant(grow);
  }
};

}  // namespace

bool findContact(const ConvexPolyhedron& A, const ConvexPolyhedron& B, double contactTolerance, ContactInterface& out) {
  // the face (of either body) whose plane separates the bodies best: the contact's reference plane
  double best = -std::numeric_limits<double>::infinity();
  const ConvexPolyhedron* ref = nullptr;
  const ConvexPolyhedron* inc = nullptr;
  std::size_t refFace = 0;
  bool refIsA = true;
  auto scan = [&](const ConvexPolyhedron& R, const ConvexPolyhedron& I, bool isA) {
    for (std::size_t f = 0; f < R.faces.size(); ++f) {
      double s = std::numeric_limits<double>::infinity();
      for (const auto& v : I.vertices) s = std::min(s, R.planeDistance(f, v));
      if (s > best + 1e-12) {
        best = s;
        ref = &R;
        inc = &I;
        refFace = f;
        refIsA = isA;
      }
    }
  };
  scan(A, B, true);
  scan(B, A, false);
  if (!ref || best > contactTolerance || best < -contactTolerance) return false;

  const PolygonFace& face = ref->faces[refFace];
  const Eigen::Vector3d n = face.normal;
  const Eigen::Vector3d o = ref->vertices[face.vertices.front()];
  const Eigen::Vector3d t1 = (ref->vertices[face.vertices[1]] - o).normalized();
  const Eigen::Vector3d t2 = n.cross(t1);
  auto to2d = [&](const Eigen::Vector3d& p) { return Vec2((p - o).dot(t1), (p - o).dot(t2)); };
  const double scale = std::max(1.0, ref->bounds().size().norm());
  const double eps = 1e-9 * scale;

  std::vector<Vec2> clip;
  for (int v : face.vertices) clip.push_back(to2d(ref->vertices[v]));
  // the incident body's supporting feature: its vertices within the tolerance of the reference plane
  std::vector<Vec2> feature;
  for (const auto& v : inc->vertices) {
    if (ref->planeDistance(refFace, v) <= best + contactTolerance) feature.push_back(to2d(v));
  }
  const std::vector<Vec2> region = clipConvex(hull2d(feature, eps), clip, eps);
  const std::vector<Vec2> corners = hull2d(region, eps);
  if (corners.empty()) return false;

  out = ContactInterface{};
  out.a = refIsA ? 0 : 1;  // caller maps to body indices
  out.b = refIsA ? 1 : 0;
  out.gap = best;
  out.kind = corners.size() == 1   ? ContactInterface::Kind::Point
             : corners.size() == 2 ? ContactInterface::Kind::Segment
                                   : ContactInterface::Kind::Polygon;
  for (const auto& c : corners) out.points.push_back({o + c.x() * t1 + c.y() * t2, n, 0.0});
  return true;
}

// overlap along the face normals of both bodies: an upper bound of the penetration depth
static double faceAxisOverlap(const ConvexPolyhedron& A, const ConvexPolyhedron& B) {
  double depth = std::numeric_limits<double>::infinity();
  for (const auto& pair : {std::make_pair(&A, &B), std::make_pair(&B, &A)}) {
    for (std::size_t f = 0; f < pair.first->faces.size(); ++f) {
      double s = std::numeric_limits<double>::infinity();
      for (const auto& v : pair.second->vertices) s = std::min(s, pair.first->planeDistance(f, v));
      depth = std::min(depth, -s);
    }
  }
  return std::max(0.0, depth);
}

double penetrationDepth(const ConvexPolyhedron& A, const ConvexPolyhedron& B) {
  const auto a = toFcl(A), b = toFcl(B);
  const auto I = fcl::Transform3d::Identity();
  // libccd's EPA gives the exact depth but throws on degenerate (e.g. face-on) configurations; then the
  // face-axis overlap is used (exact for face contacts, an upper bound otherwise). FCL's own GJK solver has
  // no signed distance for Convex pairs (it asserts), so it is no fallback.
  try {
    fcl::DistanceRequestd request;
    request.enable_signed_distance = true;
    request.gjk_solver_type = fcl::GST_LIBCCD;
    fcl::DistanceResultd result;
    fcl::distance(a.get(), I, b.get(), I, request, result);
    if (std::isfinite(result.min_distance)) return std::max(0.0, -result.min_distance);
  } catch (const std::exception&) {
  }
  return faceAxisOverlap(A, B);
}

double separationDistance(const ConvexPolyhedron& A, const ConvexPolyhedron& B) {
  const auto a = toFcl(A), b = toFcl(B);
  const auto I = fcl::Transform3d::Identity();
  fcl::DistanceRequestd request;
  request.gjk_solver_type = fcl::GST_LIBCCD;
  fcl::DistanceResultd result;
  try {
    fcl::distance(a.get(), I, b.get(), I, request, result);
  } catch (const std::exception&) {
    return 0;  // the solver failed (degenerate pair): report contact rather than a made-up distance
  }
  return std::isfinite(result.min_distance) ? std::max(0.0, result.min_distance) : 0.0;
}

void addPairInteractions(StaticsModel& model, int i, int j) {
  const StaticsBody& A = model.bodies[static_cast<std::size_t>(i)];
  const StaticsBody& B = model.bodies[static_cast<std::size_t>(j)];
  if (A.fixed && B.fixed) return;
  const SceneSettings& settings = model.settings;
  // contacts and penetrations solid by solid; one interface per touching pair
  const double mu = settings.friction(A.material, B.material);
  double deepest = 0;
  for (const ConvexPolyhedron* pa : A.solids()) {
    for (const ConvexPolyhedron* pb : B.solids()) {
      ContactInterface c;
      if (findContact(*pa, *pb, settings.contactTolerance, c)) {
        c.a = c.a == 0 ? i : j;
        c.b = c.b == 1 ? j : i;
        for (auto& p : c.points) p.mu = mu;
        model.interfaces.push_back(std::move(c));
      }
      // the face-axis overlap bounds the depth from above: ask FCL only when it may exceed the tolerance
      if (faceAxisOverlap(*pa, *pb) > settings.penetrationTolerance)
        deepest = std::max(deepest, penetrationDepth(*pa, *pb));
    }
  }
  if (deepest > settings.penetrationTolerance) model.penetrations.push_back({i, j, deepest});
}

std::vector<const ConvexPolyhedron*> StaticsBody::solids() const {
  std::vector<const ConvexPolyhedron*> out;
  if (parts_W.empty()) out.push_back(&hull_W);
  for (const auto& p : parts_W) out.push_back(&p);
  return out;
}

int StaticsModel::findBody(const std::string& name) const {
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    if (bodies[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

std::size_t StaticsModel::pointContactCount() const {
  std::size_t n = 0;
  for (const auto& c : interfaces) n += c.points.size();
  return n;
}

std::size_t StaticsModel::movableCount() const {
  return static_cast<std::size_t>(
      std::count_if(bodies.begin(), bodies.end(), [](const StaticsBody& b) { return !b.fixed; }));
}

StaticsModel compile(const std::vector<BodyGeometry>& geometry, const std::vector<std::string>& materials,
                     const SceneSettings& settings) {
  StaticsModel model;
  model.settings = settings;
  for (std::size_t i = 0; i < geometry.size(); ++i) {
    const BodyGeometry& g = geometry[i];
    StaticsBody b;
    b.name = g.name;
    b.fixed = g.fixed;
    b.mass = g.mass.mass;
    b.com_W = g.X_WB * g.mass.centerOfMass;
    b.hull_W = ConvexPolyhedron::fromConvexMesh(g.hull_B).transformed(g.X_WB.isometry());
    for (const auto& part : g.parts_B) {
      b.parts_W.push_back(ConvexPolyhedron::fromConvexMesh(part).transformed(g.X_WB.isometry()));
    }
    b.material = i < materials.size() ? materials[i] : "default";
    b.sceneIndex = static_cast<int>(i);
    model.bodies.push_back(std::move(b));
  }

  // broad phase: FCL's dynamic AABB tree over AABBs grown by the contact tolerance
  std::vector<std::unique_ptr<GrownObject>> objects;
  fcl::DynamicAABBTreeCollisionManagerd manager;
  for (std::size_t i = 0; i < model.bodies.size(); ++i) {
    auto obj = std::make_unique<GrownObject>(toFcl(model.bodies[i].hull_W), settings.contactTolerance);
    obj->setUserData(reinterpret_cast<void*>(i));
    manager.registerObject(obj.get());
    objects.push_back(std::move(obj));
  }
  manager.setup();
  std::vector<std::pair<int, int>> pairs;
  manager.collide(&pairs, [](fcl::CollisionObjectd* o1, fcl::CollisionObjectd* o2, void* data) {
    auto* out = static_cast<std::vector<std::pair<int, int>>*>(data);
    int i = static_cast<int>(reinterpret_cast<std::size_t>(o1->getUserData()));
    int j = static_cast<int>(reinterpret_cast<std::size_t>(o2->getUserData()));
    out->emplace_back(std::min(i, j), std::max(i, j));
    return false;
  });
  std::sort(pairs.begin(), pairs.end());  // deterministic order whatever the tree did

  for (const auto& [i, j] : pairs) addPairInteractions(model, i, j);
  return model;
}

StaticsModel compile(const SceneSpec& scene) {
  std::vector<std::string> materials;
  for (const auto& b : scene.bodies) materials.push_back(b.material);
  return compile(makeSceneGeometry(scene), materials, scene.settings);
}

Diagnostics interpenetrationErrors(const StaticsModel& model, const std::string& file) {
  Diagnostics d;
  for (const auto& p : model.penetrations) {
    char depth[64];
    std::snprintf(depth, sizeof depth, "%.4g m (penetration_tolerance %.4g m)", p.depth,
                  model.settings.penetrationTolerance);
    d.error(file, "",
            "bodies \"" + model.bodies[static_cast<std::size_t>(p.a)].name + "\" and \"" +
                model.bodies[static_cast<std::size_t>(p.b)].name + "\" interpenetrate by " + depth +
                "; move them apart");
  }
  return d;
}

}  // namespace poise
