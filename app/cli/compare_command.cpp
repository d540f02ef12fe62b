// compare-engines: the limit-analysis LP against the decoupled method of Nadeau & Kelly on seeded heatmap
// fields, written as the report docs/robustness-engines.md and summarised as JSON on stdout.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <sstream>
#include <tuple>

#include "cli/cli.h"
#include "cli/command_line.h"
#include "cli/commands.h"
#include "cli/json_output.h"
#include "cli/loading.h"
#include "poise/base/file_io.h"
#include "poise/base/limits.h"
#include "poise/cloud/point_cloud.h"
#include "poise/statics/robustness.h"
#include "poise/statics/robustness_decoupled.h"
#include "poise/statics/scene_robustness.h"
#include "poise/statics/stability.h"
#include "poise/statics/statics_model.h"
#include "poise/version.h"

namespace poise::cli {
namespace {

constexpr double kClassificationTarget = 0.99;  // same finite/+inf verdict on at least 99 % of points
constexpr double kMedianTarget = 0.05;          // median |relative difference| at most 5 %

// why a point differs by more than 1 %: the diagnostics of the decoupled engine against both pyramids
// (and, above the LP, from the LP's own collapse mechanism)
enum class Cause { Bracket, OverSeveral, OverOneGroup, UnderSliding, UnderOther, Count };

const char* causeName(Cause c) {
  switch (c) {
    case Cause::Bracket:
      return "inside the pyramid bracket (4)";
    case Cause::OverSeveral:
      return "above the LP; the LP moves several parts differently (1)";
    case Cause::OverOneGroup:
      return "above the LP; the LP moves one rigid group (2)";
    case Cause::UnderSliding:
      return "below the LP; the governing rotation slides contacts (3)";
    case Cause::UnderOther:
      return "below the LP, other";
    default:
      return "";
  }
}

// the decoupled engine with the paper's candidates only (no four-bar linkages): engine "decoupled-paper"
DecoupledOptions paperCandidates() {
  DecoupledOptions o;
  o.linkages = false;
  return o;
}

struct SceneComparison {
  std::string name, file;
  StaticsModel model;
  std::vector<RobustnessQuery> queries;
  std::vector<double> lp, lpCircumscribed, decoupled;
  std::vector<double> paperOnly;  // the decoupled engine without the four-bar linkages (the paper's candidates)
  std::vector<DecoupledExplanation> why;
  std::vector<int> lpMotions;        // rigid motions in the LP's collapse mechanism (computed where it matters, else 0)
  double lpMs = 0, decoupledMs = 0;  // 1,024-point field, 1 thread, median of the timed runs

  std::size_t sameClass = 0;
  std::vector<double> signedRelative;  // (decoupled − lp) / lp where both are finite
  std::vector<double> paperRelative;   // |paper-only − lp| / lp where both are finite
  std::vector<std::size_t> finiteIndex;
  std::size_t infBoth = 0, lpOnlyInf = 0, decoupledOnlyInf = 0;

