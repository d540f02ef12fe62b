// Export to MJCF and URDF, read back by the real parsers (MuJoCo's loader, urdfdom), and MuJoCo's verdicts
// on placements whose fate the scene files state (the cube on the table is stable iff |x| <= 1.8, ...).
#include <console_bridge/console.h>
#include <mujoco/mujoco.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>
#include <QTemporaryDir>
#include <QtTest>

#include "poise/base/file_io.h"
#include "poise/scene/body_geometry.h"
#include "poise/scene/scene_io.h"
#include "poise/sim/agreement.h"
#include "poise/sim/export.h"
#include "poise/sim/simulate.h"
#include "test_support.h"

using namespace poise;
using poise::test::sourcePath;

namespace {

std::vector<std::string> g_mujocoWarnings;
void collectWarning(const char* m) { g_mujocoWarnings.emplace_back(m); }

// urdfdom reports through console_bridge: count what it says
class CountingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages.push_back(text);
  }
  std::vector<std::string> messages;
};

SceneSpec scene(const std::string& name) {
  auto r = loadScene(sourcePath("scenes/" + name + ".json"));
  if (!r.value) qFatal("cannot load %s", name.c_str());
  return *r.value;
}

BodySpec cube() {
  auto r = loadObject(sourcePath("scenes/objects/cube.json"));
  return r.value->body;
}

Pose at(double x, double y, double z) {
  Pose X;
  X.position = {x, y, z};
  return X;
}

bool close(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max(1.0, std::abs(b)); }

const std::vector<std::string> kScenes = {"table", "cantilever", "balance", "shelf", "bracket_stand", "cradle"};

// the geoms the export writes for a body: its own name, or one per convex part (name_part1, name_part2, ...)
std::vector<std::string> geomNames(const BodySpec& b, const BodyGeometry& g) {
  if (g.parts_B.empty()) return {b.name};
  std::vector<std::string> out;
  for (std::size_t k = 0; k < g.parts_B.size(); ++k) out.push_back(b.name + "_part" + std::to_string(k + 1));
  return out;
}

}  // namespace

class TestSimulation : public QObject {
  Q_OBJECT

 private Q_SLOTS:
  void initTestCase() { mju_user_warning = collectWarning; }

