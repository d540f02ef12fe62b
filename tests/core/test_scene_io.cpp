// Scene and object files: shipped files load, every kind of bad input gets its exact diagnostic,
// files round-trip exactly and are written atomically.
#include <QtTest>
#include <cmath>
#include <filesystem>

#include "poise/base/file_io.h"
#include "poise/base/parameters.h"
#include "poise/scene/body_geometry.h"
#include "poise/scene/scene_io.h"
#include "poise/statics/statics_model.h"
#include "test_support.h"

using namespace poise;
using poise::test::sourcePath;

namespace {

// a small valid scene; tests replace parts of it to make one thing wrong
const char* kGood = R"({
  "format": "poise-scene", "version": 1, "name": "t",
  "settings": {"default_friction": 0.4, "friction_pairs": [{"materials": ["wood", "steel"], "mu": 0.3}]},
  "bodies": [
    {"name": "ground", "shape": {"type": "box", "size": [20, 20, 1]},
     "pose": {"position": [0, 0, -0.5]}, "fixed": true},
    {"name": "block", "shape": {"type": "box", "size": [1, 2, 0.5]},
     "pose": {"position": [0.5, 0, 0.25], "rpy_deg": [0, 0, 90]}, "mass": 2, "material": "wood",
     "color": "#ff8000"}
  ]
})";

// an L-bracket as one compound body of two boxes (0.6 x 0.2 x 0.1 foot, 0.1 x 0.2 x 0.6 post) on a ground
const char* const kCompound = R"({
  "format": "poise-scene", "version": 1, "name": "compound",
  "bodies": [
    {"name": "ground", "shape": {"type": "box", "size": [20, 20, 1]}, "pose": {"position": [0, 0, -0.5]},
     "fixed": true},
    {"name": "L", "shape": {"type": "compound", "parts": [
       {"type": "box", "size": [0.6, 0.2, 0.1], "pose": {"position": [0.3, 0, 0.05]}},
       {"type": "box", "size": [0.1, 0.2, 0.6], "pose": {"position": [0.05, 0, 0.4]}}]},
     "pose": {"position": [1, 0, 0]}, "mass": 3}
  ]
})";

std::vector<std::string> messages(const Diagnostics& d) {
  std::vector<std::string> out;
  for (const auto& item : d.items()) out.push_back(item.format());
  return out;
}

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto pos = text.find(from);
  if (pos == std::string::npos) throw std::logic_error("test bug: '" + from + "' not in the template");
  return text.replace(pos, from.size(), to);
}

}  // namespace

class TestSceneIo : public QObject {
  Q_OBJECT
 private Q_SLOTS:
  void shippedScenesLoad_data() {
    QTest::addColumn<QString>("file");
    QTest::addColumn<int>("bodies");
    QTest::newRow("table") << "scenes/table.json" << 4;
    QTest::newRow("cantilever") << "scenes/cantilever.json" << 4;
    QTest::newRow("balance") << "scenes/balance.json" << 6;
    QTest::newRow("shelf") << "scenes/shelf.json" << 4;
    QTest::newRow("bracket_stand (mesh)") << "scenes/bracket_stand.json" << 3;
    QTest::newRow("cradle (compound)") << "scenes/cradle.json" << 2;
  }
  void shippedScenesLoad() {
    QFETCH(QString, file);
    QFETCH(int, bodies);
    auto r = loadScene(sourcePath(file.toStdString()));
    QVERIFY2(r.ok(), r.diagnostics.format().c_str());
    QVERIFY2(r.diagnostics.empty(), r.diagnostics.format().c_str());  // no warnings either
    QCOMPARE(int(r.value->bodies.size()), bodies);
    const auto& ground = r.value->bodies.front();
    QCOMPARE(ground.name, std::string("ground"));
    QVERIFY(ground.fixed);
    QCOMPARE(ground.shape.size, Eigen::Vector3d(20, 20, 1));
    QCOMPARE(ground.X_WB.position, Eigen::Vector3d(0, 0, -0.5));
    QCOMPARE(r.value->settings.defaultFriction, 0.5);
    QCOMPARE(r.value->settings.gravity, Eigen::Vector3d(0, 0, -9.81));
    QVERIFY(!r.value->settings.placementOnFixed);
  }

