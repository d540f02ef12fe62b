// Surface clouds: on the surface, outward unit normals, area-weighted, seeded; PLY/PCD round trips that PCL reads.
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>
#include <pcl/io/ply_io.h>

#include <QtTest>
#include <cmath>
#include <limits>

#include "poise/base/random.h"
#include "poise/cloud/cloud_io.h"
#include "poise/cloud/nearest_neighbours.h"
#include "poise/cloud/point_cloud.h"
#include "poise/scene/body_geometry.h"
#include "poise/scene/scene_io.h"
#include "test_support.h"

using namespace poise;
using poise::test::sourcePath;
using poise::test::writeText;

namespace {

std::vector<BodyGeometry> sceneGeometry(const char* file) {
  auto r = loadScene(sourcePath(file));
  if (!r.ok()) throw std::runtime_error(r.diagnostics.format());
  return makeSceneGeometry(*r.value);
}

// which face of box body `g` the world point lies on: axis * 2 + (positive side ? 1 : 0), or -1
int boxFace(const BodyGeometry& g, const Eigen::Vector3d& p_W, double& distance) {
  const Eigen::Vector3d p_B = g.X_WB.isometry().inverse() * p_W;
  const Eigen::Vector3d h = boundingBox(g.surface_B).max;
  int face = -1;
  distance = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k) {
    const double d = std::abs(h[k] - std::abs(p_B[k]));
    if (d < distance) {
      distance = d;
      face = 2 * k + (p_B[k] > 0 ? 1 : 0);
    }
  }
  // outside the box in another axis counts as off the surface
  for (int k = 0; k < 3; ++k) distance = std::max(distance, std::abs(p_B[k]) - h[k]);
  return face;
}

PointCloud withRobustness(PointCloud c) {
  auto& r = c.addScalar("robustness");
  for (std::size_t i = 0; i < c.size(); ++i)
    r.values[i] = i % 7 == 0 ? std::numeric_limits<double>::infinity() : 0.1 * i;
  return c;
}

}  // namespace

class TestClouds : public QObject {
  Q_OBJECT
 private Q_SLOTS:
  void pointsOnSurfacesWithOutwardUnitNormals_data() {
    QTest::addColumn<QString>("scene");
    for (const char* s : {"scenes/table.json", "scenes/cantilever.json", "scenes/balance.json", "scenes/shelf.json"}) {
      QTest::newRow(s) << s;
    }
  }
  void pointsOnSurfacesWithOutwardUnitNormals() {
    QFETCH(QString, scene);
    const auto bodies = sceneGeometry(qPrintable(scene));
    const PointCloud c = sampleSurfaceCloud(bodies, {});
    QCOMPARE(int(c.size()), 1024);
    QCOMPARE(c.normals.size(), c.size());
    for (std::size_t i = 0; i < c.size(); ++i) {
      const BodyGeometry& g = bodies[static_cast<std::size_t>(c.bodyIds[i])];
      QVERIFY(!g.fixed);  // movable bodies only
      double distance;
      const int face = boxFace(g, c.points[i], distance);
      QVERIFY2(distance < 1e-9, qPrintable(QString("point %1 is %2 m off the surface").arg(i).arg(distance)));
      QVERIFY(std::abs(c.normals[i].norm() - 1) < 1e-12);
      // outward: equals the face's axis with the face's sign
      Eigen::Vector3d n_B = Eigen::Vector3d::Zero();
      n_B[face / 2] = face % 2 ? 1.0 : -1.0;
      QVERIFY((g.X_WB.orientation * n_B - c.normals[i]).norm() < 1e-12);
    }
  }