  // oblique and side-face pushes: a second seeded cloud, −n tilted at three points in four
  std::vector<RobustnessQuery> oblique;
  std::vector<bool> obliqueTop;  // on a face whose outward normal is within 25° of up
  std::vector<double> obliqueLp, obliqueLpOuter, obliqueDecoupled;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double at = q * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(at));
  const std::size_t hi = std::min(v.size() - 1, lo + 1);
  return v[lo] + (at - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

std::vector<double> magnitudes(const std::vector<double>& v) {
  std::vector<double> out;
  for (double x : v) out.push_back(std::abs(x));
  return out;
}

std::string percent(double v, int digits = 1) {
  if (std::isnan(v)) return "–";
  if (std::abs(100 * v) < 0.5 * std::pow(10.0, -digits)) return "0 %";  // no "-0.0 %"
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%+.*f %%", digits, 100 * v);
  return buffer;
}

std::string share(double v, int digits = 1) {
  if (std::isnan(v)) return "–";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f %%", digits, 100 * v);
  return buffer;
}

std::string newtons(double v) {
  if (std::isinf(v)) return "+∞";
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.4g N", v);
  return buffer;
}

std::string millis(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.1f ms", v);
  return buffer;
}

std::string faceName(const Eigen::Vector3d& e) {
  int axis = 0;
  e.cwiseAbs().maxCoeff(&axis);
  return std::string(e[axis] > 0 ? "+" : "−") + "xyz"[axis];
}

double medianFieldMs(RobustnessField& field, const std::vector<RobustnessQuery>& queries, int runs) {
  std::vector<double> ms;
  for (int r = 0; r < runs; ++r) {
    const auto start = std::chrono::steady_clock::now();
    field.evaluate(queries);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count());
  }
  return quantile(ms, 0.5);
}

SceneComparison compareScene(const std::string& file, const CloudOptions& cloudOptions, int timedRuns,
                             double obliqueDegrees, std::ostream& err) {
  SceneComparison c;
  c.file = file;
  const Document doc = requireKind(file, "poise-scene");
  c.name = doc.scene.name.empty() ? fileName(file) : doc.scene.name;
  c.model = compile(doc.scene);
  if (!c.model.penetrations.empty())
    throw InputError(file, sceneInterpenetrationText(c.model) + "; " + kRobustnessUndefined);
  const std::vector<BodyGeometry> geometry = makeSceneGeometry(doc.scene);
  const PointCloud cloud = sampleSurfaceCloud(geometry, cloudOptions);
  c.queries = fieldQueries(cloud.bodyIds, cloud.points, cloud.normals);
  FrictionPyramid outer;
  outer.circumscribed = true;
  auto lp = makeLimitAnalysisEngine(c.model);
  auto lpOuter = makeLimitAnalysisEngine(c.model, outer);
  DecoupledEngine decoupled(c.model);
  DecoupledEngine paperEngine(c.model, paperCandidates());
  if (lp->evaluate(c.queries.front()).sceneUnstable)
    throw InputError(file, sceneUnstableText(checkStability(c.model).unstableBody));
  for (const auto& q : c.queries) {
    c.lp.push_back(lp->evaluate(q).value);
    c.lpCircumscribed.push_back(lpOuter->evaluate(q).value);
    c.why.push_back(decoupled.explain(q));
    c.decoupled.push_back(c.why.back().result.value);
    c.paperOnly.push_back(paperEngine.evaluate(q).value);
  }
  RobustnessFieldOptions one;
  one.threads = 1;
  RobustnessField lpField(*lp, one), decoupledField(decoupled, one);
  c.lpMs = medianFieldMs(lpField, c.queries, timedRuns);
  c.decoupledMs = medianFieldMs(decoupledField, c.queries, timedRuns);
  for (std::size_t i = 0; i < c.queries.size(); ++i) {
    const bool a = std::isinf(c.lp[i]), b = std::isinf(c.decoupled[i]);
    if (a == b) ++c.sameClass;
    if (a && b) ++c.infBoth;
    if (a && !b) ++c.lpOnlyInf;
    if (!a && b) ++c.decoupledOnlyInf;
    if (!a && !b) {
      c.signedRelative.push_back(c.lp[i] > 0 ? (c.decoupled[i] - c.lp[i]) / c.lp[i] : (c.decoupled[i] > 0 ? 1.0 : 0.0));
      c.finiteIndex.push_back(i);
    }
    if (!a && !std::isinf(c.paperOnly[i]) && c.lp[i] > 0)
      c.paperRelative.push_back(std::abs(c.paperOnly[i] - c.lp[i]) / c.lp[i]);
  }
  // oblique pushes on a second cloud: −n turned by up to obliqueDegrees about a random axis in the face, at
  // three points in four
  CloudOptions second = cloudOptions;
  second.seed = cloudOptions.seed + 1;
  const PointCloud obliqueCloud = sampleSurfaceCloud(geometry, second);
  PushField tilted;
  tilted.kind = PushField::Kind::Tilted;
  tilted.tiltDegrees = obliqueDegrees;
  tilted.tiltedShare = 0.75;
  tilted.seed = cloudOptions.seed;
  c.oblique = fieldQueries(obliqueCloud.bodyIds, obliqueCloud.points, obliqueCloud.normals, tilted);
  const Eigen::Vector3d up = -c.model.settings.gravity.normalized();
  for (std::size_t i = 0; i < c.oblique.size(); ++i) {
    const RobustnessQuery& q = c.oblique[i];
    c.obliqueTop.push_back(obliqueCloud.normals[i].dot(up) > std::cos(25 * M_PI / 180));
    c.obliqueLp.push_back(lp->evaluate(q).value);
    c.obliqueLpOuter.push_back(lpOuter->evaluate(q).value);
    c.obliqueDecoupled.push_back(decoupled.evaluate(q).value);
  }
  // the LP's mechanism where the decoupled value is above both pyramids by more than 1 %
  c.lpMotions.assign(c.queries.size(), 0);
  for (std::size_t k = 0; k < c.finiteIndex.size(); ++k) {
    const std::size_t i = c.finiteIndex[k];
    if (c.signedRelative[k] > 0.01 && c.decoupled[i] > c.lpCircumscribed[i] * (1 + 1e-9)) {
      c.lpMotions[i] = lpCollapseMechanism(c.model, c.queries[i]).rigidMotions;
    }
  }
  err << c.name << ": " << c.queries.size() << " points compared\n";
  return c;
}

bool governedByLinkage(const DecoupledExplanation& x) {
  return x.result.mode == "topple" && x.axisKind == "four-bar linkage";
}

// the governing mode of a point as the per-body tables name it ("–" for +inf)
std::string modeName(const DecoupledExplanation& x) {
  if (x.result.mode.empty()) return "–";
  return governedByLinkage(x) ? "topple (four-bar)" : x.result.mode;
}

Cause causeOf(const SceneComparison& c, std::size_t i) {
  const double lp = c.lp[i], outer = c.lpCircumscribed[i], d = c.decoupled[i];
  const DecoupledExplanation& x = c.why[i];
  if (d >= lp && d <= outer * (1 + 1e-9)) return Cause::Bracket;
  if (d > lp) return c.lpMotions[i] >= 2 ? Cause::OverSeveral : Cause::OverOneGroup;
  const bool slides = x.result.mode == "rotational slip" || (x.result.mode == "topple" && x.slidingContacts > 0);
  return slides ? Cause::UnderSliding : Cause::UnderOther;
}

bool meetsTargets(const SceneComparison& c) {
  const double agreement = static_cast<double>(c.sameClass) / static_cast<double>(c.queries.size());
  const double median = quantile(magnitudes(c.signedRelative), 0.5);
  return agreement >= kClassificationTarget && (std::isnan(median) || median <= kMedianTarget);
}

// how many points a four-bar linkage governs per scene, how many of those slide a contact, how many lie
// below the LP
std::string linkageCounts(const std::vector<SceneComparison>& scenes) {
  std::ostringstream s;
  s << "Points governed by a linkage here:";
  bool firstScene = true;
  for (const auto& c : scenes) {
    int governed = 0, sliding = 0, below = 0;
    for (std::size_t i = 0; i < c.queries.size(); ++i) {
      if (!governedByLinkage(c.why[i])) continue;
      ++governed;
      if (!c.why[i].upperBound()) ++sliding;
      if (c.decoupled[i] < c.lp[i] * (1 - 1e-9)) ++below;
    }
    s << (firstScene ? " " : "; ") << c.name << " " << governed << " (" << sliding
      << " with a contact that slides or lifts off while sliding along, " << below << " below the LP)";
    firstScene = false;
  }
  s << ".";
  return s.str();
}

// a push on the Shelf top's end face along x: the rocking frame of the two sides, by hand
// 2 (P b + W b / 2) / h with P = W_top / 2 on each side, b = 0.4 m, h = 3 m
std::string rockingFrameExample(const std::vector<SceneComparison>& scenes) {
  for (const auto& c : scenes) {
    const int top = c.model.findBody("top");
    const int left = c.model.findBody("side_left");
    if (c.name != "shelf" || top < 0 || left < 0) continue;
    const Aabb box = c.model.bodies[static_cast<std::size_t>(top)].hull_W.bounds();
    const RobustnessQuery q{top,
                            {box.min.x(), 0.5 * (box.min.y() + box.max.y()), 0.5 * (box.min.z() + box.max.z())},
                            Eigen::Vector3d::UnitX()};
    DecoupledEngine decoupled(c.model);
    const DecoupledExplanation x = decoupled.explain(q);
    const DecoupledExplanation rigid = DecoupledEngine(c.model, paperCandidates()).explain(q);
    const double lp = makeLimitAnalysisEngine(c.model)->evaluate(q).value;
    const double g = c.model.settings.gravity.norm();
    const double wTop = c.model.bodies[static_cast<std::size_t>(top)].mass * g;
    const double wSide = c.model.bodies[static_cast<std::size_t>(left)].mass * g;
    const Aabb side = c.model.bodies[static_cast<std::size_t>(left)].hull_W.bounds();
    const double b = side.size().x(), h = side.size().z();
    const double hand = 2 * (0.5 * wTop * b + wSide * b / 2) / h;
    std::ostringstream s;
    s << "Worked example (Shelf): a push along +x at the centre of the top's end face. The LP gives " << newtons(lp)
      << "; the rocking frame by hand, 2 (P b + W b / 2) / h with P = W_top / 2 = " << newtons(0.5 * wTop)
      << ", b = " << b << " m, h = " << h << " m, W = " << newtons(wSide) << ", gives " << newtons(hand)
      << ". With the paper's candidates alone the decoupled engine gives " << newtons(rigid.result.value) << " ("
      << rigid.result.mode << ": the top slides on both sides, μ W_top), because no rigid group of bodies can turn "
      << "in that frame; with the four-bar linkages it gives " << newtons(x.result.value) << " (" << x.result.mode
      << ", " << x.axisKind << ").";
    return s.str();
  }
  return "";
}

// the oblique pushes of one class (top faces or the others): agreement and signed differences
struct ObliqueStats {
  std::size_t points = 0, sameClass = 0, above = 0, aboveBoth = 0, below = 0;
  double median = 0, worstAbove = 0, worstBelow = 0;
};

ObliqueStats obliqueStats(const SceneComparison& c, bool top) {
  ObliqueStats o;
  std::vector<double> rel;
  for (std::size_t i = 0; i < c.oblique.size(); ++i) {
    if (c.obliqueTop[i] != top) continue;
    ++o.points;
    const double lp = c.obliqueLp[i], outer = c.obliqueLpOuter[i], d = c.obliqueDecoupled[i];
    if (std::isinf(lp) == std::isinf(d)) ++o.sameClass;
    if (std::isinf(lp) || std::isinf(d) || !(lp > 0)) continue;
    const double r = (d - lp) / lp;
    rel.push_back(std::abs(r));
    if (r > 0.02) ++o.above;
    if (d > 1.02 * outer) ++o.aboveBoth;
    if (r < -0.02) ++o.below;
    o.worstAbove = std::max(o.worstAbove, r);
    o.worstBelow = std::min(o.worstBelow, r);
  }
  o.median = quantile(rel, 0.5);
  return o;
}

// the title, the command and what the two engines are
void writeIntroduction(std::ostringstream& md, const std::string& command, const CloudOptions& cloudOptions) {
  md << "# Robustness engines: limit-analysis LP vs the decoupled method\n\n"
     << "<!-- generated by `" << command << "` (poise " << kVersion << "); do not edit by hand -->\n\n"
     << "Generated by\n\n    " << command << "\n\n"
     << "Two engines compute R(p, e), the largest force along e at p before any body moves:\n\n"
     << "- **lp**: the limit-analysis LP over the linearised friction cones (default: inscribed pyramid, "
        "8 sides), the reference. It finds every mechanism of the discretised contact model at once.\n"
     << "- **decoupled**: the method of Nadeau & Kelly (arXiv 2411.09810). Minimum-norm contact forces under "
        "gravity once per model; per query, closed-form slip capacities on the exact friction cone, a "
        "max-flow over the contact-interface graph (slip), and the smallest resisting-torque ratio over "
        "the toppling candidates — connected groups of bodies, hinge axes on the convex hull of their cut "
        "contacts (and the normal through the centre of friction for planar cuts), both senses. It follows "
        "Nadeau & Kelly's description of the method, and adds "
        "one family of candidates beyond it: **four-bar linkages** — a body resting on two movable "
        "supports that each turn about a hinge on what stays put, while the body pivots on both (all axes "
        "parallel; its motion follows from the supports' by Kennedy's theorem), like a shelf's top on its "
        "two sides rocking as a frame. Like the rigid groups they are enumerated once per model and each "
        "costs a division per query. A second family beyond the paper is **rotational slip**: the pushed "
        "body (and the group its translation cut moves) turning about the normal of its sliding interfaces "
        "through the centre that needs the least force, searched per push. The summary also gives the "
        "median without the linkages. The values below are deterministic, only the "
        "timings depend on the machine.\n\n"
     << "Each scene's field is the heatmap field of the application: " << cloudOptions.points
     << " seeded surface points (seed " << cloudOptions.seed << ") of its movable bodies, e = −n(p). "
     << "The relative difference is Δ = (R_decoupled − R_lp) / R_lp where both are finite. "
     << "The LP is also run with the circumscribed pyramid: the two pyramids bracket the exact cone, on "
        "which the decoupled engine computes friction, and tell the discretisation of the cone apart from "
        "the differences of method.\n\n";
}

// the section "Summary"
void writeSummary(std::ostringstream& md, const std::vector<SceneComparison>& scenes) {
  md << "## Summary\n\n"
     << "Targets: the same finite/+∞ verdict on ≥ " << share(kClassificationTarget, 0)
     << " of the points and a median |relative difference| ≤ " << share(kMedianTarget, 0) << ".\n\n"
     << "| scene | points | same finite/+∞ | both +∞ | only LP +∞ | only decoupled +∞ | both finite | median \\|Δ\\| "
        "| p75 \\|Δ\\| | p90 \\|Δ\\| | max \\|Δ\\| | within 1 % | within 5 % | targets | median \\|Δ\\| without "
        "the linkages |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : scenes) {
    const auto mag = magnitudes(c.signedRelative);
    const double n = static_cast<double>(c.queries.size());
    const auto within = [&](double t) {
      return mag.empty()
                 ? std::nan("")
                 : static_cast<double>(std::count_if(mag.begin(), mag.end(), [&](double v) { return v <= t; })) /
                       static_cast<double>(mag.size());
    };
    md << "| " << c.name << " | " << c.queries.size() << " | " << share(static_cast<double>(c.sameClass) / n) << " | "
       << c.infBoth << " | " << c.lpOnlyInf << " | " << c.decoupledOnlyInf << " | " << c.signedRelative.size() << " | "
       << share(quantile(mag, 0.5)) << " | " << share(quantile(mag, 0.75)) << " | " << share(quantile(mag, 0.9))
       << " | " << share(quantile(mag, 1.0)) << " | " << share(within(0.01)) << " | " << share(within(0.05)) << " | "
       << (meetsTargets(c) ? "met" : "**not met**") << " | " << share(quantile(c.paperRelative, 0.5)) << " |\n";
  }
  md << "\n";
}

// the section "Distribution of the signed relative difference, per scene"
void writeDistribution(std::ostringstream& md, const std::vector<SceneComparison>& scenes) {
  md << "## Distribution of the signed relative difference, per scene\n\n"
     << "Quantiles of (R_decoupled − R_lp) / R_lp over the points where both are finite, and the share of "
        "those points in each band.\n\n"
     << "| scene | p1 | p10 | p25 | median | p75 | p90 | p99 | < −20 % | −20…−5 % | −5…−1 % | ±1 % | 1…5 % | 5…20 % | "
        "> 20 % |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : scenes) {
    const auto& v = c.signedRelative;
    const double edges[] = {-std::numeric_limits<double>::infinity(), -0.2, -0.05, -0.01, 0.01, 0.05, 0.2,
                            std::numeric_limits<double>::infinity()};
    md << "| " << c.name;
    for (double q : {0.01, 0.1, 0.25, 0.5, 0.75, 0.9, 0.99}) md << " | " << percent(quantile(v, q));
    for (int b = 0; b < 7; ++b) {
      const auto count = std::count_if(v.begin(), v.end(), [&](double x) {
        return b == 3 ? std::abs(x) <= 0.01 : (x > edges[b] && x <= edges[b + 1] && std::abs(x) > 0.01);
      });
      md << " | " << share(v.empty() ? std::nan("") : static_cast<double>(count) / static_cast<double>(v.size()));
    }
    md << " |\n";
  }
  md << "\n";
}