  void benchmarkValuesMatchScenesMd() {
    auto table = loadScene(sourcePath("scenes/table.json"));
    QVERIFY(table.ok());
    const auto& top = table.value->bodies[table.value->findBody("top")];
    QCOMPARE(top.shape.size, Eigen::Vector3d(6.0, 3.0, 0.3));
    QCOMPARE(top.X_WB.position, Eigen::Vector3d(0, 0, 2.15));
    QCOMPARE(*top.mass, 1.0);
    auto cantilever = loadScene(sourcePath("scenes/cantilever.json"));
    QVERIFY(cantilever.ok());
    const auto& cw = cantilever.value->bodies[cantilever.value->findBody("counterweight")];
    QCOMPARE(*cw.mass, 2.0);
    QCOMPARE(cw.X_WB.position, Eigen::Vector3d(-0.75, 0, 2.8));
    auto cube = loadObject(sourcePath("scenes/objects/cube.json"));
    QVERIFY2(cube.ok(), cube.diagnostics.format().c_str());
    QCOMPARE(cube.value->body.shape.size.prod(), 2.0 + 0.0 * cube.value->body.shape.size.x());
    QVERIFY(std::abs(cube.value->body.shape.size.prod() - 2.0) < 1e-12);
    QCOMPARE(*cube.value->body.mass, 1.0);
  }

  void goodSceneParsesEveryField() {
    auto r = parseScene(kGood, "t.json", ".");
    QVERIFY2(r.ok(), r.diagnostics.format().c_str());
    const SceneSpec& s = *r.value;
    QCOMPARE(s.settings.defaultFriction, 0.4);
    QCOMPARE(s.settings.friction("steel", "wood"), 0.3);
    QCOMPARE(s.settings.friction("wood", "wood"), 0.4);
    QCOMPARE(s.settings.contactTolerance, 1e-2);
    QCOMPARE(s.settings.penetrationTolerance, 5e-3);
    const BodySpec& b = s.bodies[1];
    QCOMPARE(*b.mass, 2.0);
    QVERIFY(!b.density);
    QCOMPARE(b.material, std::string("wood"));
    QCOMPARE(b.color, Eigen::Vector3d(1.0, 128 / 255.0, 0.0));
    // rpy (0, 0, 90) degrees: the body's x axis points along world y
    const Eigen::Vector3d x_W = b.X_WB.orientation * Eigen::Vector3d::UnitX();
    QVERIFY((x_W - Eigen::Vector3d::UnitY()).norm() < 1e-12);
    QCOMPARE(s.bodies[0].X_WB.orientation.coeffs(), Eigen::Quaterniond::Identity().coeffs());
  }

  // each malformed input, the exact diagnostic lines expected (in order)
  void compoundBodiesParseSaveAndCompile() {
    auto r = parseScene(kCompound, "c.json", ".");
    QVERIFY2(r.ok(), r.diagnostics.format().c_str());
    const BodySpec& L = r.value->bodies[1];
    QVERIFY(L.shape.kind == ShapeSpec::Kind::Compound);
    QCOMPARE(L.shape.parts.size(), std::size_t(2));
    QCOMPARE(L.shape.parts[1].size, Eigen::Vector3d(0.1, 0.2, 0.6));
    QCOMPARE(L.shape.parts[1].X_BP.position, Eigen::Vector3d(0.05, 0, 0.4));
    // the union's mass properties in the world: centre of mass (0.175, 0, 0.225) in B, B at x = 1
    const std::vector<BodyGeometry> g = makeSceneGeometry(*r.value);
    QVERIFY((g[1].X_WB * g[1].mass.centerOfMass - Eigen::Vector3d(1.175, 0, 0.225)).norm() < 1e-12);
    QVERIFY(std::abs(g[1].mass.mass - 3) < 1e-12);
    const StaticsModel m = compile(*r.value);
    QVERIFY(m.penetrations.empty());
    QCOMPARE(m.interfaces.size(), std::size_t(1));  // the foot on the ground; the post stands on the foot
    // saved and read again: the same spec, the same bytes when saved once more
    QTemporaryDir dir;
    const std::string path = dir.path().toStdString() + "/c.json";
    saveScene(*r.value, path);
    auto again = loadScene(path);
    QVERIFY2(again.ok(), again.diagnostics.format().c_str());
    QVERIFY(*again.value == *r.value);
    saveScene(*again.value, path + "2");
    QCOMPARE(readFile(path + "2"), readFile(path));
  }

