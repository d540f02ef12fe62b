// Poise's corrections of the network's clean estimate after each guided step (beyond the paper;
// docs/model.md): the geometry each needs (GuidanceLoss's support gap, feet and load paths), the corrections
// as classes, and the chain that applies them in their order.
#include "poise/ml/corrections.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "guidance_geometry.h"
#include "poise/geometry/convex_hull.h"

namespace poise::ml {

using internal::planeDistance;

namespace {

// is q outside a face plane of the body other than `face` (over an edge or a corner, not over the face)
bool outsideAnother(const ConvexPlanes& body, const Eigen::Vector3d& q, std::size_t face) {
  for (std::size_t f = 0; f < body.normals.size(); ++f) {
    if (f != face && body.normals[f].dot(q) - body.offsets[f] > 0) return true;
  }
  return false;
}

// how far q can fall straight down (−z) before it enters the convex body, when it enters through an upward
// face; +inf if it misses the body, enters through another face or is inside already
double dropDistance(const ConvexPlanes& body, const Eigen::Vector3d& q) {
  double enter = 0, exit = std::numeric_limits<double>::infinity();
  std::size_t entry = body.normals.size();
  for (std::size_t f = 0; f < body.normals.size(); ++f) {
    const double v = body.normals[f].dot(q) - body.offsets[f], nz = body.normals[f].z();
    if (nz > 1e-9) {
      if (v / nz > enter) enter = v / nz, entry = f;  // below q: the ray meets this plane at s = v / nz
    } else if (nz < -1e-9) {
      exit = std::min(exit, v / nz);
    } else if (v > 0) {
      return std::numeric_limits<double>::infinity();  // a vertical face q is outside of
    }
  }
  if (entry == body.normals.size() || enter > exit || body.normals[entry].z() < kUpwardCos) {
    return std::numeric_limits<double>::infinity();
  }
  return enter;
}

// the point `margin` inside a convex polygon (towards its centroid, no farther) that a point c less than the
// margin inside it (or outside) should move to; none when c lies the margin inside already
std::optional<Eigen::Vector2d> marginTarget(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& c,
                                            double margin) {
  Eigen::Vector2d nearest;
  const double depth = std::max(0.0, insideConvexPolygon(hull, c, &nearest));  // 0 outside
  if (depth >= margin) return std::nullopt;
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  for (const auto& h : hull) centroid += h / static_cast<double>(hull.size());
  const Eigen::Vector2d inward = centroid - nearest;
  const double along = std::min(margin - depth, inward.norm());
  return inward.norm() > 0 ? Eigen::Vector2d(nearest + along * inward.normalized()) : nearest;
}

}  // namespace

double GuidanceLoss::supportGap(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, Eigen::Vector3d& normal) const {
  double gap = std::numeric_limits<double>::infinity();
  normal = Eigen::Vector3d::UnitZ();
  const double gate = options_.contactGate;
  for (const auto& p : objectP_) {
    const Eigen::Vector3d q = R * p + t;
    for (const auto& body : bodies_) {
      // outside (within the gate), the face that attains the signed distance must face upwards and q lie over
      // it; inside, the point's way out is through the nearest upward face (a point near a side face counts
      // too), unless it lies deeper than the gate below it (inside a wall it meets from the side)
      std::size_t face = 0;
      const double sd = planeDistance(body, q, gate, face);
      if (body.normals.empty() || sd > gate) continue;
      double g = sd;
      Eigen::Vector3d n = body.normals[face];
      if (sd <= 0) {
        g = -std::numeric_limits<double>::infinity();
        for (std::size_t f = 0; f < body.normals.size(); ++f) {
          const double v = body.normals[f].dot(q) - body.offsets[f];
          if (body.normals[f].z() >= kUpwardCos && v > g) g = v, n = body.normals[f];
        }
        if (g < -gate) continue;
      } else if (n.z() < kUpwardCos || outsideAnother(body, q, face)) {
        continue;  // beside the body, or over an edge or corner of it rather than its face
      }
      if (g < gap) gap = g, normal = n;
    }
  }
  return gap;
}

Eigen::Vector3d GuidanceLoss::contactMove(const Vector9d& x) const {
  if (options_.contactStep <= 0) return Eigen::Vector3d::Zero();
  const Eigen::Matrix3d R = gramSchmidt(x.segment<3>(3), x.segment<3>(6));
  const Eigen::Vector3d t = x.head<3>();
  Eigen::Vector3d normal;
  const double gap = supportGap(R, t, normal);
  if (!(std::abs(gap) <= options_.contactGate)) {
    // nothing within the gate: the drop onto the first upward face straight below, if on
    if (!(options_.dropGate > 0)) return Eigen::Vector3d::Zero();
    double drop = std::numeric_limits<double>::infinity();
    for (const auto& p : objectP_) {
      for (const auto& body : bodies_) drop = std::min(drop, dropDistance(body, R * p + t));
    }
    if (!(drop <= options_.dropGate)) return Eigen::Vector3d::Zero();
    return options_.contactStep * (options_.contactTarget - drop) * Eigen::Vector3d::UnitZ();
  }
  return options_.contactStep * (options_.contactTarget - gap) * normal;
}

Eigen::Matrix3d GuidanceLoss::levelTurn(const Vector9d& x) const {
  if (options_.levelStep <= 0) return Eigen::Matrix3d::Identity();
  const Eigen::Matrix3d R = gramSchmidt(x.segment<3>(3), x.segment<3>(6));
  Eigen::Vector3d normal;
  if (!(std::abs(supportGap(R, x.head<3>(), normal)) <= options_.contactGate)) return Eigen::Matrix3d::Identity();
  // the object's cloud normal facing the support most squarely, and the turn that makes it face it exactly
  double facing = -2;
  Eigen::Vector3d m = -normal;
  for (const auto& n_O : objectN_) {
    const Eigen::Vector3d w = R * n_O;
    if (-w.dot(normal) > facing) facing = -w.dot(normal), m = w;
  }
  const double angle = std::acos(std::clamp(facing, -1.0, 1.0));
  const Eigen::Vector3d axis = m.cross(-normal);
  if (!(angle > 0) || angle > options_.levelMaxDegrees * M_PI / 180 || axis.norm() == 0) {
    return Eigen::Matrix3d::Identity();
  }
  return Eigen::AngleAxisd(options_.levelStep * angle, axis.normalized()).toRotationMatrix();
}

Eigen::Vector2d GuidanceLoss::feet(const Vector9d& x, std::vector<Eigen::Vector2d>& at, std::vector<int>& solid) const {
  const Eigen::Matrix3d R = gramSchmidt(x.segment<3>(3), x.segment<3>(6));
  const Eigen::Vector3d t = x.head<3>();
  at.clear();
  solid.clear();
  for (const auto& p : objectP_) {
    const Eigen::Vector3d q = R * p + t;
    for (std::size_t b = 0; b < bodies_.size(); ++b) {
      const ConvexPlanes& body = bodies_[b];
      std::size_t face = 0;
      const double sd = planeDistance(body, q, options_.supportBand, face);
      if (body.normals.empty() || sd > options_.supportBand || sd < -options_.contactGate ||
          body.normals[face].z() < kUpwardCos) {
        continue;
      }
      at.push_back(q.head<2>());
      solid.push_back(static_cast<int>(b));
      break;
    }
  }
  return (R * objectCom_O_ + t).head<2>();
}

Eigen::Vector3d GuidanceLoss::supportMove(const Vector9d& x) const {
  if (options_.supportStep <= 0) return Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector2d> at;
  std::vector<int> solid;
  const Eigen::Vector2d com = feet(x, at, solid);
  if (at.empty()) return Eigen::Vector3d::Zero();
  const std::optional<Eigen::Vector2d> target = marginTarget(convexHull2d(std::move(at)), com, options_.supportMargin);
  if (!target) return Eigen::Vector3d::Zero();
  const Eigen::Vector2d move = *target - com;
  if (!(move.norm() <= options_.supportGate)) return Eigen::Vector3d::Zero();
  return options_.supportStep * Eigen::Vector3d(move.x(), move.y(), 0);
}

// The body most of the feet rest on, then the bodies under it while each rests on one (as LoadBody's chain):
// the first whose load with the object has its centre of mass c less than the margin inside its support moves
// the object by (c* − c)(M + m_O)/m_O, c* the point the margin inside
Eigen::Vector3d GuidanceLoss::loadMove(const Vector9d& x) const {
  if (options_.loadStep <= 0 || !(loads_.objectMass > 0)) return Eigen::Vector3d::Zero();
  std::vector<Eigen::Vector2d> at;
  std::vector<int> solid;
  const Eigen::Vector2d com = feet(x, at, solid);
  std::vector<int> count(loads_.bodies.size(), 0);
  for (const auto s : solid) {
    const auto su = static_cast<std::size_t>(s);
    if (su < loads_.solidBody.size()) ++count[static_cast<std::size_t>(loads_.solidBody[su])];
  }
  const auto top = std::max_element(count.begin(), count.end());
  if (top == count.end() || *top == 0) return Eigen::Vector3d::Zero();
  const double mO = loads_.objectMass;
  const std::size_t n = loads_.bodies.size();
  for (auto k = static_cast<std::size_t>(top - count.begin()), links = std::size_t{0}; links <= n; ++links) {
    const LoadBody& b = loads_.bodies[k];
    if (b.fixed || b.support.empty()) break;
    const double M = b.loadMass + mO;
    const Eigen::Vector2d c = (b.loadMass * b.loadCom_W.head<2>() + mO * com) / M;
    if (const auto target = marginTarget(b.support, c, options_.loadMargin)) {
      const Eigen::Vector2d move = (*target - c) * (M / mO);
      return options_.loadStep * Eigen::Vector3d(move.x(), move.y(), 0);
    }
    if (b.supporters.size() != 1) break;
    k = static_cast<std::size_t>(b.supporters.front());
  }
  return Eigen::Vector3d::Zero();
}

namespace {

using internal::inMetres;

// a correction that moves the position by what one of the loss's geometric queries says (contact, support,
// load): `move` in metres, applied in normalised units
class MoveCorrection final : public Correction {
 public:
  using Move = Eigen::Vector3d (GuidanceLoss::*)(const Vector9d&) const;
  MoveCorrection(const GuidanceLoss& loss, Move move, const char* key, bool horizontal)
      : loss_(loss), move_(move), key_(key), horizontal_(horizontal) {}
  const char* key() const override { return key_; }
  bool horizontal() const override { return horizontal_; }
  bool apply(Vector9d& v, double scale) const override {
    const Eigen::Vector3d move = (loss_.*move_)(inMetres(v, scale));
    v.head<3>() += move / scale;
    return !move.isZero();
  }