  void areaWeightedChiSquare() {
    // 18 faces of the Table's three bodies; counts against area fractions, df = 17, p = 0.001 → 40.79
    const auto bodies = sceneGeometry("scenes/table.json");
    CloudOptions o;
    o.points = 30000;
    o.seed = 42;
    const PointCloud c = sampleSurfaceCloud(bodies, o);
    std::map<std::pair<int, int>, int> counts;
    for (std::size_t i = 0; i < c.size(); ++i) {
      double d;
      ++counts[{c.bodyIds[i], boxFace(bodies[static_cast<std::size_t>(c.bodyIds[i])], c.points[i], d)}];
    }
    double total = 0;
    std::map<std::pair<int, int>, double> area;
    for (std::size_t b = 0; b < bodies.size(); ++b) {
      if (bodies[b].fixed) continue;
      const Eigen::Vector3d s = boundingBox(bodies[b].surface_B).size();
      for (int k = 0; k < 3; ++k) {
        const double a = s[(k + 1) % 3] * s[(k + 2) % 3];
        area[{int(b), 2 * k}] = area[{int(b), 2 * k + 1}] = a;
        total += 2 * a;
      }
    }
    QCOMPARE(int(area.size()), 18);
    double chi2 = 0;
    for (const auto& [cell, a] : area) {
      const double expected = o.points * a / total;
      const double diff = counts[cell] - expected;
      chi2 += diff * diff / expected;
    }
    QVERIFY2(chi2 < 40.79, qPrintable(QString("chi-square %1 with 17 degrees of freedom").arg(chi2)));
    // and the test can see a wrong weighting: counts against uniform-per-face expectations fail badly
    double chi2Uniform = 0;
    for (const auto& [cell, a] : area) {
      const double expected = o.points / 18.0;
      chi2Uniform += std::pow(counts[cell] - expected, 2) / expected;
    }
    QVERIFY(chi2Uniform > 1000);
  }

  void compoundCloudsCoverTheOuterSurfaceOnly() {
    // an L of a 0.6 x 0.2 x 0.1 foot and a 0.1 x 0.2 x 0.6 post on it: they share the 0.1 x 0.2 square at z = 0.1
    std::vector<std::vector<Eigen::Vector3d>> parts(2);
    for (int k = 0; k < 8; ++k) {
      parts[0].push_back({k & 1 ? 0.6 : 0.0, k & 2 ? 0.1 : -0.1, k & 4 ? 0.1 : 0.0});
      parts[1].push_back({k & 1 ? 0.1 : 0.0, k & 2 ? 0.1 : -0.1, k & 4 ? 0.7 : 0.1});
    }
    const BodyGeometry L = compoundBodyGeometry("L", parts, Pose(), false, 1.0, std::nullopt);
    CloudOptions o;
    o.points = 4000;
    o.seed = 3;
    const PointCloud cloud = sampleSurfaceCloud({L}, o);
    QCOMPARE(cloud.size(), std::size_t(4000));
    int onSharedSquare = 0, onFootTop = 0;
    for (std::size_t i = 0; i < cloud.size(); ++i) {
      const Eigen::Vector3d& p = cloud.points[i];
      if (std::abs(p.z() - 0.1) < 1e-9 && p.x() < 0.1 - 1e-9 && std::abs(p.y()) < 0.1 - 1e-9) ++onSharedSquare;
      if (std::abs(p.z() - 0.1) < 1e-9 && p.x() > 0.1 + 1e-9) {
        ++onFootTop;
        QVERIFY((cloud.normals[i] - Eigen::Vector3d::UnitZ()).norm() < 1e-12);
      }
    }
    QCOMPARE(onSharedSquare, 0);  // inside the union: neither the foot's top nor the post's bottom there
    // the outer surface is 0.76 m²: front and back (the L's profile, 0.12 each) and, 0.2 deep, the foot's bottom
    // 0.12, its end 0.02, its exposed top 0.1, the post's sides 0.12 and 0.14 and its top 0.02; the foot's exposed
    // top is 0.1 / 0.76 of it (within three standard deviations of 4,000 draws, 0.016)
    const double share = static_cast<double>(onFootTop) / 4000;
    QVERIFY2(std::abs(share - 0.1 / 0.76) < 0.016, qPrintable(QString::number(share)));
  }

  void seededAndSelectable() {
    const auto bodies = sceneGeometry("scenes/balance.json");
    CloudOptions o;
    o.seed = 7;
    const PointCloud a = sampleSurfaceCloud(bodies, o), b = sampleSurfaceCloud(bodies, o);
    QVERIFY(a == b);
    o.seed = 8;
    QVERIFY(!(sampleSurfaceCloud(bodies, o) == a));
    o.movableOnly = false;
    o.points = 2000;
    const PointCloud all = sampleSurfaceCloud(bodies, o);
    // the ground (400 m^2 of top alone) dominates when included
    const auto onGround = std::count(all.bodyIds.begin(), all.bodyIds.end(), 0);
    QVERIFY(onGround > 1500);
  }