  void mjcfLoadsInMuJoCoWithPoisesMassProperties_data() {
    QTest::addColumn<QString>("name");
    QTest::addColumn<bool>("withObject");
    for (const auto& s : kScenes) {
      QTest::newRow(s.c_str()) << QString::fromStdString(s) << false;
      QTest::newRow((s + " + cube").c_str()) << QString::fromStdString(s) << true;
    }
  }
  void mjcfLoadsInMuJoCoWithPoisesMassProperties() {
    QFETCH(QString, name);
    QFETCH(bool, withObject);
    SceneSpec s = scene(name.toStdString());
    if (withObject) s = sim::withPlacedObject(s, cube(), sourcePath("scenes/objects"), at(0.1, 0.2, 9));
    QTemporaryDir dir;
    const std::string path = dir.path().toStdString() + "/" + s.name + ".xml";
    sim::writeExport(sim::exportScene(s, sim::ExportFormat::Mjcf, sim::meshFolderFor(path)), path);
    g_mujocoWarnings.clear();
    char error[1000] = "";
    mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
    QVERIFY2(m, error);
    QCOMPARE(std::string(error), std::string());
    QVERIFY2(g_mujocoWarnings.empty(), g_mujocoWarnings.empty() ? "" : g_mujocoWarnings.front().c_str());
    const std::vector<BodyGeometry> geometry = makeSceneGeometry(s);
    int movable = 0;
    for (std::size_t i = 0; i < s.bodies.size(); ++i) {
      const BodySpec& b = s.bodies[i];
      const std::vector<std::string> names = geomNames(b, geometry[i]);
      const int id = mj_name2id(m, mjOBJ_BODY, b.name.c_str());
      for (std::size_t k = 0; k < names.size(); ++k) {
        const int geom = mj_name2id(m, mjOBJ_GEOM, names[k].c_str());
        QVERIFY2(geom >= 0, names[k].c_str());
        const bool compoundBox = b.shape.kind == ShapeSpec::Kind::Compound && !b.shape.parts[k].mesh;
        if (b.shape.kind == ShapeSpec::Kind::Box || compoundBox) {
          QCOMPARE(m->geom_type[geom], static_cast<int>(mjGEOM_BOX));
          const Eigen::Vector3d size = compoundBox ? b.shape.parts[k].size : b.shape.size;
          for (int c = 0; c < 3; ++c) QVERIFY(close(m->geom_size[3 * geom + c], 0.5 * size[c]));
        } else {
          QCOMPARE(m->geom_type[geom], static_cast<int>(mjGEOM_MESH));
        }
        if (compoundBox && !b.fixed) {
          // the part's pose in its body, as the scene file gives it
          for (int c = 0; c < 3; ++c) QVERIFY(close(m->geom_pos[3 * geom + c], b.shape.parts[k].X_BP.position[c]));
        }
        QCOMPARE(m->geom_bodyid[geom], b.fixed ? 0 : id);  // a fixed body's: static geometry of the world body
      }
      if (b.fixed) {
        QCOMPARE(id, -1);
        continue;
      }
      ++movable;
      QVERIFY(id > 0);
      QCOMPARE(m->body_jntnum[id], 1);
      QCOMPARE(m->jnt_type[m->body_jntadr[id]], static_cast<int>(mjJNT_FREE));
      const MassProperties& mp = geometry[i].mass;
      QVERIFY2(close(m->body_mass[id], mp.mass),
               (std::to_string(m->body_mass[id]) + " vs " + std::to_string(mp.mass)).c_str());
      for (int k = 0; k < 3; ++k) {
        QVERIFY(close(m->body_ipos[3 * id + k], mp.centerOfMass[k]));
        QVERIFY(close(m->body_pos[3 * id + k], b.X_WB.position[k]));
      }
      // MuJoCo keeps the principal moments and the frame they are in: rebuild the tensor
      const mjtNum* q = m->body_iquat + 4 * id;
      const Eigen::Matrix3d R = Eigen::Quaterniond(q[0], q[1], q[2], q[3]).normalized().toRotationMatrix();
      const Eigen::Matrix3d I =
          R *
          Eigen::Vector3d(m->body_inertia[3 * id], m->body_inertia[3 * id + 1], m->body_inertia[3 * id + 2])
              .asDiagonal() *
          R.transpose();
      const double scale = mp.inertia.norm();
      QVERIFY2((I - mp.inertia).norm() <= 1e-9 * scale, std::to_string((I - mp.inertia).norm() / scale).c_str());
      const mjtNum* bq = m->body_quat + 4 * id;
      const Eigen::Quaterniond qB(bq[0], bq[1], bq[2], bq[3]);
      QVERIFY(qB.angularDistance(b.X_WB.orientation) <= 1e-9);
    }
    QCOMPARE(m->nbody, movable + 1);
    mj_deleteModel(m);
  }

  void mjcfCarriesTheFrictionOfEveryMaterialPair() {
    SceneSpec s = scene("table");
    s.bodies[3].material = "rubber";  // the top
    s.settings.frictionPairs.push_back({"rubber", "default", 0.9});
    s.settings.defaultFriction = 0.4;
    QTemporaryDir dir;
    const std::string path = dir.path().toStdString() + "/t.xml";
    sim::writeExport(sim::exportScene(s, sim::ExportFormat::Mjcf, "m"), path);
    char error[1000] = "";
    mjModel* m = mj_loadXML(path.c_str(), nullptr, error, sizeof error);
    QVERIFY2(m, error);
    // 4 bodies, 3 movable: every pair but ground-ground
    QCOMPARE(m->npair, 6);
    const int top = mj_name2id(m, mjOBJ_GEOM, "top");
    for (int p = 0; p < m->npair; ++p) {
      const bool withTop = m->pair_geom1[p] == top || m->pair_geom2[p] == top;
      QCOMPARE(m->pair_friction[5 * p], withTop ? 0.9 : 0.4);
      QCOMPARE(m->pair_dim[p], 3);
    }
    // only the explicit pairs collide
    for (int g = 0; g < m->ngeom; ++g) QCOMPARE(m->geom_contype[g] | m->geom_conaffinity[g], 0);
    mj_deleteModel(m);
  }

