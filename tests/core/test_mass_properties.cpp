// Mass properties against closed forms; mesh import (assimp formats), hulls and broken meshes.
#include <QtTest>
#include <cmath>

#include "mesh_fixtures.h"
#include "poise/base/limits.h"
#include "poise/geometry/convex_hull.h"
#include "poise/geometry/mass_properties.h"
#include "poise/geometry/mesh_import.h"
#include "poise/scene/body_geometry.h"
#include "test_support.h"

using namespace poise;
using poise::test::sourcePath;
using poise::test::writeText;
using namespace poise::test;

namespace {

bool near(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, double tol = 1e-12) {
  return a.rows() == b.rows() && a.cols() == b.cols() && (a - b).cwiseAbs().maxCoeff() <= tol;
}

}  // namespace

class TestMassProperties : public QObject {
  Q_OBJECT
 private Q_SLOTS:
  void boxClosedForm() {
    // box 2 x 3 x 4 m, 10 kg: I = m/12 (b^2 + c^2, ...)
    const MassProperties p = boxMassProperties({2, 3, 4}, 10.0 / 24.0);
    QCOMPARE(p.volume, 24.0);
    QVERIFY(std::abs(p.mass - 10.0) < 1e-12);
    QVERIFY(near(p.centerOfMass, Eigen::Vector3d::Zero()));
    QVERIFY(near(p.inertia,
                 Eigen::Vector3d(10.0 / 12 * 25, 10.0 / 12 * 20, 10.0 / 12 * 13).asDiagonal().toDenseMatrix(), 1e-12));
  }

  void meshCubeEqualsBox() {
    const TriangleMesh m = boxMesh({2, 3, 4});
    const MassProperties mesh = meshMassProperties(m, 0.5);
    const MassProperties box = boxMassProperties({2, 3, 4}, 0.5);
    QVERIFY(std::abs(mesh.volume - 24) < 1e-12);
    QVERIFY(std::abs(mesh.mass - box.mass) < 1e-12);
    QVERIFY(near(mesh.centerOfMass, box.centerOfMass));
    QVERIFY(near(mesh.inertia, box.inertia, 1e-12));
  }

  void tetrahedronClosedForm() {
    // vertices 0, e1, e2, e3: V = 1/6, c = (1/4, 1/4, 1/4), with density 1:
    // ∫x² = 1/60, ∫xy = 1/120  →  I_xx = 2/60 - V(2/16) = 1/80, I_xy = -(1/120 - V/16) = 1/480
    TriangleMesh t;
    t.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    t.triangles = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
    const MassProperties p = meshMassProperties(t, 1.0);
    QVERIFY(std::abs(p.volume - 1.0 / 6) < 1e-15);
    QVERIFY(near(p.centerOfMass, Eigen::Vector3d::Constant(0.25), 1e-15));
    Eigen::Matrix3d expected = Eigen::Matrix3d::Constant(1.0 / 480);
    expected.diagonal().setConstant(1.0 / 80);
    QVERIFY(near(p.inertia, expected, 1e-15));
  }

  void offCentreRotatedMesh() {
    // a 1 x 2 x 3 box mesh turned and moved: c = offset, I = R I_box R^T
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    X.translation() = Eigen::Vector3d(1.5, -2, 3.25);
    const MassProperties p = meshMassProperties(boxMesh({1, 2, 3}).transformed(X), 2.0);
    const MassProperties box = boxMassProperties({1, 2, 3}, 2.0);
    QVERIFY(std::abs(p.mass - 12.0) < 1e-12);
    QVERIFY(near(p.centerOfMass, X.translation(), 1e-12));
    QVERIFY(near(p.inertia, X.linear() * box.inertia * X.linear().transpose(), 1e-11));
  }