  void shuffleIsASeededPermutation() {
    const auto bodies = sceneGeometry("scenes/table.json");
    const PointCloud c = withRobustness(sampleSurfaceCloud(bodies, {}));
    PointCloud s1 = c, s2 = c;
    shufflePoints(s1, 3);
    shufflePoints(s2, 3);
    QVERIFY(s1 == s2);
    QVERIFY(!(s1 == c));
    auto key = [](const PointCloud& p) {
      std::vector<std::tuple<double, double, double>> k;
      for (const auto& x : p.points) k.emplace_back(x.x(), x.y(), x.z());
      std::sort(k.begin(), k.end());
      return k;
    };
    QVERIFY(key(s1) == key(c));
    // scalars travel with their points
    for (std::size_t i = 0; i < s1.size(); ++i) {
      const auto it = std::find(c.points.begin(), c.points.end(), s1.points[i]);
      const auto j = static_cast<std::size_t>(it - c.points.begin());
      QCOMPARE(s1.bodyIds[i], c.bodyIds[j]);
      QVERIFY(std::memcmp(&s1.scalars[0].values[i], &c.scalars[0].values[j], sizeof(double)) == 0);
    }
  }

  void fileRoundTrips_data() {
    QTest::addColumn<QString>("name");
    QTest::addColumn<bool>("ascii");
    QTest::newRow("ply binary") << "c.ply" << false;
    QTest::newRow("ply ascii") << "c.ply" << true;
    QTest::newRow("pcd binary") << "c.pcd" << false;
    QTest::newRow("pcd ascii") << "c.pcd" << true;
  }
  void fileRoundTrips() {
    QFETCH(QString, name);
    QFETCH(bool, ascii);
    QTemporaryDir dir;
    const std::string path = dir.path().toStdString() + "/" + name.toStdString();
    const PointCloud c = withRobustness(sampleSurfaceCloud(sceneGeometry("scenes/shelf.json"), {}));
    writeCloud(c, path, ascii ? CloudEncoding::Ascii : CloudEncoding::Binary);
    const PointCloud back = readCloud(path);
    QVERIFY(back == c);  // %.17g and raw doubles are both exact; +inf survives
    QVERIFY(std::isinf(back.scalar("robustness")->values[0]));
  }

  void pclReadsOurFiles_data() { fileRoundTrips_data(); }
  void pclReadsOurFiles() {
    QFETCH(QString, name);
    QFETCH(bool, ascii);
    QTemporaryDir dir;
    const std::string path = dir.path().toStdString() + "/" + name.toStdString();
    const PointCloud c = withRobustness(sampleSurfaceCloud(sceneGeometry("scenes/table.json"), {}));
    writeCloud(c, path, ascii ? CloudEncoding::Ascii : CloudEncoding::Binary);
    pcl::PCLPointCloud2 blob;
    const int rc = name.endsWith(".ply") ? pcl::io::loadPLYFile(path, blob) : pcl::io::loadPCDFile(path, blob);
    QCOMPARE(rc, 0);
    QCOMPARE(std::size_t(blob.width) * blob.height, c.size());
    QStringList fields;
    for (const auto& f : blob.fields) fields << QString::fromStdString(f.name);
    for (const char* f : {"x", "y", "z", "normal_x", "normal_y", "normal_z", "body", "robustness"}) {
      QVERIFY2(fields.contains(f), qPrintable(fields.join(',') + " lacks " + f));
    }
    // the values PCL decodes are ours
    for (const auto& f : blob.fields) {
      if (f.name != "z" && f.name != "robustness") continue;
      for (std::size_t i : {std::size_t(1), std::size_t(7), std::size_t(500)}) {
        double v;
        const std::uint8_t* p = blob.data.data() + i * blob.point_step + f.offset;
        if (f.datatype == pcl::PCLPointField::FLOAT64) {
          std::memcpy(&v, p, 8);
        } else {
          float x;
          std::memcpy(&x, p, 4);
          v = x;
        }
        const double expected = f.name == "z" ? c.points[i].z() : c.scalar("robustness")->values[i];
        if (std::isinf(expected) && ascii) continue;  // ASCII "inf" is outside the PLY/PCD text grammars PCL parses
        QVERIFY2(
            v == expected || std::abs(v - expected) < 1e-6 * std::max(1.0, std::abs(expected)),
            qPrintable(
                QString("%1[%2] = %3, expected %4").arg(QString::fromStdString(f.name)).arg(i).arg(v).arg(expected)));
      }
    }
  }