// the section "Where the differences come from"
void writeCauses(std::ostringstream& md, const std::vector<SceneComparison>& scenes) {
  md << "## Where the differences come from\n\n"
     << "Every finite point that differs by more than 1 % is attributed to a cause (numbered as in the "
        "list below): inside the bracket of the two LP pyramids; above it, by the LP's own collapse "
        "mechanism (the dual solution of its equilibrium rows: do the moving bodies share one rigid "
        "motion?); below the LP, by the decoupled engine's governing mechanism. Count and median signed "
        "difference per cause:\n\n"
     << "| scene | points > 1 % |";
  for (int k = 0; k < static_cast<int>(Cause::Count); ++k) md << " " << causeName(static_cast<Cause>(k)) << " |";
  md << "\n|---|---|";
  for (int k = 0; k < static_cast<int>(Cause::Count); ++k) md << "---|";
  md << "\n";
  for (const auto& c : scenes) {
    std::map<int, std::vector<double>> byCause;
    std::size_t differing = 0;
    for (std::size_t k = 0; k < c.finiteIndex.size(); ++k) {
      if (std::abs(c.signedRelative[k]) <= 0.01) continue;
      ++differing;
      byCause[static_cast<int>(causeOf(c, c.finiteIndex[k]))].push_back(c.signedRelative[k]);
    }
    md << "| " << c.name << " | " << differing << " |";
    for (int k = 0; k < static_cast<int>(Cause::Count); ++k) {
      const auto it = byCause.find(k);
      if (it == byCause.end()) {
        md << " 0 |";
      } else {
        md << " " << it->second.size() << " (median " << percent(quantile(it->second, 0.5)) << ") |";
      }
    }
    md << "\n";
  }
  md << "\n"
     << "The systematic differences, and why:\n\n"
     << "1. **Mechanisms of several parts moving differently (decoupled above the LP).** The paper's "
        "candidates are two kinds of motion: a translation of the bodies on one side of a cut (the max-flow) "
        "and a rigid rotation of one connected group about one axis. The LP also finds mechanisms in which "
        "bodies move differently from each other: a frame whose columns rock about their feet while the "
        "beam on top translates (a parallelogram), or a leg that slides while the slab it carries turns "
        "about its other support. Such a mechanism can need much less force than any single translation "
        "or rigid rotation, so with the paper's candidates alone the decoupled value over-estimates there; "
        "on Shelf, whose tall, thin sides make a rocking frame, this put the median at the right-hand "
        "column's value. The four-bar linkages are that frame. A linkage in which every contact stays on "
        "its hinge or lifts straight off (v_n ≥ μ ‖v_t‖; no sliding) costs exactly the work against gravity "
        "of a mechanism that is admissible for the LP too: never below the LP's value (inscribed pyramid), "
        "equal to it where the LP's mechanism is that frame. Where a contact slides, the frozen "
        "minimum-norm forces enter (cause 3) and the value may fall below. "
     << linkageCounts(scenes)
     << " (The coupler carries the bodies connected to it once "
        "the rockers are taken away: Balance's lower slab rocks on its legs with the pivot and the upper "
        "slab.) What remains of this cause are "
        "mechanisms with a sliding joint — Table: one leg rocks about its foot while the slab, turning "
        "with the other leg, slides over it — and the three-dimensional screw motions of several bodies "
        "that the LP finds on Balance. "
     << rockingFrameExample(scenes) << "\n"
     << "2. **One rigid group, but a motion the decoupled engine does not try (decoupled above the LP).** "
        "Translations are assessed by the max-flow, rotations about hull edges, and — beyond the paper — "
        "rotational slip: the pushed body (and the group its translation cut moves) turning about the normal "
        "of its sliding interfaces through the centre that needs the least force, found per push. What "
        "remains here are motions that combine these: the LP turns a group about an instantaneous axis "
        "while tilting it (a screw motion), or slides one part while another tips, which needs less force "
        "than any single kind — oblique and low sideways pushes, e.g. on the Cantilever's pier.\n"
     << "3. **Friction from frozen normal forces (decoupled below the LP).** Rotations in which contacts "
        "slide (rotational slip, and twists about vertical hull edges, e.g. a leg turning about one of its "
        "corners under a slab) "
        "are resisted by μ times the minimum-norm normal forces under gravity. In the LP the push itself "
        "moves load between supports — pressing a sliding contact harder — so the LP can carry more, and "
        "the decoupled value under-estimates. The minimum-norm forces are one particular equilibrium: for "
        "statically indeterminate assemblies another equilibrium would be as valid and would move these "
        "numbers.\n"
     << "4. **Exact cone vs pyramid (a bracket, not an error).** The decoupled engine uses the exact circular "
        "cone; the LP its inscribed pyramid, which is exact along the pyramid's edges and up to cos(π/8) ≈ "
        "0.924 times smaller between them. Pushes along the box axes slide along edges of the pyramid, so "
        "on these scenes this bracket accounts for few points (cause 4: the decoupled value lies between the "
        "inscribed and the circumscribed LP).\n"
     << "5. **Where they agree exactly.** Pushes into supported faces are +∞ for both; tipping of one rigid "
        "group about a hull edge with only separating contacts is the same mechanism in both engines and "
        "gives the same value (the Table slab, the Cantilever tip push, the Balance upper slab), which is "
        "why most downward pushes differ by 0; Shelf's rocking frame, as a four-bar linkage, agrees the same "
        "way (its sideways pushes: 0 % in the per-body table below).\n\n";
}

