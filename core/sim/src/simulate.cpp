#include "poise/sim/simulate.h"

#include <mujoco/mujoco.h>
#include <stdlib.h>  // mkdtemp

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <mutex>
#include <stdexcept>

namespace poise::sim {
namespace {

// MuJoCo reports warnings and errors through process-wide hooks: each simulating thread collects its own.
thread_local std::vector<std::string>* t_warnings = nullptr;

void onWarning(const char* message) {
  if (t_warnings) t_warnings->emplace_back(message);
}
[[noreturn]] void onError(const char* message) { throw std::runtime_error(std::string("MuJoCo: ") + message); }

// MuJoCo 2.2's box-box collider now and then reports, beside the true contacts, points metres deep between
// boxes that barely touch (a block on a slab, turned about the vertical); one such contact throws the block
// off. No contact can be deeper than the two boxes overlap along its normal: those that are, are dropped.
mjfCollision g_boxBox = nullptr;

double boxOverlapAlong(const mjModel* m, const mjData* d, int g1, int g2, const mjtNum* n) {
  double lo[2], hi[2];
  const int g[2] = {g1, g2};
  for (int k = 0; k < 2; ++k) {
    const mjtNum* c = d->geom_xpos + 3 * g[k];
    const mjtNum* R = d->geom_xmat + 9 * g[k];  // row-major: column j is the box's axis j
    const mjtNum* h = m->geom_size + 3 * g[k];
    double centre = c[0] * n[0] + c[1] * n[1] + c[2] * n[2], reach = 0;
    for (int j = 0; j < 3; ++j) reach += h[j] * std::abs(R[j] * n[0] + R[3 + j] * n[1] + R[6 + j] * n[2]);
    lo[k] = centre - reach;
    hi[k] = centre + reach;
  }
  return std::min(hi[0], hi[1]) - std::max(lo[0], lo[1]);
}

int boxBoxChecked(const mjModel* m, const mjData* d, mjContact* con, int g1, int g2, mjtNum margin) {
  const int n = g_boxBox(m, d, con, g1, g2, margin);
  int kept = 0;
  for (int i = 0; i < n; ++i) {
    if (-con[i].dist <= boxOverlapAlong(m, d, g1, g2, con[i].frame) + margin + 1e-9) con[kept++] = con[i];
  }
  return kept;
}

void installHooks() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_warning = onWarning;
    mju_user_error = onError;
    g_boxBox = mjCOLLISIONFUNC[mjGEOM_BOX][mjGEOM_BOX];
    mjCOLLISIONFUNC[mjGEOM_BOX][mjGEOM_BOX] = boxBoxChecked;
  });
}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};

// a fresh private folder under the temporary directory, removed with everything in it
class TemporaryFolder {
 public:
  TemporaryFolder() {
    std::string pattern = (std::filesystem::temp_directory_path() / "poise-sim-XXXXXX").string();
    if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot create a temporary folder for the MJCF export");
    path_ = pattern;
  }
  ~TemporaryFolder() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

double angleDegrees(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  const double d = std::min(1.0, std::abs(a.normalized().dot(b.normalized())));
  return 2 * std::acos(d) * 180 / M_PI;
}

Eigen::Quaterniond quat(const mjtNum* q) { return Eigen::Quaterniond(q[0], q[1], q[2], q[3]); }
Eigen::Vector3d vec3(const mjtNum* v) { return Eigen::Vector3d(v[0], v[1], v[2]); }

std::string text(double v, const char* format = "%g") {
  char out[64];
  std::snprintf(out, sizeof out, format, v);
  return out;
}

}  // namespace

std::string verdictName(SimulationVerdict v) {
  switch (v) {
    case SimulationVerdict::Settled:
      return "settled";
    case SimulationVerdict::Moved:
      return "moved";
    case SimulationVerdict::Diverged:
      return "diverged";
  }
  return "?";
}

std::string mujocoVersion() {
  const int v = mj_version();
  return std::to_string(v / 100) + "." + std::to_string(v / 10 % 10) + "." + std::to_string(v % 10);
}

std::string SimulationReport::summary(const SimulationOptions& o) const {
  switch (verdict) {
    case SimulationVerdict::Diverged:
      return "diverged: " + divergence;
    case SimulationVerdict::Settled:
      return "settled: every body within " + text(o.displacementTolerance) + " m and " +
             text(o.rotationToleranceDegrees) + " deg over " + text(simulatedSeconds) + " s";
    case SimulationVerdict::Moved:
      for (const auto& m : bodies) {
        if (m.name == movedBody) {
          return "moved: " + movedBody + " travelled " + text(m.maxDisplacement, "%.3g") + " m and turned " +
                 text(m.maxRotationDegrees, "%.3g") + " deg within " + text(simulatedSeconds) + " s";
        }
      }
  }
  return verdictName(verdict);
}