  void lShapedBracketFromFile() {
    // L profile = foot 1.0 x 0.3 (centre 0.5, 0.15) + upright 0.3 x 0.9 (centre 0.15, 0.75), depth 1 m; the file
    // holds them as two meshes (its convex parts), whose merged triangles give the union's mass properties
    Diagnostics d;
    auto m = importMesh(sourcePath("scenes/meshes/bracket.obj"), d);
    QVERIFY2(m && d.empty(), d.format().c_str());
    QCOMPARE(m->meshVertices.size(), std::size_t(2));
    QCOMPARE(m->meshVertices[0].size(), std::size_t(8));
    const MassProperties p = meshMassProperties(m->mesh, 1.0);
    // assimp stores vertices as float: 1e-7 relative error per coordinate
    const double tol = 1e-6;
    QVERIFY(std::abs(p.volume - 0.57) < tol);
    QVERIFY(std::abs(p.centerOfMass.x() - (0.3 * 0.5 + 0.27 * 0.15) / 0.57) < tol);
    QVERIFY(std::abs(p.centerOfMass.y()) < tol);
    QVERIFY(std::abs(p.centerOfMass.z() - (0.3 * 0.15 + 0.27 * 0.75) / 0.57) < tol);
    // I_yy of the composite about its centroid (parallel-axis theorem on the two boxes)
    const Eigen::Vector3d c = p.centerOfMass;
    const double foot = 0.3 * (1.0 + 0.09) / 12 + 0.3 * (std::pow(0.5 - c.x(), 2) + std::pow(0.15 - c.z(), 2));
    const double up = 0.27 * (0.09 + 0.81) / 12 + 0.27 * (std::pow(0.15 - c.x(), 2) + std::pow(0.75 - c.z(), 2));
    QVERIFY(std::abs(p.inertia(1, 1) - (foot + up)) < tol);
  }

  void assimpFormats_data() {
    QTest::addColumn<QString>("name");
    QTest::addColumn<QByteArray>("content");
    QTest::newRow("obj") << "cube.obj" << QByteArray(kCubeObj);
    QTest::newRow("stl ascii") << "cube.stl" << QByteArray::fromStdString(cubeStlAscii());
    QTest::newRow("stl binary") << "cube_bin.stl" << QByteArray::fromStdString(cubeStlBinary());
    QTest::newRow("ply") << "cube.ply" << QByteArray::fromStdString(cubePly());
    QTest::newRow("gltf") << "cube.gltf" << QByteArray::fromStdString(cubeGltf());
    QTest::newRow("dae") << "cube.dae" << QByteArray::fromStdString(cubeDae());
  }
  void assimpFormats() {
    QFETCH(QString, name);
    QFETCH(QByteArray, content);
    QTemporaryDir dir;
    const std::string path = writeText(dir, name.toStdString(), content.toStdString());
    Diagnostics d;
    auto m = importMesh(path, d);
    QVERIFY2(m, d.format().c_str());
    QVERIFY2(d.empty(), d.format().c_str());
    QVERIFY(m->closed);
    QCOMPARE(int(m->mesh.triangles.size()), 12);
    const MassProperties p = meshMassProperties(m->mesh, 1.0);
    QVERIFY2(std::abs(p.volume - 1.0) < 1e-6, qPrintable(QString::number(p.volume)));
    QVERIFY(near(p.centerOfMass, Eigen::Vector3d::Constant(0.5), 1e-6));
    QVERIFY(near(p.inertia, (Eigen::Matrix3d::Identity() / 6.0).eval(), 1e-6));
  }

