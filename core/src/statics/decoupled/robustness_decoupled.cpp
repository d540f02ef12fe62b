// Engine 2 (docs/statics.md): R = min(R_slip, R_topple) from the minimum-norm forces, closed-form slip
// capacities, a max-flow over the interface graph and the prepared toppling candidates.
#include "poise/statics/robustness_decoupled.h"
#include "statics/decoupled/building_blocks.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "statics/decoupled/decoupled_topple.h"
#include "statics/equilibrium_certificate.h"

namespace poise {

struct DecoupledEngine::Prepared {
  std::shared_ptr<const StaticsModel> model;
  DecoupledOptions options;
  bool unstable = false;
  std::vector<Eigen::Vector3d> forces;    ///< minimum-norm, per flat point contact
  std::vector<std::size_t> firstContact;  ///< per interface: flat index of its first point contact
  // slip graph: node per movable body, one node for all fixed bodies; two arcs per interface
  std::vector<int> node;  ///< per body
  int fixedNode = 0;
  FlowNetwork network;                          ///< capacities filled per query
  std::vector<int> arcInterface;                ///< per arc: interface index
  std::vector<double> arcSign;                  ///< per arc: +1 if it pushes body b of the interface (d = +e)
  std::vector<detail::ToppleSet> topple;        ///< per body (empty for fixed bodies)
  std::vector<detail::RotationPlane> rotation;  ///< per body: its own cut, for rotational slip
  bool truncated = false;
  std::shared_ptr<const detail::CarriedLoads> carried;  ///< with a check: the loads of the calibration pushes
};

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

DecoupledEngine::DecoupledEngine(const StaticsModel& model, const DecoupledOptions& options) {
  auto p = std::make_shared<Prepared>();
  p->model = std::make_shared<const StaticsModel>(model);
  p->options = options;
  const StaticsModel& m = *p->model;
  // the same stability verdict as the LP engine: no equilibrium inside the pyramids → unstable
  const MinimumNormForces base = minimumNormForces(m, options.pyramid);
  p->unstable = !base.feasible || !checkStability(m, options.pyramid).stable;
  p->forces = base.forces;
  if (p->forces.size() != m.pointContactCount()) p->forces.assign(m.pointContactCount(), Eigen::Vector3d::Zero());
  p->firstContact = detail::firstContactIndices(m);
  p->node.assign(m.bodies.size(), -1);
  int nodes = 0;
  for (std::size_t i = 0; i < m.bodies.size(); ++i) {
    if (!m.bodies[i].fixed) p->node[i] = nodes++;
  }
  p->fixedNode = nodes++;
  for (std::size_t i = 0; i < m.bodies.size(); ++i) {
    if (m.bodies[i].fixed) p->node[i] = p->fixedNode;
  }
  p->network.nodes = nodes;
  for (std::size_t i = 0; i < m.interfaces.size(); ++i) {
    const int a = p->node[static_cast<std::size_t>(m.interfaces[i].a)],
              b = p->node[static_cast<std::size_t>(m.interfaces[i].b)];
    if (a == b) continue;  // between two fixed bodies
    // a → b: a pushes b along e, the force on b grows by +e; b → a: it grows by −e
    p->network.arcs.push_back({a, b, 0.0});
    p->arcInterface.push_back(static_cast<int>(i));
    p->arcSign.push_back(1.0);
    p->network.arcs.push_back({b, a, 0.0});
    p->arcInterface.push_back(static_cast<int>(i));
    p->arcSign.push_back(-1.0);
  }
  p->topple.resize(m.bodies.size());
  if (!p->unstable) {
    const detail::ContactGraph graph(m, p->forces);
    for (std::size_t i = 0; i < m.bodies.size(); ++i) {
      if (m.bodies[i].fixed) continue;
      p->topple[i] = detail::prepareToppling(graph, static_cast<int>(i), options.maxGroupsPerBody);
      p->truncated = p->truncated || p->topple[i].truncated;
    }
    if (options.linkages) detail::prepareLinkages(graph, p->topple);
    p->rotation.resize(m.bodies.size());
    for (std::size_t i = 0; i < m.bodies.size(); ++i) {
      if (m.bodies[i].fixed || !options.rotationalSlip) continue;
      const int self = static_cast<int>(i);
      p->rotation[i] = detail::prepareRotationPlane(detail::contactsBetween(
          m, p->forces, p->firstContact, [&](int b) { return b == self; }, [&](int b) { return b != self; }));
    }
  }
  if (!p->unstable && options.check != DecoupledOptions::Check::Off) {
    p->carried = std::make_shared<const detail::CarriedLoads>(p->model, options.pyramid);
  }
  prepared_ = std::move(p);
}

DecoupledEngine::DecoupledEngine(std::shared_ptr<const Prepared> prepared) : prepared_(std::move(prepared)) {}

DecoupledEngine::~DecoupledEngine() = default;

std::unique_ptr<RobustnessEngine> DecoupledEngine::clone() const {
  return std::unique_ptr<RobustnessEngine>(new DecoupledEngine(prepared_));
}

std::string DecoupledEngine::name() const { return prepared_->options.linkages ? "decoupled" : "decoupled-paper"; }

const std::vector<Eigen::Vector3d>& DecoupledEngine::baseForces() const { return prepared_->forces; }

std::size_t DecoupledEngine::toppleCandidates(int body) const {
  return prepared_->topple.at(static_cast<std::size_t>(body)).candidates.size();
}

std::size_t DecoupledEngine::linkageCandidates(int body) const {
  return prepared_->topple.at(static_cast<std::size_t>(body)).linkages.size();
}

bool DecoupledEngine::groupsTruncated() const { return prepared_->truncated; }

std::size_t DecoupledEngine::certificateCount() const { return prepared_->carried ? prepared_->carried->count() : 0; }

// the value against the kept equilibria: proven within the slack (raised to a larger proven bound), or
// flagged, or solved by the LP
void DecoupledEngine::check(const RobustnessQuery& q, DecoupledExplanation* out) {
  const Prepared& p = *prepared_;
  RobustnessResult& r = out->result;
  out->unchecked = r.value;
  if (!hull_) hull_ = std::make_unique<detail::LoadHull>(p.carried);
  out->provenLowerBound = hull_->lowerBound(*p.model, q);
  const double proven = std::max(out->provenLowerBound, 0.0);  // R ≥ 0 on a scene that stands
  if (proven >= r.value / (1 + kCertifiedSlack)) {             // +inf proven certifies anything; a +inf value needs it
    r.certainty = RobustnessResult::Certainty::Certified;
    if (proven > r.value * (1 + 1e-9)) {  // not for the rounding of an equal value
      r.value = proven;
      r.mode = std::isfinite(proven) ? "proven equilibrium" : "";
    }
    return;
  }
  if (p.options.check == DecoupledOptions::Check::Flag) {
    r.certainty = RobustnessResult::Certainty::Uncertified;
    return;
  }
  if (!fallback_) fallback_ = std::make_unique<detail::RobustnessLp>(*p.model, p.options.pyramid);
  r.value = fallback_->solve(q);
  r.mode = "lp";
  r.certainty = RobustnessResult::Certainty::Exact;
}

void DecoupledEngine::slip(const RobustnessQuery& q, DecoupledExplanation* out) {
  const Prepared& p = *prepared_;
  const StaticsModel& m = *p.model;
  FlowNetwork network = p.network;
  for (std::size_t k = 0; k < network.arcs.size(); ++k) {
    const int i = p.arcInterface[k];
    const ContactInterface& iface = m.interfaces[static_cast<std::size_t>(i)];
    const Eigen::Vector3d d = p.arcSign[k] * q.e_W;
    double capacity = 0;
    for (std::size_t j = 0; j < iface.points.size() && std::isfinite(capacity); ++j) {
      const PointContact& c = iface.points[j];
      capacity += slipCapacity(p.forces[p.firstContact[static_cast<std::size_t>(i)] + j], d, c.n_W, c.mu);
    }
    network.arcs[k].capacity = capacity;
  }
  const MinCut cut = maxFlowMinCut(network, p.node[static_cast<std::size_t>(q.body)], p.fixedNode);
  out->slip = cut.flow;
  if (std::isinf(cut.flow)) return;
  for (std::size_t i = 0; i < m.bodies.size(); ++i) {
    if (!m.bodies[i].fixed && cut.sourceSide[static_cast<std::size_t>(p.node[i])])
      out->slipBodies.push_back(static_cast<int>(i));
  }
  for (int arc : cut.cutArcs) {
    const int i = p.arcInterface[static_cast<std::size_t>(arc)];
    if (out->slidingInterfaces.empty() || out->slidingInterfaces.back() != i) out->slidingInterfaces.push_back(i);
  }
}

// toppling: resisting torque / moment of the push about the axis, over every unblocked candidate, and
// resisting power / power of the push over the four-bar linkages (q's direction is a unit vector)
void DecoupledEngine::topple(const RobustnessQuery& q, DecoupledExplanation* out) const {
  const Prepared& p = *prepared_;
  out->topple = kInf;
  const detail::ToppleSet& set = p.topple[static_cast<std::size_t>(q.body)];
  const detail::ToppleCandidate* best = nullptr;
  for (const auto& c : set.candidates) {
    const double arm = c.u.dot((q.p_W - c.o).cross(q.e_W));
    if (arm <= 1e-12) continue;  // the push does not drive this rotation
    // a twist: the push's part along the axis presses the group onto one side of its cut (or lifts it off
    // its only side), and that side's friction grows (or shrinks) with its normal forces, F·(−e·a) / N of
    // them per newton
    double pressing = 0;
    if (p.options.pressedTwist) {
      const detail::ToppleCandidate::TwistSide* side = nullptr;
      for (const auto& s : c.twistSides) {
        if (s.into.dot(q.e_W) < 0) side = &s;  // pressed onto this side
      }
      if (!side && c.twistSides.size() == 1) side = &c.twistSides.front();  // lifted off its only side
      if (side && side->normalForce > 0) pressing = side->into.dot(q.e_W) * side->friction / side->normalForce;
    }
    if (arm + pressing <= 1e-12) continue;  // pressed harder than it is driven: this twist never starts
    const double r = c.resist / (arm + pressing);
    if (r < out->topple) {
      out->topple = r;
      best = &c;
    }
  }
  const detail::LinkageCandidate* bestLinkage = nullptr;
  for (const auto& c : set.linkages) {
    const double arm = q.e_W.dot(c.pushed.at(q.p_W));  // power of the unit push
    if (arm <= 1e-12) continue;
    const double r = c.resist / arm;
    if (r < out->topple) {
      out->topple = r;
      bestLinkage = &c;
    }
  }
  if (bestLinkage) {
    out->toppleBodies = bestLinkage->bodies;
    const detail::Twist& t = bestLinkage->pushed;
    // the pushed body's own axis, the points whose velocity is along ω (the fastest rate is 1 rad/s, so
    // a smaller ω is a translation)
    if (t.omega.norm() > 1e-12) {
      out->axisPoint = t.ref + t.omega.cross(t.v) / t.omega.squaredNorm();
      out->axisDirection = t.omega.normalized();
    }
    out->axisKind = "four-bar linkage";
    out->slidingContacts = bestLinkage->sliding;
    out->draggingContacts = bestLinkage->dragging;
  } else if (best) {
    out->toppleBodies = set.groups[static_cast<std::size_t>(best->group)];
    out->axisPoint = best->o;
    out->axisDirection = best->u;
    out->axisKind = best->normalAxis ? "normal" : "hull edge";
    out->slidingContacts = best->sliding;
    out->draggingContacts = best->dragging;
  }
}

// the pushed body alone, and the group the translation cut moves, each turning on its own cut
void DecoupledEngine::rotationalSlip(const RobustnessQuery& q, DecoupledExplanation* out) const {
  const Prepared& p = *prepared_;
  const StaticsModel& m = *p.model;
  out->rotation = kInf;
  if (p.options.rotationalSlip) {
    const auto consider = [&](const detail::RotationPlane& plane, const std::vector<int>& group) {
      const detail::RotationalSlip r = detail::rotationalSlip(plane, q.p_W, q.e_W);
      if (r.value < out->rotation) {
        out->rotation = r.value;
        out->rotationBodies = group;
        out->rotationCentre = r.centre;
        out->rotationAxis = r.axis;
      }
    };
    consider(p.rotation[static_cast<std::size_t>(q.body)], {q.body});
    if (out->slipBodies.size() > 1) {
      std::vector<char> in(m.bodies.size(), 0);
      for (int b : out->slipBodies) in[static_cast<std::size_t>(b)] = 1;
      consider(detail::prepareRotationPlane(detail::contactsBetween(
                   m, p.forces, p.firstContact, [&](int b) { return in[static_cast<std::size_t>(b)] != 0; },
                   [&](int b) { return in[static_cast<std::size_t>(b)] == 0; })),
               out->slipBodies);
    }
  }
}

DecoupledExplanation DecoupledEngine::explain(const RobustnessQuery& q) {
  const Prepared& p = *prepared_;
  const StaticsModel& m = *p.model;
  DecoupledExplanation out;
  if (p.unstable) {
    out.result.sceneUnstable = true;
    return out;
  }
  if (q.body < 0 || q.body >= static_cast<int>(m.bodies.size()) || m.bodies[static_cast<std::size_t>(q.body)].fixed) {
    throw std::invalid_argument("robustness query on body " + std::to_string(q.body) +
                                ", which is not a movable body of the scene");
  }
  const RobustnessQuery unit{q.body, q.p_W, q.e_W.normalized()};
  slip(unit, &out);
  topple(unit, &out);
  rotationalSlip(unit, &out);
  out.result.value = std::min({out.slip, out.rotation, out.topple});
  if (std::isfinite(out.result.value)) {
    out.result.mode = out.slip <= out.result.value       ? "slip"
                      : out.rotation <= out.result.value ? "rotational slip"
                                                         : "topple";
  }
  out.result.certainty = RobustnessResult::Certainty::Unchecked;
  if (p.carried) check(unit, &out);
  return out;
}

RobustnessResult DecoupledEngine::evaluate(const RobustnessQuery& q) { return explain(q).result; }

std::unique_ptr<RobustnessEngine> makeDecoupledEngine(const StaticsModel& model, const DecoupledOptions& options) {
  return std::make_unique<DecoupledEngine>(model, options);
}

}  // namespace poise