  void compoundBodyErrors_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<QString>("expected");
    const std::string c = kCompound;
    const std::string post = R"({"type": "box", "size": [0.1, 0.2, 0.6], "pose": {"position": [0.05, 0, 0.4]}})";
    QTest::newRow("one part")
        << QString::fromStdString(replaced(c, ",\n       " + post, ""))
        << "c.json: /bodies/1/shape/parts: expected an array of two or more parts, got "
           "[{\"pose\":{\"position\":[0.3,0,0.05]},\"size\":[0.6,0.2,0.1],\"type\":\"box\"}]; a body "
           "of one part is a \"box\" or a \"mesh\"";
    QTest::newRow("overlap") << QString::fromStdString(replaced(c, "[0.05, 0, 0.4]", "[0.05, 0, 0.35]"))
                             << "compound: /bodies/1/shape/parts: L: parts 0 and 1 overlap by 0.05 m; parts may touch "
                                "but not overlap (split them along a plane)";
    QTest::newRow("nested") << QString::fromStdString(replaced(c, R"({"type": "box", "size": [0.1, 0.2, 0.6])",
                                                               R"({"type": "compound", "parts": [])"))
                            << "c.json: /bodies/1/shape/parts/1/type: unknown part type \"compound\"; a part is a "
                               "\"box\" or a (convex) \"mesh\"";
    QTest::newRow("no parts") << QString::fromStdString(replaced(c, R"("parts": [)", R"("bits": [)"))
                              << "c.json: /bodies/1/shape/bits: unknown key \"bits\"; known keys here: type, parts. "
                                 "Remove it or fix its spelling.";
  }

  void compoundBodyErrors() {
    QFETCH(QString, text);
    QFETCH(QString, expected);
    auto r = parseScene(text.toStdString(), "c.json", ".");
    std::vector<std::string> all = messages(r.diagnostics);
    if (r.ok()) {
      try {
        makeSceneGeometry(*r.value);
      } catch (const InputError& e) {
        all = messages(e.diagnostics());
      }
    }
    QVERIFY2(!all.empty(), "expected an error");
    QCOMPARE(QString::fromStdString(all.front()), expected);
  }

  void badInput_data() {
    QTest::addColumn<QString>("text");
    QTest::addColumn<QStringList>("expected");
    const std::string g = kGood;
    auto row = [](const char* name, const std::string& text, QStringList expected) {
      QTest::newRow(name) << QString::fromStdString(text) << expected;
    };
    row("negative mass", replaced(g, "\"mass\": 2", "\"mass\": -1"),
        {"bad.json: /bodies/1/mass: must be > 0 kg, got -1"});
    row("zero density", replaced(g, "\"mass\": 2", "\"density\": 0"),
        {"bad.json: /bodies/1/density: must be > 0 kg/m^3, got 0"});
    row("unknown key", replaced(g, "\"mass\": 2", "\"mass\": 2, \"colour\": [1, 0, 0]"),
        {"bad.json: /bodies/1/colour: unknown key \"colour\"; known keys here: name, shape, pose, mass, density, "
         "material, fixed, color. Remove it or fix its spelling."});
    row("missing name", replaced(g, "\"name\": \"block\", ", ""),
        {"bad.json: /bodies/1: missing required field \"name\" (a unique string)"});
    row("missing mass", replaced(g, ", \"mass\": 2", ""),
        {"bad.json: /bodies/1: missing \"mass\" (kg) or \"density\" (kg/m^3); every movable body needs one. "
         "Set \"mass\" or \"density\", or mark the body \"fixed\": true."});
    row("infinite number", replaced(g, "[0.5, 0, 0.25]", "[0.5, 1e999, 0.25]"),
        {"bad.json: line 8, column 33: invalid JSON: number overflow parsing '1e999'; numbers must be finite (JSON "
         "has no NaN or infinity)"});
    row("negative size", replaced(g, "[1, 2, 0.5]", "[1, -2, 0.5]"),
        {"bad.json: /bodies/1/shape/size/1: must be > 0 m, got -2"});
    row("zero quaternion", replaced(g, "\"rpy_deg\": [0, 0, 90]", "\"quaternion\": [0, 0, 0, 0]"),
        {"bad.json: /bodies/1/pose/quaternion: quaternion has norm 0 (near zero) and is no rotation; give a unit "
         "quaternion [x, y, z, w], e.g. [0, 0, 0, 1]"});
    row("duplicate name", replaced(g, "\"name\": \"block\"", "\"name\": \"ground\""),
        {"bad.json: /bodies/1/name: duplicate body name \"ground\" (also at /bodies/0/name); body names must be "
         "unique"});
    row("unreadable mesh",
        replaced(g, "{\"type\": \"box\", \"size\": [1, 2, 0.5]}",
                 "{\"type\": \"mesh\", \"file\": \"missing/part.obj\"}"),
        {"bad.json: /bodies/1/shape/file: cannot read mesh file \"missing/part.obj\": No such file or directory. "
         "Check the path (relative paths start at the scene file's folder)."});
    row("wrong type", replaced(g, "\"mass\": 2", "\"mass\": \"heavy\""),
        {"bad.json: /bodies/1/mass: must be a number in kg, got a string \"heavy\""});
    row("unknown shape", replaced(g, "\"type\": \"box\", \"size\": [1, 2, 0.5]", "\"type\": \"sphere\""),
        {"bad.json: /bodies/1/shape/type: unknown shape type \"sphere\"; use \"box\", \"mesh\" or \"compound\""});
    row("wrong format", replaced(g, "\"poise-scene\"", "\"poise-scne\""),
        {"bad.json: /format: must be \"poise-scene\", got \"poise-scne\""});
    row("future version", replaced(g, "\"version\": 1", "\"version\": 2"),
        {"bad.json: /version: unsupported version 2; this Poise reads version 1. Use a newer Poise or convert the "
         "file."});
    row("negative tolerance", replaced(g, "\"default_friction\": 0.4", "\"contact_tolerance\": -0.01"),
        {"bad.json: /settings/contact_tolerance: must be > 0 m, got -0.01 (surfaces closer than this are in "
         "contact)"});
    row("negative friction", replaced(g, "\"mu\": 0.3", "\"mu\": -0.3"),
        {"bad.json: /settings/friction_pairs/0/mu: must be >= 0, got -0.3"});
    row("mass and density", replaced(g, "\"mass\": 2", "\"mass\": 2, \"density\": 700"),
        {"bad.json: /bodies/1: give either \"mass\" (kg) or \"density\" (kg/m^3), not both"});
    row("colour out of range", replaced(g, "\"#ff8000\"", "[1.5, 0, 0]"),
        {"bad.json: /bodies/1/color/0: must be in [0, 1], got 1.5"});
    row("syntax error", replaced(g, "\"mass\": 2,", "\"mass\": 2,,"),
        {"bad.json: line 8, column 77: invalid JSON: syntax error while parsing object key - unexpected ','; "
         "expected string literal"});
    row("no bodies", R"({"format": "poise-scene", "version": 1, "bodies": []})",
        {"bad.json: /bodies: a scene needs at least one body, got an empty array"});
  }
  void badInput() {
    QFETCH(QString, text);
    QFETCH(QStringList, expected);
    auto r = parseScene(text.toStdString(), "bad.json", ".");
    QVERIFY(!r.ok());
    QStringList got;
    for (const auto& m : messages(r.diagnostics)) got << QString::fromStdString(m);
    QCOMPARE(got, expected);
  }

  void everyProblemIsListed() {
    std::string t = replaced(kGood, "\"mass\": 2", "\"mass\": -1, \"colour\": 1");
    t = replaced(t, "[20, 20, 1]", "[20, 0, 1]");
    t = replaced(t, "\"name\": \"block\"", "\"name\": \"ground\"");
    auto r = parseScene(t, "bad.json", ".");
    QVERIFY(!r.ok());
    QCOMPARE(r.diagnostics.errorCount(), std::size_t(4));
    const auto m = messages(r.diagnostics);
    QCOMPARE(m[0], std::string("bad.json: /bodies/0/shape/size/1: must be > 0 m, got 0"));
    QCOMPARE(m[1], std::string("bad.json: /bodies/1/name: duplicate body name \"ground\" (also at /bodies/0/name); "
                               "body names must be unique"));
    QVERIFY(m[2].rfind("bad.json: /bodies/1/colour: unknown key \"colour\"", 0) == 0);
    QCOMPARE(m[3], std::string("bad.json: /bodies/1/mass: must be > 0 kg, got -1"));
  }

  void nonUnitQuaternionIsNormalisedWithAWarning() {
    const std::string t = replaced(kGood, "\"rpy_deg\": [0, 0, 90]", "\"quaternion\": [0, 0, 0, 2]");
    auto r = parseScene(t, "q.json", ".");
    QVERIFY(r.ok());
    QCOMPARE(r.diagnostics.warningCount(), std::size_t(1));
    QCOMPARE(r.diagnostics.items()[0].format(),
             std::string("q.json: /bodies/1/pose/quaternion: warning: quaternion has norm 2.0; normalised to "
                         "[0.0, 0.0, 0.0, 1.0]"));
    QCOMPARE(r.value->bodies[1].X_WB.orientation.w(), 1.0);
  }

  void objectFiles() {
    auto r = parseObject(R"({"format": "poise-object", "version": 1, "object": {"name": "c",
        "shape": {"type": "box", "size": [1, 1, 1]}, "pose": {"position": [0, 0, 0]}, "mass": 1, "fixed": true}})",
                         "o.json", ".");
    QVERIFY(!r.ok());
    QCOMPARE(
        messages(r.diagnostics),
        std::vector<std::string>{"o.json: /object/fixed: the object to place cannot be fixed; set \"fixed\": false"});
    QCOMPARE(detectFormat(sourcePath("scenes/objects/cube.json")), std::string("poise-object"));
    QCOMPARE(detectFormat(sourcePath("scenes/table.json")), std::string("poise-scene"));
    QCOMPARE(detectFormat("/nonexistent.json"), std::string());
  }

  void missingFileIsReported() {
    auto r = loadScene("/nonexistent/scene.json");
    QVERIFY(!r.ok());
    QCOMPARE(
        messages(r.diagnostics),
        std::vector<std::string>{"/nonexistent/scene.json: cannot read: No such file or directory. Check the path."});
  }

  void roundTripIsExact_data() {
    QTest::addColumn<QString>("file");
    for (const char* f : {"scenes/table.json", "scenes/cantilever.json", "scenes/balance.json", "scenes/shelf.json",
                          "scenes/bracket_stand.json", "scenes/cradle.json"}) {
      QTest::newRow(f) << f;
    }
  }
  void roundTripIsExact() {
    QFETCH(QString, file);
    QTemporaryDir dir;
    auto first = loadScene(sourcePath(file.toStdString()));
    QVERIFY(first.ok());
    const std::string path = dir.path().toStdString() + "/copy.json";
    saveScene(*first.value, path);
    auto second = loadScene(path);
    QVERIFY2(second.ok(), second.diagnostics.format().c_str());  // mesh paths were rebased to the new folder
    SceneSpec reread = *second.value;
    for (std::size_t i = 0; i < reread.bodies.size(); ++i) {
      ShapeSpec& shape = reread.bodies[i].shape;
      if (shape.kind != ShapeSpec::Kind::Mesh) continue;
      // the relative mesh path changed with the folder but names the same file
      const auto a = std::filesystem::canonical(resolvePath(reread.baseDirectory, shape.meshFile));
      const auto b =
          std::filesystem::canonical(resolvePath(first.value->baseDirectory, first.value->bodies[i].shape.meshFile));
      QCOMPARE(a, b);
      shape.meshFile = first.value->bodies[i].shape.meshFile;
    }
    QVERIFY(*first.value == reread);
    // saving again gives byte-identical text, and the spec compares equal field by field
    const std::string path2 = dir.path().toStdString() + "/copy2.json";
    saveScene(*second.value, path2);
    QCOMPARE(readFile(path2), readFile(path));
    auto third = loadScene(path2);
    QVERIFY(*third.value == *second.value);
  }

  void meshPathsAreRebasedWhenSavingElsewhere() {
    QTemporaryDir dir;
    auto scene = loadScene(sourcePath("scenes/bracket_stand.json"));
    QVERIFY(scene.ok());
    const std::string path = dir.path().toStdString() + "/sub/moved.json";
    std::filesystem::create_directories(dir.path().toStdString() + "/sub");
    saveScene(*scene.value, path);
    auto moved = loadScene(path);
    QVERIFY2(moved.ok(), moved.diagnostics.format().c_str());
    const std::string file = moved.value->bodies[2].shape.meshFile;
    QVERIFY2(file.front() != '/' && file.find("scenes/meshes/bracket.obj") != std::string::npos, file.c_str());
  }

  void docsListEveryParameterWithItsDefault() {
    // docs/scene-format.md must follow the single definition in poise/base/parameters.h
    const std::string doc = readFile(sourcePath("docs/scene-format.md"));
    for (const auto& p : sceneParameters()) {
      char row[128];
      std::snprintf(row, sizeof row, "| `%s` | `%g` |", p.key, p.defaultValue);
      QVERIFY2(doc.find(row) != std::string::npos, row);
      QVERIFY2(doc.find(p.help) != std::string::npos, p.help);
    }
  }

  void saveIsAtomic() {
    QTemporaryDir dir;
    auto scene = loadScene(sourcePath("scenes/table.json"));
    const std::string path = dir.path().toStdString() + "/scene.json";
    writeFileAtomically(path, "previous content");
    // a failing save (folder missing) throws with the path and leaves nothing behind
    bool threw = false;
    try {
      saveScene(*scene.value, dir.path().toStdString() + "/no/such/folder/scene.json");
    } catch (const InputError& e) {
      threw = true;
      const std::string folder = dir.path().toStdString() + "/no/such/folder";
      QVERIFY2(std::string(e.what()).find(
                   folder + "/scene.json: cannot write: cannot create a file in " + folder +
                   " (No such file or directory). Check that the folder exists and is writable.") != std::string::npos,
               e.what());
    }
    QVERIFY(threw);
    saveScene(*scene.value, path);
    QCOMPARE(QDir(dir.path()).entryList(QDir::Files), QStringList{"scene.json"});  // no temporary left
    QVERIFY(loadScene(path).ok());
  }
};

QTEST_GUILESS_MAIN(TestSceneIo)
#include "test_scene_io.moc"