  void openMeshUsesHullWithWarning() {
    QTemporaryDir dir;
    // the cube without its top face
    std::string obj = kCubeObj;
    obj = obj.substr(0, obj.find("f 5 6 7 8\n")) + obj.substr(obj.find("f 5 6 7 8\n") + 10);
    const std::string path = writeText(dir, "open.obj", obj);
    Diagnostics d;
    auto m = importMesh(path, d, "scene.json", "/bodies/1/shape/file");
    QVERIFY(m);
    QVERIFY(!m->closed);
    QCOMPARE(QString::fromStdString(d.format()),
             QString::fromStdString("scene.json: /bodies/1/shape/file: warning: mesh \"" + path +
                                    "\" is not closed (4 open edges, 0 non-manifold edges); its convex hull gives "
                                    "the mass properties\n"));
    BodySpec body;
    body.name = "open";
    body.shape.kind = ShapeSpec::Kind::Mesh;
    body.shape.meshFile = path;
    body.mass = 3.0;
    Diagnostics gd;
    auto g = makeBodyGeometry(body, "", gd);
    QVERIFY(g);
    QVERIFY(!g->closedSurface);
    QVERIFY(std::abs(g->mass.volume - 1.0) < 1e-12);  // from the hull
    QVERIFY(std::abs(g->mass.mass - 3.0) < 1e-12);
    QVERIFY(near(g->mass.inertia, (Eigen::Matrix3d::Identity() * 3.0 / 6.0).eval(), 1e-12));
  }

  void brokenMeshesAreErrors() {
    QTemporaryDir dir;
    const std::string flat = writeText(dir, "flat.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n");
    const std::string empty = writeText(dir, "empty.obj", "# nothing here\nv 0 0 0\n");
    const std::string garbage = writeText(dir, "garbage.stl", "this is not a mesh");
    Diagnostics d;
    QVERIFY(!importMesh(flat, d, "s.json", "/bodies/0/shape/file"));
    QVERIFY(!importMesh(empty, d, "s.json", "/bodies/1/shape/file"));
    QVERIFY(!importMesh(garbage, d, "s.json", "/bodies/2/shape/file"));
    QCOMPARE(d.errorCount(), std::size_t(3));
    QCOMPARE(d.items()[0].format(), "s.json: /bodies/0/shape/file: mesh file \"" + flat +
                                        "\" is degenerate: its 4 vertices span no volume (flat or collinear)");
    // assimp's own wording differs by file type; the location and the hint are ours
    QVERIFY2(d.items()[1].format().rfind("s.json: /bodies/1/shape/file: ", 0) == 0, d.items()[1].format().c_str());
    QVERIFY2(d.items()[2].format().rfind("s.json: /bodies/2/shape/file: cannot import mesh file \"" + garbage, 0) == 0,
             d.items()[2].format().c_str());
  }