// the section "Per body, pushed face and governing mode"
void writePerBody(std::ostringstream& md, const std::vector<SceneComparison>& scenes) {
  md << "## Per body, pushed face and governing mode\n\n"
     << "Signed relative difference over the points where both engines are finite (n: number of points; "
        "+∞ points are counted in \"both +∞\").\n\n";
  for (const auto& c : scenes) {
    md << "### " << c.name
       << "\n\n| body | e | mode | n | both +∞ | median Δ | min Δ | max Δ |\n|---|---|---|---|---|---|---|---|\n";
    std::map<std::tuple<std::string, std::string, std::string>, std::pair<std::vector<double>, int>> rows;
    for (std::size_t i = 0; i < c.queries.size(); ++i) {
      const std::string body = c.model.bodies[static_cast<std::size_t>(c.queries[i].body)].name;
      auto& row = rows[{body, faceName(c.queries[i].e_W), modeName(c.why[i])}];
      if (std::isinf(c.lp[i]) && std::isinf(c.decoupled[i])) ++row.second;
    }
    for (std::size_t k = 0; k < c.finiteIndex.size(); ++k) {
      const std::size_t i = c.finiteIndex[k];
      const std::string body = c.model.bodies[static_cast<std::size_t>(c.queries[i].body)].name;
      rows[{body, faceName(c.queries[i].e_W), modeName(c.why[i])}].first.push_back(c.signedRelative[k]);
    }
    for (const auto& [key, row] : rows) {
      const auto& [body, face, mode] = key;
      md << "| " << body << " | " << face << " | " << mode << " | " << row.first.size() << " | " << row.second << " | "
         << percent(quantile(row.first, 0.5)) << " | " << percent(quantile(row.first, 0.0)) << " | "
         << percent(quantile(row.first, 1.0)) << " |\n";
    }
    md << "\n";
  }
}

