#pragma once
// Robustness guidance (docs/model.md, the paper's stability loss):
//   J(X) = −(1/|S|) Σ_i Σ_j |n_Si · R n_Oj| · exp(−‖p_Si − X p_Oj‖ / d_max) · R̃(S_i)
// with R̃ the robustness mapped to [0, 1] (capped; +inf → 1). Its gradient with respect to the rotation
// matrix and position is summed pair by pair in closed form; autograd carries it through Gram–Schmidt to
// the 9-D pose vector (checked against central finite differences in test_guidance).
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "poise/cloud/nearest_neighbours.h"
#include "poise/ml/pose_representation.h"

namespace poise::ml {

struct GuidanceOptions {
  double dMax = 0.05;           ///< m
  double robustnessCap = 50.0;  ///< N: R̃ = min(R, cap) / cap
  int k = 16;                   ///< pair sum restricted to each object point's k nearest scene points
  bool fullSum = false;         ///< sum over every (scene, object) pair instead
  /// beyond the paper: J += w_pen · Σ_bodies Σ_j max(0, −sd(X p_Oj))² / |O| (sd = max over the body's
  /// face planes, negative inside; m²), so the step is γ ∇J of the sum; 0 = the paper's loss
  double penetrationWeight = 0;
  /// beyond the paper: J −= w_lat · Σ_j R̄(X p_Oj) / |O|, R̄ the robustness R̃ of the support under object
  /// point j (the nearest scene point facing it: opposed normals, within lateralGate along its normal)
  /// averaged over that surface with Gaussian weights of width lateralSigma, linear about that point; its
  /// gradient moves a candidate along its support towards sturdier regions, which the d_max kernel cannot
  /// see. 0 = the paper's loss
  double lateralWeight = 0;
  double lateralSigma = 0.25;  ///< m
  double lateralGate = 0.1;    ///< m
  /// beyond the paper, on the estimate only: after the gradient step(s), move the candidate by this fraction
  /// of its gap g to the support below — the object point nearest to an upward-facing face of a scene body
  /// (outward normal within ~45° of +z, g = its signed distance; inside a body, minus its depth below the
  /// nearest upward face, points deeper than contactGate ignored) — along that face's normal, towards
  /// g = contactTarget (a Gauss–Newton step on (g − g*)²; no move when |g| > contactGate). 0 = off
  double contactStep = 0;
  double contactTarget = 0.001;  ///< m
  double contactGate = 0.1;      ///< m
  /// beyond the paper, on the estimate only, after the contact step: when a support lies within the contact
  /// gate, turn the candidate about its position by this fraction of the smallest rotation that makes its
  /// cloud normal facing that upward face most squarely face it exactly, if that is at most levelMaxDegrees
  /// (the levelling half of settling), then take the contact step again. 0 = off
  double levelStep = 0;
  double levelMaxDegrees = 10;
  /// beyond the paper, on the estimate only, after the contact step: the object's feet are its points within
  /// supportBand above (or contactGate inside) an upward-facing face; when the object's centre of mass,
  /// seen along gravity (−z), lies outside their convex hull or nearer than supportMargin to its edge,
  /// move the position horizontally by this fraction of the way to the hull's point supportMargin inside
  /// (towards the hull's centroid; no move beyond supportGate). 0 = off
  double supportStep = 0;
  double supportBand = 0.01;   ///< m
  double supportMargin = 0.3;  ///< m
  double supportGate = 1.0;    ///< m
  /// beyond the paper, with the contact step: a candidate with no support within the contact gate is lowered
  /// (by the contact step's fraction) onto the first upward-facing face straight below it, if that lies
  /// within dropGate. 0 = off
  double dropGate = 0;  ///< m
  /// beyond the paper, on the estimate only, after the support step: the body the object's feet rest on and
  /// the movable bodies under it, down to the first resting on several, must carry their load (LoadBody) and
  /// the object with its centre of mass over their support, loadMargin inside; for the first that does not,
  /// move the object horizontally by this fraction of the way that puts it there (the load's centre of mass
  /// moves by m_O / (M + m_O) of the object's move). 0 = off
  double loadStep = 0;
  double loadMargin = 0.1;  ///< m
};

/// cos of the largest angle between a support face's outward normal (or a contact's normal) and +z: what the
/// contact, drop, support and load steps count as resting on something below
inline constexpr double kUpwardCos = 0.7;

/// A scene body as the load step sees it: its load — itself and every body resting on it, directly or down a
/// chain of bodies each resting on one body only (a body on several shares its weight among them in a way
/// the step does not model, so it is in its own load and no lower one) — the load's centre of mass, and the
/// convex hull, seen along gravity, of its contacts with the bodies it rests on (empty for the ground).
struct LoadBody {
  bool fixed = false;
  double loadMass = 0;                                  ///< kg
  Eigen::Vector3d loadCom_W = Eigen::Vector3d::Zero();  ///< m
  std::vector<int> supporters;                          ///< the bodies it rests on (indices into LoadPaths::bodies)
  std::vector<Eigen::Vector2d> support;                 ///< x, y (m), counter-clockwise
};

/// The scene's load paths (for the load step) and which body each convex solid of the guidance belongs to.
struct LoadPaths {
  std::vector<LoadBody> bodies;
  std::vector<int> solidBody;  ///< per ConvexPlanes of the guidance's bodies
  double objectMass = 0;       ///< kg; 0: no load step
};

/// R̃ = min(R, cap) / cap in [0, 1], +∞ → 1 (the guidance weight and the network's robustness input);
/// NaN and negative values → 0 (the engines produce neither)
inline double normalisedRobustness(double R, double cap) {
  if (R == std::numeric_limits<double>::infinity()) return 1.0;
  return std::isnan(R) ? 0.0 : std::clamp(R, 0.0, cap) / cap;
}

/// A convex body as its face planes n·p = d (outward unit n, world frame).
struct ConvexPlanes {
  std::vector<Eigen::Vector3d> normals;
  std::vector<double> offsets;
};

class GuidanceLoss {
 public:
  /// scene cloud (world frame) with outward normals and robustness (+inf allowed); object cloud in frame O
  GuidanceLoss(std::vector<Eigen::Vector3d> scenePoints, std::vector<Eigen::Vector3d> sceneNormals,
               const std::vector<double>& robustness, std::vector<Eigen::Vector3d> objectPoints,
               std::vector<Eigen::Vector3d> objectNormals, const GuidanceOptions& options = {},
               std::vector<ConvexPlanes> bodies = {}, const Eigen::Vector3d& objectCom_O = Eigen::Vector3d::Zero(),
               LoadPaths loads = {});
  ~GuidanceLoss();