  // OBJ files reach assimp from memory: a last line without its newline is read, a material library is not
  void objWithoutLastNewlineAndWithAMaterialLibrary() {
    QTemporaryDir dir;
    const std::string tet = writeText(dir, "tet.obj",
                                      "mtllib tet.mtl\nusemtl red\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                      "v 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4");
    writeText(dir, "tet.mtl", "newmtl red\nKd 1 0 0\n");
    Diagnostics d;
    const auto mesh = importMesh(tet, d, "s.json", "/bodies/0/shape/file");
    QVERIFY(mesh);
    QCOMPARE(d.items().size(), std::size_t(0));
    QCOMPARE(int(mesh->mesh.vertices.size()), 4);
    QCOMPARE(int(mesh->mesh.triangles.size()), 4);
    QVERIFY(mesh->closed);
    QCOMPARE(mesh->mesh.signedVolume(), 1.0 / 6);
  }

  // the import runs in a child process: one that outlives its time or memory is stopped, and the
  // result is an error naming the file, the same import as before otherwise
  void meshImportIsContained() {
    const std::string bracket = sourcePath("scenes/meshes/bracket.obj");
    Diagnostics plain;
    const auto reference = importMesh(bracket, plain);
    QVERIFY(reference);
    QCOMPARE(reference->mesh.vertices.size(), std::size_t(14));  // 16 in the file, 2 where the parts meet welded
    QCOMPARE(reference->meshVertices.size(), std::size_t(2));
    const InputLimits before = inputLimits();
    struct Restore {
      InputLimits limits;
      ~Restore() { setInputLimits(limits); }
    } restore{before};
    InputLimits limits = before;
    limits.meshImportSeconds = 0;  // stopped at once
    setInputLimits(limits);
    Diagnostics d;
    QVERIFY(!importMesh(bracket, d, "s.json", "/bodies/1/shape/file"));
    QCOMPARE(QString::fromStdString(d.format()),
             QString::fromStdString("s.json: /bodies/1/shape/file: cannot import mesh file \"" + bracket +
                                    "\": the importer ran longer than 0 s and was stopped; the file is malformed or "
                                    "too large (--raise-limits allows 6000 s)\n"));
    // 200,000 vertices (9 MB of OBJ): the importer needs tens of MB, more than the 1 MiB it may map.
    // (AddressSanitizer's allocator reports and stalls instead of throwing std::bad_alloc: not under it)
    if (!POISE_TEST_ASAN) {
      QTemporaryDir dir;
      std::string big;
      for (int i = 0; i < 200000; ++i) {
        big += "v " + std::to_string(i % 97) + " " + std::to_string(i / 97) + " " + std::to_string(i % 13) + "\n";
      }
      for (int i = 1; i + 2 <= 200000; i += 3) {
        big += "f " + std::to_string(i) + " " + std::to_string(i + 1) + " " + std::to_string(i + 2) + "\n";
      }
      const std::string large = writeText(dir, "large.obj", big);
      limits = before;
      limits.meshImportMegabytes = 1;
      setInputLimits(limits);
      Diagnostics m;
      QVERIFY(!importMesh(large, m, "s.json", "/bodies/1/shape/file"));
      QCOMPARE(QString::fromStdString(m.format()),
               QString::fromStdString("s.json: /bodies/1/shape/file: cannot import mesh file \"" + large +
                                      "\": the importer needs more than 1 MiB of memory; simplify the mesh or pass "
                                      "--raise-limits\n"));
    }
    setInputLimits(before);  // (and again on any way out of this function)
    Diagnostics again;
    const auto same = importMesh(bracket, again);
    QVERIFY(same);
    QCOMPARE(same->mesh.vertices, reference->mesh.vertices);
    QCOMPARE(same->mesh.triangles, reference->mesh.triangles);
  }

  void convexHullOfPoints() {
    std::vector<Eigen::Vector3d> points;
    for (const auto& v : boxMesh({2, 2, 2}).vertices) points.push_back(v);
    points.push_back({0.1, 0.2, -0.3});  // interior points are dropped
    points.push_back({0, 0, 0});
    const TriangleMesh h = convexHull(points);
    QCOMPARE(int(h.vertices.size()), 8);
    QCOMPARE(int(h.triangles.size()), 12);
    QVERIFY(analyseTopology(h).closed());
    QVERIFY(std::abs(h.signedVolume() - 8.0) < 1e-12);  // positive: outward
    bool threw = false;
    try {
      convexHull({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}});
    } catch (const std::invalid_argument& e) {
      threw = std::string(e.what()).rfind("convex hull failed: the points span no volume", 0) == 0;
    }
    QVERIFY(threw);
  }

  void bracketSceneGeometryUsesDensity() {
    auto geometry = makeSceneGeometry([] {
      SceneSpec s;
      BodySpec b;
      b.name = "bracket";
      b.shape.kind = ShapeSpec::Kind::Mesh;
      b.shape.meshFile = "meshes/bracket.obj";
      b.shape.scale = {2, 1, 1};
      b.density = 500;
      s.bodies.push_back(b);
      s.baseDirectory = sourcePath("scenes");
      return s;
    }());
    QCOMPARE(int(geometry.size()), 1);
    // scaled by 2 along x: volume doubles, centroid x doubles
    QVERIFY(std::abs(geometry[0].mass.volume - 1.14) < 1e-6);  // float vertices from assimp
    QVERIFY(std::abs(geometry[0].mass.mass - 570) < 1e-6 * 570);
    QVERIFY(std::abs(geometry[0].mass.centerOfMass.x() - 2 * (0.3 * 0.5 + 0.27 * 0.15) / 0.57) < 1e-6);
  }
};

QTEST_GUILESS_MAIN(TestMassProperties)
#include "test_mass_properties.moc"