 private:
  const GuidanceLoss& loss_;
  Move move_;
  const char* key_;
  bool horizontal_;
};

// the level step: turned flat onto its support, then brought onto it again
class LevelCorrection final : public Correction {
 public:
  explicit LevelCorrection(const GuidanceLoss& loss) : loss_(loss) {}
  const char* key() const override { return "level_step"; }
  bool apply(Vector9d& v, double scale) const override {
    const Eigen::Matrix3d turn = loss_.levelTurn(inMetres(v, scale));
    if (turn.isIdentity()) return false;
    const Eigen::Matrix3d R = turn * gramSchmidt(v.segment<3>(3), v.segment<3>(6));
    v.segment<3>(3) = R.col(0);
    v.segment<3>(6) = R.col(1);
    v.head<3>() += loss_.contactMove(inMetres(v, scale)) / scale;
    return true;
  }

 private:
  const GuidanceLoss& loss_;
};

}  // namespace

CorrectionChain::CorrectionChain(const GuidanceLoss& loss, const GuidanceOptions& o) : loss_(&loss) {
  // the contact step (and the drop): onto the upward face below, by contactStep of the gap
  if (o.contactStep > 0) {
    steps_.push_back(std::make_unique<MoveCorrection>(loss, &GuidanceLoss::contactMove, "contact_step", false));
  }
  if (o.levelStep > 0) steps_.push_back(std::make_unique<LevelCorrection>(loss));
  // the support step: the centre of mass over the object's feet
  if (o.supportStep > 0) {
    steps_.push_back(std::make_unique<MoveCorrection>(loss, &GuidanceLoss::supportMove, "support_step", true));
  }
  // the load step: what each body under the object carries, over that body's support
  if (o.loadStep > 0) {
    steps_.push_back(std::make_unique<MoveCorrection>(loss, &GuidanceLoss::loadMove, "load_step", true));
  }
}

CorrectionChain::~CorrectionChain() = default;
CorrectionChain::CorrectionChain(CorrectionChain&&) noexcept = default;

void CorrectionChain::apply(Vector9d& v, double scale) const {
  bool movedSideways = false;
  for (std::size_t i = 0; i < steps_.size(); ++i) {
    const bool moved = steps_[i]->apply(v, scale);
    if (!steps_[i]->horizontal()) continue;
    movedSideways = movedSideways || moved;
    const bool lastOfRun = i + 1 == steps_.size() || !steps_[i + 1]->horizontal();
    if (lastOfRun && movedSideways) v.head<3>() += loss_->contactMove(inMetres(v, scale)) / scale;
    if (lastOfRun) movedSideways = false;
  }
}

std::vector<std::string> CorrectionChain::keys() const {
  std::vector<std::string> out;
  for (const auto& c : steps_) out.push_back(c->key());
  return out;
}

}  // namespace poise::ml
