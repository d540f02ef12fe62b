#pragma once
// Scenes built in code for the statics tests: boxes, a ground, the shipped benchmark scenes.
#include <limits>
#include <stdexcept>
#include <string>

#include "poise/scene/scene_io.h"
#include "test_support.h"

namespace poise::test {

inline constexpr double g = 9.81;
inline constexpr double kInf = std::numeric_limits<double>::infinity();

/// an axis-aligned box body (no mass for fixed bodies)
inline BodySpec box(const std::string& name, const Eigen::Vector3d& size, const Eigen::Vector3d& centre, double mass,
                    bool fixed = false) {
  BodySpec b;
  b.name = name;
  b.shape.size = size;
  b.X_WB.position = centre;
  if (!fixed) b.mass = mass;
  b.fixed = fixed;
  return b;
}

/// the 20 x 20 x 1 m fixed ground of docs/benchmark-scenes.md, top face at z = 0
inline SceneSpec groundScene(double mu = 0.5) {
  SceneSpec s;
  s.settings.defaultFriction = mu;
  s.bodies.push_back(box("ground", {20, 20, 1}, {0, 0, -0.5}, 0, true));
  return s;
}

inline SceneSpec loadShipped(const char* file) {
  auto r = loadScene(sourcePath(file));
  if (!r.ok()) throw std::runtime_error(r.diagnostics.format());
  return *r.value;
}

}  // namespace poise::test