  void readErrorsNameTheFile() {
    QTemporaryDir dir;
    const std::string path = dir.path().toStdString() + "/t.ply";
    const PointCloud c = sampleSurfaceCloud(sceneGeometry("scenes/table.json"), {});
    writePly(c, path);
    QFile f(QString::fromStdString(path));
    QVERIFY(f.resize(f.size() - 100));  // truncate
    bool threw = false;
    try {
      readPly(path);
    } catch (const InputError& e) {
      threw = true;
      QVERIFY2(std::string(e.what()) ==
                   (path + ": file is truncated: expected 1024 points of 52 bytes after the header, found 53148 bytes"),
               e.what());
    }
    QVERIFY(threw);
    threw = false;
    try {
      writeCloud(c, dir.path().toStdString() + "/t.xyz");
    } catch (const InputError& e) {
      threw = std::string(e.what()) ==
              dir.path().toStdString() + "/t.xyz: unknown point cloud extension \".xyz\"; use .ply or .pcd";
    }
    QVERIFY(threw);
  }

  // inputs the cloud fuzzer (fuzz/fuzz_cloud.cpp) found crashing, allocating without bound or reading out of
  // bounds: each is now an InputError naming the file
  void fuzzFindingsAreInputErrors_data() {
    QTest::addColumn<QString>("name");
    QTest::addColumn<QByteArray>("content");
    QTest::addColumn<QString>("message");
    const QByteArray pcdHead = "VERSION 0.7\nFIELDS x y z\n";
    QTest::newRow("pcd SIZE not a number")
        << "c.pcd" << pcdHead + "SIZE 4 x 4\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n"
        << "PCD field y: unsupported TYPE F SIZE x";
    QTest::newRow("pcd SIZE out of int range")
        << "c.pcd" << pcdHead + "SIZE 4 4 99999999999999\nTYPE F F F\nPOINTS 1\nDATA ascii\n1 2 3\n"
        << "PCD field z: unsupported TYPE F SIZE 99999999999999";
    QTest::newRow("pcd COUNT shorter than FIELDS")
        << "c.pcd" << pcdHead + "SIZE 4 4 4\nTYPE F F F\nCOUNT 1\nPOINTS 1\nDATA ascii\n1 2 3\n"
        << "PCD header: FIELDS, SIZE, TYPE and COUNT have different lengths";
    QTest::newRow("ply announcing 4e9 ascii points")
        << "c.ply"
        << QByteArray(
               "ply\nformat ascii 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\n"
               "property float z\nend_header\n1 2 3\n")
        << "file is truncated: the header announces 4000000000 points of 3 values, the 6 bytes after it cannot hold "
           "them";
    QTest::newRow("ply announcing 4e9 binary points")
        << "c.ply"
        << QByteArray(
               "ply\nformat binary_little_endian 1.0\nelement vertex 4000000000\nproperty float x\n"
               "property float y\nproperty float z\nend_header\n")
        << "file is truncated: expected 4000000000 points of 12 bytes after the header, found 0 bytes";
    QTest::newRow("ply vertices without properties")
        << "c.ply" << QByteArray("ply\nformat ascii 1.0\nelement vertex 1000000000\nend_header\n")
        << "point cloud has no x, y, z columns";
    QTest::newRow("ply body index beyond int")
        << "c.ply"
        << QByteArray(
               "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
               "property double body\nend_header\n1 2 3 1e30\n")
        << "point 0: body 1e+30 is not a body index (an integer >= -1)";
  }
  void fuzzFindingsAreInputErrors() {
    QFETCH(QString, name);
    QFETCH(QByteArray, content);
    QFETCH(QString, message);
    QTemporaryDir dir;
    const QString path = QString::fromStdString(writeText(dir, name.toStdString(), content.toStdString()));
    try {
      readCloud(path.toStdString());
      QFAIL("no error");
    } catch (const InputError& e) {
      QCOMPARE(QString::fromStdString(e.what()), path + ": " + message);
    }
  }