// the section "Oblique and side-face pushes"
void writeObliquePushes(std::ostringstream& md, const std::vector<SceneComparison>& scenes) {
  md << "## Oblique and side-face pushes\n\n"
     << "The fields above push along −n, mostly onto top faces, where both engines agree. Here a second "
        "cloud of the same size (seed + 1) is pushed along −n turned away by a random angle up to the "
        "`--oblique` limit (at three points in four; the fourth along −n), about a random axis in the face; "
        "top faces (outward normal within 25° of up) apart from the others. Above the LP is the unsafe "
        "direction: the engine would say a point takes a load that moves the assembly; \"above both "
        "pyramids\" is beyond what the discretisation of the cone explains.\n\n"
     << "| scene | faces | points | same finite/+∞ | median \\|Δ\\| | above the LP by > 2 % | above both pyramids "
        "by > 2 % | below the LP by > 2 % | most above | most below |\n"
     << "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& c : scenes) {
    for (bool top : {true, false}) {
      const ObliqueStats o = obliqueStats(c, top);
      if (o.points == 0) continue;
      md << "| " << c.name << " | " << (top ? "top" : "other") << " | " << o.points << " | "
         << share(static_cast<double>(o.sameClass) / static_cast<double>(o.points)) << " | " << share(o.median) << " | "
         << o.above << " | " << o.aboveBoth << " | " << o.below << " | " << percent(o.worstAbove) << " | "
         << percent(o.worstBelow) << " |\n";
    }
  }
  md << "\n";
}

