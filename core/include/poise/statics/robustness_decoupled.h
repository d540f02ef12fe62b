#pragma once
// Engine 2 (docs/statics.md): the decoupled slip/topple assessment of Nadeau & Kelly ("Robustness Assessment
// of Assemblies in Frictional Contact", arXiv 2411.09810).
//
// Once per model: the minimum-norm contact forces under gravity, and every toppling candidate (a connected
// group of movable bodies, a hinge axis, a sense of rotation) with the torque that resists it — and, beyond
// the paper, every four-bar linkage (two supports rocking about their own hinges, a coupler pivoting on
// both) with the power that resists it. Per query: a closed-form slip capacity per point contact on the
// exact friction cone, a max-flow over the contact-interface graph, and a minimum over the toppling
// candidates. No optimisation runs per query.
#include <Eigen/Core>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "poise/statics/robustness.h"
#include "poise/statics/stability.h"
#include "poise/statics/statics_model.h"

namespace poise {
namespace detail {
class LoadHull;
class RobustnessLp;
}  // namespace detail

// ---- the engine ----

struct DecoupledOptions {
  FrictionPyramid pyramid;              ///< pyramid of the minimum-norm forces (slip uses the exact cone)
  std::size_t maxGroupsPerBody = 4096;  ///< cap on the connected groups enumerated for toppling per pushed body
  /// beyond the paper: also the four-bar linkages (a coupler rocking on two supports that turn about their
  /// own hinges, e.g. Shelf's frame) as toppling candidates; false = the paper's rigid groups only
  bool linkages = true;
  /// beyond the paper: rotational slip — the pushed body (alone, and with the group that the translation
  /// cut moves) turning about the normal of its sliding interfaces through the best centre, every contact
  /// sliding; false = translation slip only, as in the paper
  bool rotationalSlip = true;
  /// beyond the paper: a twist about a cut's normal (a toppling candidate) has its friction grow with the
  /// push's own part along that normal, in proportion to the normal forces; false = the frozen forces of
  /// gravity alone, as in the paper
  bool pressedTwist = true;
  /// beyond the paper: check every value against loads the LP on `pyramid` proves the scene carries (learnt
  /// from LP solves at calibration pushes on every face of a movable body, on the first push on that body).
  /// Flag: each result says whether it is certified (at most 2 % above the LP) or not; LpFallback: an
  /// uncertified point is solved by the LP instead. A value below a proven equilibrium is raised to it.
  enum class Check { Off, Flag, LpFallback };
  Check check = Check::Off;
};

/// A checked value is certified when an equilibrium at ≥ value / (1 + kCertifiedSlack) is proven.
inline constexpr double kCertifiedSlack = 0.02;

/// What governs one decoupled evaluation.
struct DecoupledExplanation {
  RobustnessResult result;          ///< value = min(slip, rotation, topple); mode "slip", "rotational slip",
                                    ///< "topple" or "" (all +inf)
  double slip = 0;                  ///< N, +inf when no cut can slide
  double rotation = 0;              ///< N, rotational slip, +inf when none applies
  std::vector<int> rotationBodies;  ///< the group that turns while sliding
  Eigen::Vector3d rotationCentre = Eigen::Vector3d::Zero();  ///< a point of its axis, in the sliding plane
  Eigen::Vector3d rotationAxis = Eigen::Vector3d::Zero();    ///< unit; the group turns positively about it
  double topple = 0;                                         ///< N, +inf when every toppling candidate is blocked
  std::vector<int> slipBodies;         ///< bodies on the pushed side of the min cut (they translate)
  std::vector<int> slidingInterfaces;  ///< interfaces of the min cut (indices into model.interfaces)
  std::vector<int> toppleBodies;       ///< the group that rotates (a linkage: every body that moves)
  /// a point of the hinge axis, m (a linkage: the pushed body's instantaneous axis; zero if it translates)
  Eigen::Vector3d axisPoint = Eigen::Vector3d::Zero();
  Eigen::Vector3d axisDirection = Eigen::Vector3d::Zero();  ///< unit; the (pushed) body turns positively about it
  /// "hull edge", "normal" (twist about the centre of friction) or "four-bar linkage"
  std::string axisKind;
  int slidingContacts = 0;   ///< topple: contacts that slide in that motion (0: pure tipping)
  int draggingContacts = 0;  ///< topple: contacts that lift off while sliding along (0 < v_n < μ ‖v_t‖)
  /// topple with neither sliding nor dragging contacts: every contact force inside the friction cone (so
  /// also inside the LP's inscribed pyramid) does non-negative work on the motion, so the value bounds the
  /// LP's from above (weak duality; the value itself is exact in gravity work)
  /// with DecoupledOptions::check: the decoupled value before the check, and the largest force along the
  /// push that a kept equilibrium of the LP proves (+inf: a way of carrying any multiple; −inf: none found)
  double unchecked = 0;
  double provenLowerBound = -std::numeric_limits<double>::infinity();
  bool upperBound() const { return result.mode == "topple" && slidingContacts == 0 && draggingContacts == 0; }
};

/// Engine 2. Construction solves the minimum-norm forces and prepares the toppling candidates (shared,
/// read-only, between clones); evaluate() is closed-form slip + max-flow + a scan of the candidates.
class DecoupledEngine final : public RobustnessEngine {
 public:
  explicit DecoupledEngine(const StaticsModel& model, const DecoupledOptions& options = {});
  ~DecoupledEngine() override;