  void urdfParsesInUrdfdomWithPoisesMassPropertiesAndPoses_data() {
    QTest::addColumn<QString>("name");
    for (const auto& s : kScenes) QTest::newRow(s.c_str()) << QString::fromStdString(s);
  }
  void urdfParsesInUrdfdomWithPoisesMassPropertiesAndPoses() {
    QFETCH(QString, name);
    Pose X_WO = at(0.3, -0.2, 7);
    X_WO.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()));
    const SceneSpec s = sim::withPlacedObject(scene(name.toStdString()), cube(), sourcePath("scenes/objects"), X_WO);
    const sim::Export e = sim::exportScene(s, sim::ExportFormat::Urdf, "meshes");
    CountingHandler handler;
    console_bridge::useOutputHandler(&handler);
    console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_DEBUG);
    const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(e.document);
    console_bridge::restorePreviousOutputHandler();
    QVERIFY(model);
    QVERIFY2(handler.messages.empty(), handler.messages.empty() ? "" : handler.messages.front().c_str());
    QCOMPARE(model->getRoot()->name, std::string("world"));
    QCOMPARE(model->links_.size(), s.bodies.size() + 1);
    const std::vector<BodyGeometry> geometry = makeSceneGeometry(s);
    for (std::size_t i = 0; i < s.bodies.size(); ++i) {
      const BodySpec& b = s.bodies[i];
      const urdf::LinkConstSharedPtr link = model->getLink(b.name);
      QVERIFY(link);
      QVERIFY(link->collision && link->visual);
      const auto joint = model->getJoint(b.name + (b.fixed ? "_weld" : "_free"));
      QVERIFY(joint);
      QCOMPARE(joint->type, b.fixed ? urdf::Joint::FIXED : urdf::Joint::FLOATING);
      QCOMPARE(joint->parent_link_name, std::string("world"));
      const urdf::Pose& o = joint->parent_to_joint_origin_transform;
      QVERIFY(close(o.position.x, b.X_WB.position.x()) && close(o.position.y, b.X_WB.position.y()) &&
              close(o.position.z, b.X_WB.position.z()));
      const Eigen::Quaterniond q(o.rotation.w, o.rotation.x, o.rotation.y, o.rotation.z);
      QVERIFY2(q.angularDistance(b.X_WB.orientation) <= 1e-9,
               std::to_string(q.angularDistance(b.X_WB.orientation)).c_str());
      if (!geometry[i].parts_B.empty()) {
        // one collision (and visual) element per part: boxes at their poses, other parts their hulls' STL
        QCOMPARE(link->collision_array.size(), geometry[i].parts_B.size());
        QCOMPARE(link->visual_array.size(), geometry[i].parts_B.size());
        for (std::size_t k = 0; k < geometry[i].parts_B.size(); ++k) {
          const auto& c = link->collision_array[k];
          if (b.shape.kind == ShapeSpec::Kind::Compound && !b.shape.parts[k].mesh) {
            QCOMPARE(c->geometry->type, urdf::Geometry::BOX);
            QVERIFY(close(c->origin.position.x, b.shape.parts[k].X_BP.position.x()) &&
                    close(c->origin.position.z, b.shape.parts[k].X_BP.position.z()));
          } else {
            QCOMPARE(c->geometry->type, urdf::Geometry::MESH);
            const auto mesh = std::static_pointer_cast<urdf::Mesh>(c->geometry);
            QCOMPARE(mesh->filename, "meshes/" + b.name + "_part" + std::to_string(k + 1) + ".stl");
          }
        }
      } else if (b.shape.kind == ShapeSpec::Kind::Box) {
        QCOMPARE(link->collision->geometry->type, urdf::Geometry::BOX);
        const auto box = std::static_pointer_cast<urdf::Box>(link->collision->geometry);
        QVERIFY(close(box->dim.x, b.shape.size.x()) && close(box->dim.y, b.shape.size.y()) &&
                close(box->dim.z, b.shape.size.z()));
      } else {
        QCOMPARE(link->collision->geometry->type, urdf::Geometry::MESH);
        const auto mesh = std::static_pointer_cast<urdf::Mesh>(link->collision->geometry);
        QCOMPARE(mesh->filename, std::string("meshes/" + b.name + ".stl"));
        bool written = false;
        for (const auto& f : e.files) written |= f.relativePath == mesh->filename;
        QVERIFY(written);
      }
      if (b.fixed) {
        QVERIFY(!link->inertial);
        continue;
      }
      QVERIFY(link->inertial);
      const MassProperties& mp = geometry[i].mass;
      QVERIFY(close(link->inertial->mass, mp.mass));
      QVERIFY(close(link->inertial->origin.position.x, mp.centerOfMass.x()));
      QVERIFY(close(link->inertial->origin.position.z, mp.centerOfMass.z()));
      QVERIFY(close(link->inertial->ixx, mp.inertia(0, 0)) && close(link->inertial->iyy, mp.inertia(1, 1)) &&
              close(link->inertial->izz, mp.inertia(2, 2)) && close(link->inertial->ixz, mp.inertia(0, 2)) &&
              close(link->inertial->ixy, mp.inertia(0, 1)) && close(link->inertial->iyz, mp.inertia(1, 2)));
    }
  }

  void binaryStlHasTheLayoutReadersExpect() {
    const TriangleMesh box = boxMesh({1, 2, 3});
    const std::string stl = sim::binaryStl(box, "solid looking header");
    QCOMPARE(stl.size(), std::size_t(84 + 50 * 12));
    QVERIFY(stl.compare(0, 5, "solid") != 0);  // else readers take it for ASCII STL
    QCOMPARE(static_cast<unsigned char>(stl[80]), static_cast<unsigned char>(12));
    float z;
    std::memcpy(&z, stl.data() + 84 + 12 + 8, 4);  // first triangle, first vertex, z
    QCOMPARE(std::abs(z), 1.5f);
  }

  void simulationAgreesWithTheScenesStatedLimits_data() {
    QTest::addColumn<QString>("name");
    QTest::addColumn<double>("x");
    QTest::addColumn<double>("z");
    QTest::addColumn<bool>("settles");
    // the cube on the table is stable iff |x| <= 1.8; on the cantilever's beam iff x <= 3.0; on the upper slab
    // of balance iff |x| <= 0.6 (the scene files' descriptions)
    QTest::newRow("table 1.5") << "table" << 1.5 << 2.93 << true;
    QTest::newRow("table -2.1") << "table" << -2.1 << 2.93 << false;
    QTest::newRow("cantilever 2.7") << "cantilever" << 2.7 << 2.93 << true;
    QTest::newRow("cantilever 3.3") << "cantilever" << 3.3 << 2.93 << false;
    QTest::newRow("balance 0.3") << "balance" << 0.3 << 3.73 << true;
    QTest::newRow("balance 0.9") << "balance" << 0.9 << 3.73 << false;
    QTest::newRow("in the air") << "shelf" << 0.0 << 5.0 << false;
    // in the cradle's cavity (its base's top at z = 0.3, the walls 0.17 m beside the cube) and off a wall's top
    QTest::newRow("cradle cavity") << "cradle" << 0.0 << 0.931 << true;
    QTest::newRow("cradle wall 1.2") << "cradle" << 1.2 << 1.931 << false;  // its centre beyond the wall (x <= 1.1)
  }
  void simulationAgreesWithTheScenesStatedLimits() {
    QFETCH(QString, name);
    QFETCH(double, x);
    QFETCH(double, z);
    QFETCH(bool, settles);
    const SceneSpec s = sim::withPlacedObject(scene(name.toStdString()), cube(), "", at(x, 0, z));
    const sim::SimulationOptions o;
    const sim::SimulationReport r = sim::simulate(s, o);
    QVERIFY2(r.warnings.empty(), r.warnings.empty() ? "" : r.warnings.front().c_str());
    QCOMPARE(sim::verdictName(r.verdict), std::string(settles ? "settled" : "moved"));
    QCOMPARE(r.steps, 2000L);
    QVERIFY(std::abs(r.simulatedSeconds - 2) < 1e-9);
    QCOMPARE(r.bodies.size(), static_cast<std::size_t>(s.bodies.size() - 1));  // every body but the ground
    if (settles) {
      QVERIFY(r.movedBody.empty());
      for (const auto& b : r.bodies) QVERIFY(b.maxDisplacement <= o.displacementTolerance);
    } else {
      QVERIFY(!r.movedBody.empty());
    }
    if (name == "shelf") {
      // free fall for 2 s from rest: the cube lands on the top 1.07 m below and stays
      QCOMPARE(r.movedBody, std::string("cube"));
      QVERIFY(std::abs(r.bodies.back().finalDisplacement.z() + (5.0 - 3.93)) < 0.01);
      QCOMPARE(r.summary(o).substr(0, 21), std::string("moved: cube travelled"));
    }
  }

  void framesRecordTheMotion() {
    const SceneSpec s = sim::withPlacedObject(scene("shelf"), cube(), "", at(0, 0, 5));
    sim::SimulationOptions o;
    o.seconds = 0.5;
    o.frameInterval = 0.1;
    const sim::SimulationReport r = sim::simulate(s, o);
    QCOMPARE(r.frames.size(), std::size_t(6));  // t = 0, 0.1, ..., 0.5
    QCOMPARE(r.frames.front().time, 0.0);
    QCOMPARE(r.frames.front().X_WB.size(), std::size_t(4));
    // free fall: z(t) = 5 - g t^2 / 2 until it lands (at about 0.47 s)
    for (std::size_t f = 0; f < 5; ++f) {
      const double t = r.frames[f].time;
      QVERIFY(std::abs(t - 0.1 * static_cast<double>(f)) < 1.5e-3);
      QVERIFY2(std::abs(r.frames[f].X_WB.back().position.z() - (5 - 0.5 * 9.81 * t * t)) < 0.01,
               std::to_string(r.frames[f].X_WB.back().position.z()).c_str());
    }
  }

  void aTooHeavyLoadIsReportedAsDivergedNeverAsSettled() {
    BodySpec heavy = cube();
    heavy.mass = 1e6;  // a million kilograms on a 1 kg table top
    const SceneSpec s = sim::withPlacedObject(scene("table"), heavy, "", at(0, 0, 2.93));
    const sim::SimulationReport r = sim::simulate(s);
    QCOMPARE(sim::verdictName(r.verdict), std::string("diverged"));
    QVERIFY2(r.divergence.find("gave way") != std::string::npos, r.divergence.c_str());
    QVERIFY(r.summary({}).rfind("diverged: ", 0) == 0);
  }

  void aBlockTurnedOnASlabIsNotThrownOffByBogusBoxContacts() {
    // MuJoCo 2.2's box-box collider reports contacts metres deep for this pose; they are dropped
    Pose X;
    X.position = {2.3384250248298417, -0.30483434405917975, 3.9300605249474367};
    X.orientation = Eigen::Quaterniond(0.5149114351455182, 0, 0, 0.8572433808180632);
    const sim::SimulationReport r = sim::simulate(sim::withPlacedObject(scene("shelf"), cube(), "", X));
    QCOMPARE(sim::verdictName(r.verdict), std::string("settled"));
  }

  void cancellingStopsTheRun() {
    struct Stop : Progress {
      void report(double, const std::string&) override {}
      bool cancelled() const override { return true; }
    } stop;
    QVERIFY_THROWS_EXCEPTION(Cancelled, sim::simulate(scene("table"), {}, stop));
  }

  void movableBodiesNeedMass() {
    SceneSpec s = scene("table");
    s.bodies[1].mass.reset();
    QVERIFY_THROWS_EXCEPTION(std::invalid_argument, sim::exportScene(s, sim::ExportFormat::Urdf, "m"));
  }

  void placedObjectNamesAreUniqueAndMeshesResolve() {
    SceneSpec s = scene("table");
    BodySpec b = cube();
    b.name = "top";
    const SceneSpec placed = sim::withPlacedObject(s, b, "", at(0, 0, 3));
    QCOMPARE(placed.bodies.back().name, std::string("top_2"));
    QVERIFY(!placed.bodies.back().fixed);
    const SceneSpec bracket = scene("bracket_stand");
    BodySpec mesh = bracket.bodies[2];
    const SceneSpec withMesh = sim::withPlacedObject(s, mesh, bracket.baseDirectory, at(0, 0, 3));
    QVERIFY(withMesh.bodies.back().shape.meshFile.front() == '/');
    QCOMPARE(makeSceneGeometry(withMesh).size(), withMesh.bodies.size());
  }

  void agreementIsSeededAndCounted() {
    sim::AgreementOptions o;
    o.placements = 6;
    o.seed = 3;
    NullProgress none;
    const std::vector<SceneSpec> scenes = {scene("table"), scene("balance")};
    const sim::AgreementReport a = sim::compareWithSimulator(scenes, cube(), "", o, none);
    const sim::AgreementReport b = sim::compareWithSimulator(scenes, cube(), "", o, none);
    QCOMPARE(a.cases.size(), std::size_t(6));
    QVERIFY(a.drops >= 6);
    std::size_t agree = 0;
    for (std::size_t i = 0; i < a.cases.size(); ++i) {
      QCOMPARE(a.cases[i].scene, i < 3 ? std::size_t(0) : std::size_t(1));
      QVERIFY(a.cases[i].X_WO == b.cases[i].X_WO);
      QCOMPARE(a.cases[i].statics, b.cases[i].statics);
      QCOMPARE(a.cases[i].agree, b.cases[i].agree);
      agree += a.cases[i].agree;
    }
    QCOMPARE(a.agreeing(), agree);
  }
};

QTEST_GUILESS_MAIN(TestSimulation)
#include "test_simulation.moc"