SimulationReport simulate(const SceneSpec& scene, const SimulationOptions& options) {
  NullProgress none;
  return simulate(scene, options, none);
}

namespace {

// the scene exported as MJCF and loaded by MuJoCo
std::unique_ptr<mjModel, ModelDeleter> loadModel(const SceneSpec& scene, const SimulationOptions& o) {
  TemporaryFolder folder;
  const std::string path = folder.path() + "/scene.xml";
  writeExport(exportScene(scene, ExportFormat::Mjcf, meshFolderFor(path), o.mujoco), path);
  char error[1024] = "";
  std::unique_ptr<mjModel, ModelDeleter> model(mj_loadXML(path.c_str(), nullptr, error, sizeof error));
  if (!model) throw std::runtime_error(std::string("MuJoCo refused the exported model: ") + error);
  return model;
}

// the limits a step is checked against: the potential energy at rest, the energy slack, the deepest sink
struct DivergenceLimits {
  double potential0 = 0, slack = 0, sinkLimit = 0;
};

// why the state after a step is not to be trusted, or "" when it is
std::string divergenceAfterStep(const mjModel* m, mjData* d, const DivergenceLimits& limits) {
  // MuJoCo resets the state when it meets a bad number and only counts it: the counters say so
  if (d->warning[mjWARN_BADQACC].number + d->warning[mjWARN_BADQPOS].number + d->warning[mjWARN_BADQVEL].number > 0) {
    return "MuJoCo found a bad number in the state at t = " + std::to_string(d->time) +
           " s and reset it (unstable integration)";
  }
  bool finite = true;
  for (int k = 0; k < m->nv; ++k) finite &= std::isfinite(d->qvel[k]);
  for (int k = 0; k < m->nq; ++k) finite &= std::isfinite(d->qpos[k]);
  if (!finite) return "non-finite state at t = " + std::to_string(d->time) + " s";
  // bodies released from rest can gain no more kinetic energy than gravity's potential energy gives up;
  // contacts only dissipate. More than twice that (beside a centimetre's drop of every body) is energy
  // from nowhere: the integration has gone wrong
  mj_energyPos(m, d);
  mj_energyVel(m, d);
  const double released = std::max(0.0, limits.potential0 - d->energy[0]);
  if (d->energy[1] > 2 * released + limits.slack) {
    return "kinetic energy " + text(d->energy[1], "%.3g") + " J at t = " + text(d->time, "%.3g") +
           " s, more than the " + text(released, "%.3g") + " J gravity released (unstable integration)";
  }
  // soft contacts let bodies sink in a little; sinking far (a very heavy body on a light one) is MuJoCo's
  // contact model giving way, not motion
  for (int c = 0; c < d->ncon; ++c) {
    if (-d->contact[c].dist > limits.sinkLimit) {
      return "the contact of " + std::string(mj_id2name(m, mjOBJ_GEOM, d->contact[c].geom1)) + " and " +
             mj_id2name(m, mjOBJ_GEOM, d->contact[c].geom2) + " gave way (" + text(-d->contact[c].dist, "%.3g") +
             " m deep at t = " + text(d->time, "%.3g") + " s): too heavy a load for MuJoCo's soft contacts";
    }
  }
  return "";
}

// the movable bodies' MuJoCo ids and their rest poses (centre of mass, orientation)
struct TrackedBodies {
  std::vector<int> ids;
  std::vector<Eigen::Vector3d> com0;
  std::vector<Eigen::Quaterniond> q0;
};

TrackedBodies trackMovableBodies(const SceneSpec& scene, const mjModel* m, const mjData* d,
                                 std::vector<BodyMotion>& motions) {
  TrackedBodies tracked;
  for (const auto& b : scene.bodies) {
    if (b.fixed) continue;
    const int id = mj_name2id(m, mjOBJ_BODY, b.name.c_str());
    if (id < 0) throw std::runtime_error("MuJoCo model has no body \"" + b.name + "\"");
    tracked.ids.push_back(id);
    tracked.com0.push_back(vec3(d->xipos + 3 * id));
    tracked.q0.push_back(quat(d->xquat + 4 * id));
    motions.push_back({b.name});
  }
  return tracked;
}

// each body's travel and turn so far; whether any has moved beyond the tolerances
bool updateMotions(const TrackedBodies& tracked, const mjData* d, const SimulationOptions& o,
                   std::vector<BodyMotion>& motions) {
  bool anyMoved = false;
  for (std::size_t i = 0; i < tracked.ids.size(); ++i) {
    BodyMotion& mo = motions[i];
    mo.finalDisplacement = vec3(d->xipos + 3 * tracked.ids[i]) - tracked.com0[i];
    mo.finalRotationDegrees = angleDegrees(quat(d->xquat + 4 * tracked.ids[i]), tracked.q0[i]);
    mo.maxDisplacement = std::max(mo.maxDisplacement, mo.finalDisplacement.norm());
    mo.maxRotationDegrees = std::max(mo.maxRotationDegrees, mo.finalRotationDegrees);
    mo.moved =
        mo.moved || mo.maxDisplacement > o.displacementTolerance || mo.maxRotationDegrees > o.rotationToleranceDegrees;
    anyMoved |= mo.moved;
  }
  return anyMoved;
}

// the verdict of a run that did not diverge: moved (naming the body that moved most) or settled
void decideVerdict(SimulationReport& report, const SimulationOptions& o) {
  double most = -1;
  for (const auto& mo : report.bodies) {
    if (!mo.moved) continue;
    report.verdict = SimulationVerdict::Moved;
    // compare travel and turn on one scale: a turn counts as far as its tolerance ratio says
    const double score =
        std::max(mo.maxDisplacement / o.displacementTolerance, mo.maxRotationDegrees / o.rotationToleranceDegrees);
    if (score > most) {
      most = score;
      report.movedBody = mo.name;
    }
  }
}

}  // namespace

