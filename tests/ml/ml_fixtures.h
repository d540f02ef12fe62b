#pragma once
// Scenes, clouds and bodies the ML unit tests share: the Table's clouds with the cube, boxes as face planes,
// a small cube's corners and bottom.
#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "poise/base/random.h"
#include "poise/ml/guidance.h"
#include "poise/placement/planner.h"
#include "poise/scene/scene_io.h"
#include "test_support.h"

namespace poise::ml::test_fixtures {

inline Eigen::Matrix3d randomRotation(Rng& rng) {
  Eigen::Quaterniond q(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
  return q.normalized().toRotationMatrix();
}

// the Table's scene cloud with robustness and the cube's cloud, as the planner builds them
struct TableAndCube {
  Planner planner;
  TableAndCube()
      : planner(*loadScene(test::sourcePath("scenes/table.json")).value,
                *loadObject(test::sourcePath("scenes/objects/cube.json")).value, [] {
                  PlannerOptions o;
                  o.scenePoints = 2048;
                  o.objectPoints = 256;
                  return o;
                }()) {}
  GuidanceLoss loss(const GuidanceOptions& options = {}) const {
    const PointCloud& s = planner.sceneCloud();
    const PointCloud& o = planner.objectCloud();
    return GuidanceLoss(s.points, s.normals, s.scalar("robustness")->values, o.points, o.normals, options);
  }
};

inline Pose cubeOnTop(double x, double lift = 0) {
  Pose X;
  X.position = {x, 0.2, 2.3 + std::cbrt(2.0) / 2 + lift};
  return X;
}

// an axis-aligned box as the guidance's face planes
inline ConvexPlanes boxPlanes(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  ConvexPlanes b;
  for (int k = 0; k < 3; ++k) {
    b.normals.push_back(Eigen::Vector3d::Unit(k));
    b.offsets.push_back(hi[k]);
    b.normals.push_back(-Eigen::Vector3d::Unit(k));
    b.offsets.push_back(-lo[k]);
  }
  return b;
}

// the eight corners of a 0.2 m cube about the origin, normals along the diagonals
inline void cubeCorners(std::vector<Eigen::Vector3d>& points, std::vector<Eigen::Vector3d>& normals) {
  for (int c = 0; c < 8; ++c) {
    points.emplace_back(c & 1 ? 0.1 : -0.1, c & 2 ? 0.1 : -0.1, c & 4 ? 0.1 : -0.1);
    normals.push_back(points.back().normalized());
  }
}

// a 0.2 m cube's bottom face as a 5 x 5 grid at z = -0.1, normals -z
inline void cubeBottom(std::vector<Eigen::Vector3d>& points, std::vector<Eigen::Vector3d>& normals) {
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      points.emplace_back(-0.1 + 0.05 * i, -0.1 + 0.05 * j, -0.1);
      normals.emplace_back(0, 0, -1);
    }
  }
}

}  // namespace poise::ml::test_fixtures