  /// "decoupled", or "decoupled-paper" without the four-bar linkages (the names of makeRobustnessEngine)
  std::string name() const override;
  RobustnessResult evaluate(const RobustnessQuery& q) override;
  std::unique_ptr<RobustnessEngine> clone() const override;

  /// evaluate() with the governing mechanism spelled out
  DecoupledExplanation explain(const RobustnessQuery& q);
  /// the minimum-norm contact forces under gravity (per point contact, on body b)
  const std::vector<Eigen::Vector3d>& baseForces() const;
  /// with a check: the carried loads (points and rays) calibrated so far — a body is calibrated on the first
  /// push on it (0 without a check; not while another thread evaluates)
  std::size_t certificateCount() const;
  /// number of rigid-group toppling candidates (group, axis, sense) prepared for a movable body
  std::size_t toppleCandidates(int body) const;
  /// number of four-bar linkages (unblocked, both senses) the body takes part in
  std::size_t linkageCandidates(int body) const;
  /// true when the enumeration of groups of some body stopped at DecoupledOptions::maxGroupsPerBody
  bool groupsTruncated() const;

  struct Prepared;

 private:
  explicit DecoupledEngine(std::shared_ptr<const Prepared> prepared);
  void slip(const RobustnessQuery& q, DecoupledExplanation* out);
  void topple(const RobustnessQuery& q, DecoupledExplanation* out) const;
  void rotationalSlip(const RobustnessQuery& q, DecoupledExplanation* out) const;
  void check(const RobustnessQuery& q, DecoupledExplanation* out);
  std::shared_ptr<const Prepared> prepared_;
  std::unique_ptr<detail::LoadHull> hull_;          // with a check: this clone's hull LPs, made on first use
  std::unique_ptr<detail::RobustnessLp> fallback_;  // LpFallback: this clone's own LP, made on first use
};

std::unique_ptr<RobustnessEngine> makeDecoupledEngine(const StaticsModel& model, const DecoupledOptions& options = {});

/// makeRobustnessEngine, with a decoupled engine checking its values as `check` says (std::invalid_argument
/// for a check on the LP, which is exact)
std::unique_ptr<RobustnessEngine> makeRobustnessEngine(const std::string& name, const StaticsModel& model,
                                                       const FrictionPyramid& pyramid, DecoupledOptions::Check check);

// ---- diagnostics for comparing the engines ----

/// The collapse mechanism that the limit-analysis LP finds for one query: the dual solution of its
/// equilibrium rows, i.e. per body the virtual velocity of its centre of mass and its angular velocity.
struct LpMechanism {
  double value = 0;                       ///< R of the LP, N (+inf: no mechanism, twists empty)
  std::vector<Eigen::Vector3d> v, omega;  ///< per body (zero for fixed bodies), any common scale
  std::vector<int> moving;                ///< bodies whose motion is not negligible
  int rigidMotions = 0;                   ///< distinct rigid motions among the moving bodies (1: one group)
};

/// Solves the LP of engine 1 for `q` from scratch and reads its mechanism. Slow (one cold LP per call):
/// for reports and tests, not for fields.
LpMechanism lpCollapseMechanism(const StaticsModel& model, const RobustnessQuery& q,
                                const FrictionPyramid& pyramid = {});

}  // namespace poise