  // the smallest ASCII body (no separator after the last value) is not mistaken for a truncated one
  void shortestAsciiBodyReads() {
    QTemporaryDir dir;
    const std::string path = writeText(dir, "c.ply",
                                       "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float "
                                       "y\nproperty float z\nend_header\n1 2 3");
    const PointCloud c = readCloud(path);
    QCOMPARE(c.size(), std::size_t{1});
    QCOMPARE(c.points[0].z(), 3.0);
  }

  void nearestNeighboursMatchBruteForce() {
    const PointCloud c = sampleSurfaceCloud(sceneGeometry("scenes/cantilever.json"), {});
    const NearestNeighbours nn(c.points);
    QCOMPARE(nn.size(), c.size());
    // the k nearest by sorting every point: exact (double precision), nearest first, ties by the smaller index
    const auto bruteForce = [&](const Eigen::Vector3d& p, int k) {
      std::vector<std::pair<double, int>> all;
      for (std::size_t i = 0; i < c.size(); ++i) all.push_back({(c.points[i] - p).squaredNorm(), int(i)});
      std::sort(all.begin(), all.end());
      std::vector<int> nearest;
      for (int i = 0; i < k; ++i) nearest.push_back(all[static_cast<std::size_t>(i)].second);
      return nearest;
    };
    Rng rng(5);
    for (int q = 0; q < 50; ++q) {
      const Eigen::Vector3d p(rng.uniform(-2, 7), rng.uniform(-2, 2), rng.uniform(0, 4));
      QCOMPARE(nn.nearest(p, 8), bruteForce(p, 8));
    }
    // 16 nearest (two leaves' worth and more) along a walk of nearby queries, then a jump, reusing the output
    // vector; and more neighbours than the search keeps on the stack (k > 64)
    std::vector<int> reused;
    Eigen::Vector3d walk(0.5, 0, 1);
    for (int q = 0; q < 200; ++q) {
      walk += Eigen::Vector3d(rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05), rng.uniform(-0.05, 0.05));
      if (q == 100) walk = Eigen::Vector3d(6, 1.5, 3.5);
      nn.nearest(walk, 16, reused);
      QCOMPARE(reused, bruteForce(walk, 16));
    }
    QCOMPARE(nn.nearest(Eigen::Vector3d(1, 0.5, 1.5), 100), bruteForce(Eigen::Vector3d(1, 0.5, 1.5), 100));
    // within a radius: the k nearest less those farther than it, in order (and none beyond it)
    for (int q = 0; q < 50; ++q) {
      const Eigen::Vector3d p(rng.uniform(-2, 7), rng.uniform(-2, 2), rng.uniform(0, 4));
      const double radius = rng.uniform(0.05, 1.0);
      std::vector<int> within;
      nn.nearestWithin(p, 16, radius, within);
      std::vector<int> expected;
      for (int i : nn.nearest(p, 16)) {
        if ((c.points[static_cast<std::size_t>(i)] - p).squaredNorm() <= radius * radius) expected.push_back(i);
      }
      QCOMPARE(within, expected);
    }
    std::vector<int> none{1, 2};
    nn.nearestWithin(Eigen::Vector3d(100, 100, 100), 4, 1.0, none);
    QVERIFY(none.empty());
    nn.nearestWithin(c.points[0], 4, -1.0, none);  // a negative radius holds nothing, not its square
    QVERIFY(none.empty());
    // duplicated points: ties resolve by index whatever the tree layout
    std::vector<Eigen::Vector3d> dup(40, Eigen::Vector3d(1, 2, 3));
    dup.push_back(Eigen::Vector3d(1, 2, 3.5));
    const NearestNeighbours same(dup);
    QCOMPARE(same.nearest(Eigen::Vector3d(1, 2, 3), 3), (std::vector<int>{0, 1, 2}));
    QCOMPARE(same.nearest(Eigen::Vector3d(1, 2, 4), 2), (std::vector<int>{40, 0}));
    std::vector<int> stale{40, 7, 3};  // whatever the vector held before
    same.nearest(Eigen::Vector3d(1, 2, 3), 3, stale);
    QCOMPARE(stale, (std::vector<int>{0, 1, 2}));
    QCOMPARE(int(same.nearest(Eigen::Vector3d(0, 0, 0), 100).size()), 41);
    QVERIFY(NearestNeighbours({}).nearest(Eigen::Vector3d(0, 0, 0), 4).empty());
  }
};

QTEST_GUILESS_MAIN(TestClouds)
#include "test_clouds.moc"