  struct Value {
    double J = 0;
    Vector9d gradient = Vector9d::Zero();  ///< dJ/dx of the 9-D vector
  };
  /// pairs farther apart than kCutoff · d_max are left out of the sum: they weigh e^(−d/d_max) < 6.2e−6 of
  /// a touching pair: the sum is much cheaper and the candidates are the same to rounding (docs/performance.md)
  static constexpr double kCutoff = 12;
  /// at most this many scene points (the nearest, within 3 lateralSigma) in one scene point's lateral average
  static constexpr int kLateralNeighbours = 256;
  /// J and its gradient at x (the KNN pairs are those of the pose fromVector9(x))
  Value evaluate(const Vector9d& x) const;
  /// the same for several candidates in one autograd pass (KNN queries on `threads` workers)
  std::vector<Value> evaluate(const std::vector<Vector9d>& x, int threads = 1) const;
  /// each scene point's share of the paper's pair sum at x (−J without the penetration and lateral terms:
  /// Σ_j |n_Si · R n_Oj| e^(−d/d_max) R̃_i / |S| over the same pairs as evaluate()), in scene order
  std::vector<double> sceneShares(const Vector9d& x) const;
  /// the contact step's move of the position (m, world frame) at x: contactStep · (g* − g) · n, zero when
  /// the option is off, the scene has no body planes or no support lies within the gate
  Eigen::Vector3d contactMove(const Vector9d& x) const;
  /// the level step's turn (world frame, about the position) at x: identity when the option is off, no
  /// support lies within the contact gate or the candidate is tilted by more than levelMaxDegrees
  Eigen::Matrix3d levelTurn(const Vector9d& x) const;
  /// the support step's horizontal move of the position (m, world frame) at x; zero when the option is off,
  /// the object has no feet or its centre of mass lies over them with the margin
  Eigen::Vector3d supportMove(const Vector9d& x) const;
  /// the load step's horizontal move of the position (m, world frame) at x; zero when the option is off, the
  /// object rests on no movable body or every body under it carries its load with the margin
  Eigen::Vector3d loadMove(const Vector9d& x) const;

 private:
  std::vector<Eigen::Vector3d> sceneP_, sceneN_, objectP_, objectN_;
  std::vector<double> weight_;                    // R̃
  std::vector<double> lateralMean_;               // R̄ per scene point (lateral term)
  std::vector<Eigen::Vector3d> lateralGradient_;  // ∇R̄ per scene point, in its tangent plane
  void prepareLateral();
  // the gap to the support below (the contact step's g; +inf if none lies within the gate) and its face normal
  double supportGap(const Eigen::Matrix3d& R, const Eigen::Vector3d& t, Eigen::Vector3d& normal) const;
  // the object's feet at x (see supportStep), seen along gravity, and the solid each rests on; returns the
  // object's centre of mass seen along gravity
  Eigen::Vector2d feet(const Vector9d& x, std::vector<Eigen::Vector2d>& at, std::vector<int>& solid) const;
  // J of the pair sum, penetration and lateral terms at x, with dJ/dR and dJ/dt; `shares` (scene-sized)
  // collects each scene point's share of the pair sum
  double pairSum(const Vector9d& x, Eigen::Matrix3d& gR, Eigen::Vector3d& gt, std::vector<double>* shares) const;
  // the lateral term of object point q (normal m) against its nearest scene points `near`: into J and dJ/dt
  void addLateral(const Eigen::Vector3d& q, const Eigen::Vector3d& m, const std::vector<int>& near, Eigen::Vector3d& gt,
                  double& J) const;
  // the penetration term of object point q: into J and dJ/dq
  void addPenetration(const Eigen::Vector3d& q, Eigen::Vector3d& gq, double& J) const;
  // dJ/dx of the 9-D vectors from dJ/dR and dJ/dt (autograd through Gram–Schmidt), into `out`
  std::vector<Value> chainThroughGramSchmidt(const std::vector<Vector9d>& xs, const std::vector<Eigen::Matrix3d>& dR,
                                             const std::vector<Eigen::Vector3d>& dt, std::vector<Value> out) const;
  Eigen::Vector3d lo_ = Eigen::Vector3d::Constant(1e300), hi_ = Eigen::Vector3d::Constant(-1e300);  // scene box
  GuidanceOptions options_;
  std::vector<ConvexPlanes> bodies_;
  Eigen::Vector3d objectCom_O_;
  LoadPaths loads_;
  NearestNeighbours index_;
};

}  // namespace poise::ml
