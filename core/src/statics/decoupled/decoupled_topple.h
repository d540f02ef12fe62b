#pragma once
// Engine 2, step d (private to core/src): the toppling candidates of a pushed body, prepared once per model.
// A candidate is a connected group of movable bodies containing the pushed body, a hinge axis and a sense
// of rotation that no cut contact blocks, with the torque that resists that rotation under the
// minimum-norm forces. A query only divides that torque by the moment of its push about the axis.
// Beyond the paper, a four-bar linkage is a candidate too: several bodies turning at different rates, with
// the power that resists the motion; a query divides it by the power of its push.
#include <Eigen/Core>
#include <limits>
#include <vector>

#include "poise/geometry/geometry.h"
#include "poise/statics/statics_model.h"

namespace poise::detail {

struct ToppleCandidate {
  int group = -1;                                ///< index into ToppleSet::groups
  Eigen::Vector3d o = Eigen::Vector3d::Zero();   ///< a point of the axis, m
  Eigen::Vector3d u = Eigen::Vector3d::UnitZ();  ///< unit direction: the group turns positively about u
  double resist = 0;                             ///< N·m per unit rotation rate: the resisting torque
  bool normalAxis = false;                       ///< twist about the cut's normal through the centre of friction
  int sliding = 0;                               ///< cut contacts that slide (not on the axis, not separating)
  int dragging = 0;                              ///< cut contacts that lift off while sliding along
  /// A twist: every contact that slides has its normal along the axis (a twist about the normal of a planar
  /// cut, or about a hull edge parallel to the normals of the cut's planes). Per side of the cut (normal into
  /// the group = ±u): its total normal force under gravity and the friction power of its contacts. A push
  /// pressing the group onto one side raises that side's normal forces in proportion, and its friction.
  struct TwistSide {
    Eigen::Vector3d into = Eigen::Vector3d::Zero();
    double normalForce = 0;
    double friction = 0;
  };
  std::vector<TwistSide> twistSides;  ///< empty when the motion is no twist
};

/// A rigid-body velocity field about a reference point: v(x) = v + ω × (x − ref) (world frame).
struct Twist {
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();    ///< reference point, m
  Eigen::Vector3d v = Eigen::Vector3d::Zero();      ///< velocity of the reference point, m/s
  Eigen::Vector3d omega = Eigen::Vector3d::Zero();  ///< angular velocity, rad/s
  Eigen::Vector3d at(const Eigen::Vector3d& x) const { return v + omega.cross(x - ref); }
};

/// A four-bar linkage (beyond the paper): two rockers, each turning about a hinge on the bodies that stay
/// put, and a coupler (a body, alone or with the bodies connected to it once the rockers are taken away)
/// that rests on both and pivots on each, all axes parallel — the rocking frame of a slab on two tall
/// supports. Prepared once per model; a query divides `resist` by the power of its push under the pushed
/// body's twist.
struct LinkageCandidate {
  std::vector<int> bodies;  ///< the bodies that move, sorted
  Twist pushed;             ///< the pushed body's twist (the fastest of the three rates is 1 rad/s)
  double resist = 0;        ///< W at that rate: the power of the contact forces the motion works against
  int sliding = 0;          ///< contacts of the moving bodies that slide in it
  int dragging = 0;         ///< contacts of the moving bodies that lift off while sliding along
};

struct ToppleSet {
  std::vector<std::vector<int>> groups;  ///< body indices, sorted
  std::vector<ToppleCandidate> candidates;
  std::vector<LinkageCandidate> linkages;  ///< four-bar linkages the pushed body takes part in
  bool truncated = false;                  ///< the group enumeration stopped at the cap
};

/// A contact seen from one side: position, unit normal into that side, force on that side, friction.
struct CutContact {
  Eigen::Vector3d p, n, f;
  double mu = 0;
};

/// What a motion works against, summed over contacts.
struct MotionPower {
  double resist = 0;  ///< W: the power of the current contact forces plus friction at sliding contacts
  int sliding = 0;    ///< contacts that slide (no normal speed)
  int dragging = 0;   ///< contacts that lift off while sliding along (0 < v_n < μ ‖v_t‖)
};

/// The virtual power of one contact at the onset of a motion in which its side moves at `v` relative to
/// the other: a contact moving into its neighbour blocks the motion (false); a separating one gives up its
/// current force (f·v), a sliding one also adds its friction μ f_n ‖v_t‖; a contact slower than `onAxis`
/// is on the hinge. A motion with neither sliding nor dragging contacts is kinematically admissible for
/// the LP with the inscribed pyramid too, so its value bounds that LP's from above.
bool addContactPower(const CutContact& c, const Eigen::Vector3d& v, double onAxis, MotionPower& power);

/// A candidate hinge axis of a set of contacts: a point, a unit direction, and whether it is the twist
/// about the normal of a planar cut through its centre of friction (else an edge of the contacts' hull).
struct HingeAxis {
  Eigen::Vector3d o, u;
  bool normal = false;
};

/// The hinge axes of a cut: the edges of the convex hull of its contact points and, for a planar cut whose
/// normals are all along the plane's, the normal through the centre of friction.
std::vector<HingeAxis> candidateAxes(const std::vector<CutContact>& cut);

/// Indices of the vertices of the 2-D convex hull of q, counter-clockwise, collinear points dropped (gift
/// wrapping: robust to near-ties); `tol` is the length below which points coincide.
std::vector<int> hull2d(const std::vector<Eigen::Vector2d>& q, double tol);

/// Per interface of the model, the flat index of its first point contact (the order of the force vector).
std::vector<std::size_t> firstContactIndices(const StaticsModel& model);

/// Per body, its movable neighbours (bodies sharing an interface with it; none for fixed bodies), sorted.
std::vector<std::vector<int>> movableNeighbours(const StaticsModel& model);

/// The bounding box of the movable bodies.
Aabb movableBounds(const StaticsModel& model);

/// The point contacts between a body for which `side` holds and one for which `other` holds, seen from the
/// `side` body (normal into it, force on it), in interface order. `first`: firstContactIndices(model).
template <typename Side, typename Other>
std::vector<CutContact> contactsBetween(const StaticsModel& model, const std::vector<Eigen::Vector3d>& forces,
                                        const std::vector<std::size_t>& first, Side side, Other other) {
  std::vector<CutContact> out;
  for (std::size_t i = 0; i < model.interfaces.size(); ++i) {
    const ContactInterface& iface = model.interfaces[i];
    const bool bSide = side(iface.b) && other(iface.a);
    if (!bSide && !(side(iface.a) && other(iface.b))) continue;
    for (std::size_t k = 0; k < iface.points.size(); ++k) {
      const PointContact& c = iface.points[k];
      const Eigen::Vector3d& f = forces[first[i] + k];
      out.push_back({c.p_W, bSide ? c.n_W : Eigen::Vector3d(-c.n_W), bSide ? f : Eigen::Vector3d(-f), c.mu});
    }
  }
  return out;
}

/// Rotational slip of a group on its cut: the group turns about an axis along the cut's common normal a
/// (every cut contact's normal must be along a, else there is none) through a centre c in the cut's plane,
/// every contact sliding with friction μ·N against its speed; N are the contacts' current normal forces,
/// scaled together by the push's share along a. The push F·e at p then balances the friction's power:
/// F = Σ μ N |c − q| / (|e · (a × (p − c))| + (e·a / ΣN) Σ μ N |c − q|), minimised over c. Translation
/// slip is the limit of c far away, so the value never exceeds the group's translation slip on this cut.
struct RotationalSlip {
  double value = std::numeric_limits<double>::infinity();
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();  ///< a point of the axis (in the cut's plane)
  Eigen::Vector3d axis = Eigen::Vector3d::Zero();    ///< unit; the group turns positively about it
};
/// A cut prepared for rotational slip: its plane and its loaded contacts in plane coordinates.
struct RotationPlane {
  bool valid = false;              ///< every contact normal along `a`, and some contact carries load
  Eigen::Vector3d a, u, v;         ///< normal (into the group) and an in-plane frame
  double height = 0;               ///< the plane's offset along a
  std::vector<Eigen::Vector2d> q;  ///< loaded contacts
  std::vector<double> muN;         ///< μ N per loaded contact
  std::vector<double> mu;          ///< μ per loaded contact
  /// the normal-force increments per newton of push, as the least-squares (minimum-norm) solution of the
  /// group's force along a and moments about u and v: ΔN = −pressure · [e·a, m_u, m_v] (loaded contacts × 3)
  Eigen::MatrixXd pressure;
};
RotationPlane prepareRotationPlane(const std::vector<CutContact>& cut);
RotationalSlip rotationalSlip(const RotationPlane& plane, const Eigen::Vector3d& p, const Eigen::Vector3d& e);

/// What the toppling and linkage searches read about the model, built once per engine.
struct ContactGraph {
  const StaticsModel& model;
  const std::vector<Eigen::Vector3d>& forces;  ///< minimum-norm forces per point contact (interface order, on b)
  std::vector<std::size_t> first;              ///< firstContactIndices(model)
  std::vector<std::vector<int>> neighbours;    ///< movableNeighbours(model)
  ContactGraph(const StaticsModel& m, const std::vector<Eigen::Vector3d>& f)
      : model(m), forces(f), first(firstContactIndices(m)), neighbours(movableNeighbours(m)) {}
};

/// Enumerates the connected groups of movable bodies that contain `body` (the fixed bodies never belong to
/// one), skips form-closed groups, and classifies the cut contacts for each hinge axis of each group.
ToppleSet prepareToppling(const ContactGraph& graph, int body, std::size_t maxGroups);

/// Enumerates the four-bar linkages of the model — every body touching two movable rockers as the coupler,
/// alone and with the bodies connected to it once the rockers are taken away; every choice of parallel
/// hinges and pivots; both senses — keeps those that no contact blocks, and appends each to the sets of
/// its moving bodies (`sets` indexed by body, as the engine keeps them).
void prepareLinkages(const ContactGraph& graph, std::vector<ToppleSet>& sets);

}  // namespace poise::detail