SimulationReport simulate(const SceneSpec& scene, const SimulationOptions& o, Progress& progress) {
  if (!(o.seconds > 0) || !(o.mujoco.timestep > 0))
    throw std::invalid_argument("simulated time and time step must be > 0");
  installHooks();
  SimulationReport report;
  t_warnings = &report.warnings;
  struct Reset {
    ~Reset() { t_warnings = nullptr; }
  } reset;

  const std::unique_ptr<mjModel, ModelDeleter> model = loadModel(scene, o);
  std::unique_ptr<mjData, DataDeleter> data(mj_makeData(model.get()));
  mjModel* m = model.get();
  mjData* d = data.get();
  mj_forward(m, d);
  const TrackedBodies tracked = trackMovableBodies(scene, m, d, report.bodies);
  const auto record = [&] {
    SimulationFrame f;
    f.time = d->time;
    for (int id : tracked.ids) {
      Pose X;
      X.position = vec3(d->xpos + 3 * id);
      X.orientation = quat(d->xquat + 4 * id).normalized();
      f.X_WB.push_back(X);
    }
    report.frames.push_back(std::move(f));
  };
  if (o.frameInterval > 0) record();
  double nextFrame = o.frameInterval;

  mj_energyPos(m, d);
  DivergenceLimits limits;
  limits.potential0 = d->energy[0];
  double totalMass = 0;
  for (int b = 1; b < m->nbody; ++b) totalMass += m->body_mass[b];
  limits.slack = totalMass * scene.settings.gravity.norm() * 0.01;
  limits.sinkLimit = std::max(0.05, 10 * scene.settings.penetrationTolerance);
  const long steps = std::lround(std::ceil(o.seconds / m->opt.timestep - 1e-9));
  const long reportEvery = std::max(1L, steps / 100);
  for (long s = 0; s < steps; ++s) {
    mj_step(m, d);
    ++report.steps;
    report.simulatedSeconds = d->time;
    report.divergence = divergenceAfterStep(m, d, limits);
    if (!report.divergence.empty()) break;
    const bool anyMoved = updateMotions(tracked, d, o, report.bodies);
    if (o.frameInterval > 0 && d->time >= nextFrame - 1e-12) {
      record();
      nextFrame += o.frameInterval;
    }
    if (anyMoved && o.stopWhenMoved) break;
    if (s % reportEvery == 0) {
      if (progress.cancelled()) throw Cancelled();
      progress.report(static_cast<double>(s + 1) / static_cast<double>(steps), "simulating");
    }
  }
  if (d->warning[mjWARN_CONTACTFULL].number > 0)
    report.divergence = "MuJoCo's contact list was full (contacts were dropped)";
  if (d->warning[mjWARN_CNSTRFULL].number > 0) {
    report.divergence = "MuJoCo's constraint list was full (constraints were dropped)";
  }
  if (!report.divergence.empty()) {
    report.verdict = SimulationVerdict::Diverged;
    return report;
  }
  decideVerdict(report, o);
  return report;
}

}  // namespace poise::sim
