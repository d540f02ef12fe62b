#pragma once
// A small planner dataset on disk for the training tests: `perScene` placements of the cube on each of
// the given benchmark scenes (one unit per scene), generated with the real planner.
#include <string>
#include <vector>

#include "poise/placement/dataset.h"
#include "test_support.h"

namespace poise::test {

/// scenes: names under scenes/ ("table", "shelf", ...); returns whether the dataset is complete
inline bool writeTinyDataset(const std::string& folder, const std::vector<std::string>& scenes, int perScene) {
  DatasetConfig config;
  for (const auto& name : scenes) config.sceneFiles.push_back(sourcePath("scenes/" + name + ".json"));
  config.objectFile = sourcePath("scenes/objects/cube.json");
  config.perScene = perScene;
  config.unitSize = perScene;
  NullProgress quiet;
  return generateDataset(config, folder, {}, quiet, 2).complete;
}

}  // namespace poise::test