// the section "Speed"
void writeSpeed(std::ostringstream& md, const std::vector<SceneComparison>& scenes, const CloudOptions& cloudOptions,
                int timedRuns) {
  md << "## Speed\n\n"
     << "One " << cloudOptions.points << "-point field per scene, one thread, median of " << timedRuns
     << " runs on the machine that generated this file (the Google Benchmark `bench_engines` measures the "
        "same side by side: `./build/benchmarks/bench_engines`). The LP's field time also varies with what "
        "the process did before it, with bit-identical values (Balance: 57 ms in the benchmark and in a "
        "process that only evaluates fields, 110–250 ms here after the comparison's other work; each field "
        "uses a freshly built LP, so it is not the warm start carried over): prefer the benchmark's "
        "numbers for the LP.\n\n"
     << "| scene | lp | decoupled | lp / decoupled |\n|---|---|---|---|\n";
  for (const auto& c : scenes) {
    char ratio[32];
    std::snprintf(ratio, sizeof ratio, "%.1f×", c.lpMs / c.decoupledMs);
    md << "| " << c.name << " | " << millis(c.lpMs) << " | " << millis(c.decoupledMs) << " | " << ratio << " |\n";
  }
  md << "\n";
}

std::string report(const std::vector<SceneComparison>& scenes, const std::vector<std::string>& args,
                   const CloudOptions& cloudOptions, int timedRuns) {
  std::ostringstream md;
  std::string command = "poise --no-gui compare-engines";
  for (const auto& a : args) command += " " + a;
  writeIntroduction(md, command, cloudOptions);
  writeSummary(md, scenes);
  writeDistribution(md, scenes);
  writeCauses(md, scenes);
  writePerBody(md, scenes);
  writeObliquePushes(md, scenes);
  writeSpeed(md, scenes, cloudOptions, timedRuns);
  return md.str();
}

}  // namespace

int compareEngines(const std::vector<std::string>& args, std::ostream& out, std::ostream& err) {
  CommandLine cl("compare-engines <scene.json>... [--points N] [--seed S] [--runs R] --out <report.md>",
                 "Evaluates the robustness heatmap field (e = -n(p) on N seeded surface points of the movable\n"
                 "bodies) of each scene with both engines, the limit-analysis LP (inscribed and circumscribed\n"
                 "pyramids) and the decoupled method of Nadeau & Kelly plus four-bar linkages (and, for the median,\n"
                 "without them: engine decoupled-paper), and writes a Markdown report: finite/+inf agreement, the\n"
                 "distribution of relative differences, their causes, timings. A second seeded cloud of N points\n"
                 "is pushed obliquely (-n turned by up to --oblique degrees at three points in four) and reported\n"
                 "apart, top faces and the others, with the sign of each difference. Prints a JSON summary.\n"
                 "The shipped report: compare-engines scenes/table.json scenes/cantilever.json scenes/balance.json\n"
                 "scenes/shelf.json --points 1024 --out docs/robustness-engines.md",
                 {{"points", "N", "surface points per scene", "1024"},
                  {"seed", "S", "seed of the surface clouds", "0"},
                  {"runs", "R", "timed runs of each field (the median is reported)", "9"},
                  {"oblique", "DEG", "the oblique pushes' largest turn away from -n", "60"},
                  {"out", "FILE", "the Markdown report (written atomically)", ""}},
                 1, 64);
  if (cl.helpPrinted(args, out)) return kSuccess;
  CloudOptions co;
  co.points = cl.limited("points", 1024, 1, inputLimits().fieldPoints, raisedInputLimits().fieldPoints, "points");
  co.seed = cl.seed("seed", 0);
  const int runs = static_cast<int>(cl.integer("runs", 9, 1, 1000));
  const std::string outPath = cl.output("out");
  std::vector<SceneComparison> scenes;
  const double obliqueDegrees = cl.real("oblique", 60, 0, 89, "degrees");
  for (const auto& file : cl.positional()) scenes.push_back(compareScene(file, co, runs, obliqueDegrees, err));
  writeFileAtomically(outPath, report(scenes, args, co, runs));
  Json summary = Json::array();
  bool all = true;
  for (const auto& c : scenes) {
    const auto mag = magnitudes(c.signedRelative);
    all = all && meetsTargets(c);
    summary.push_back(
        {{"scene", c.name},
         {"points", c.queries.size()},
         {"same_classification", static_cast<double>(c.sameClass) / static_cast<double>(c.queries.size())},
         {"both_finite", c.signedRelative.size()},
         {"median_relative_difference", number(quantile(mag, 0.5))},
         {"median_relative_difference_without_linkages", number(quantile(c.paperRelative, 0.5))},
         {"p90_relative_difference", number(quantile(mag, 0.9))},
         {"oblique",
          [&] {
            Json o = Json::object();
            for (bool top : {true, false}) {
              const ObliqueStats st = obliqueStats(c, top);
              o[top ? "top" : "other"] = {
                  {"points", st.points},
                  {"same_classification",
                   st.points ? static_cast<double>(st.sameClass) / static_cast<double>(st.points) : 0.0},
                  {"median_relative_difference", number(st.median)},
                  {"above_lp_2_percent", st.above},
                  {"above_both_pyramids_2_percent", st.aboveBoth},
                  {"below_lp_2_percent", st.below},
                  {"most_above", st.worstAbove},
                  {"most_below", st.worstBelow}};
            }
            return o;
          }()},
         {"lp_ms", c.lpMs},
         {"decoupled_ms", c.decoupledMs},
         {"targets_met", meetsTargets(c)}});
  }
  out << Json{{"scenes", summary}, {"targets_met", all}, {"report", outPath}}.dump(2) << "\n";
  err << "wrote " << outPath << "\n";
  return kSuccess;
}

}  // namespace poise::cli
